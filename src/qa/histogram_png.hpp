#pragma once
// A bar chart of a level's vertical errors (QaHistogram), drawn into an RgbImage:
// bars over [-ε, +ε], a line at 0, the range and the highest count written at the axes.
#include <string>

#include "qa/qa_report.hpp"
#include "qa/rgb_image.hpp"

namespace tnm {

RgbImage draw_histogram(const QaHistogram& h, const std::string& title, int width = 420, int height = 160);

}  // namespace tnm

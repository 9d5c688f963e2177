#include "qa/histogram_png.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace tnm {

RgbImage draw_histogram(const QaHistogram& h, const std::string& title, int width, int height) {
  RgbImage img(width, height, {255, 255, 255});
  const int left = 8, right = width - 8, top = 22, bottom = height - 20;
  img.draw_text(left, 6, title, {30, 30, 30});
  const Rgb axis{90, 90, 90};
  img.fill_rect(left, bottom, right, bottom, axis);
  if (h.counts.empty()) {
    img.draw_text(left, bottom - 20, "NO SAMPLES BETWEEN VERTICES", {120, 120, 120});
    return img;
  }
  std::uint64_t peak = 1;
  for (const auto c : h.counts) peak = std::max(peak, c);
  const int n = static_cast<int>(h.counts.size());
  const double bw = static_cast<double>(right - left) / n;
  for (int i = 0; i < n; ++i) {
    const int x0 = left + static_cast<int>(i * bw) + 1, x1 = left + static_cast<int>((i + 1) * bw) - 1;
    const int bh =
        static_cast<int>((bottom - top) * static_cast<double>(h.counts[i]) / static_cast<double>(peak));
    if (h.counts[i] > 0)
      img.fill_rect(x0, bottom - std::max(1, bh), std::max(x0, x1), bottom - 1, {60, 110, 190});
  }
  const int mid = left + (right - left) / 2;
  for (int y = top; y < bottom; y += 4) img.set(mid, y, {200, 60, 60});
  const Rgb label{40, 40, 40};
  img.draw_text(left, bottom + 6, fmt::format("{:g}", h.lo), label);
  const std::string hi = fmt::format("+{:g} M", h.hi);
  img.draw_text(right - RgbImage::text_width(hi), bottom + 6, hi, label);
  img.draw_text(mid - 3, bottom + 6, "0", label);
  const std::string pk = fmt::format("MAX {}", peak);
  img.draw_text(right - RgbImage::text_width(pk), 6, pk, label);
  if (h.below || h.above) {
    const std::string out = fmt::format("OUTSIDE {}", h.below + h.above);
    img.draw_text(mid - RgbImage::text_width(out) / 2, 6, out, {200, 0, 0});
  }
  return img;
}

}  // namespace tnm

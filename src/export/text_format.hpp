#pragma once
// Text helpers of the text exports (LandXML, GeoJSON, GraphML); internal to src/export.
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/geometry.hpp"

namespace tnm {

// The shortest decimal text that reads back as the same double ("1e+300", "0.1",
// "600000.25"); non-finite values have no text form here ("null").
inline void append_double(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
inline std::string format_double(double v) {
  std::string s;
  append_double(s, v);
  return s;
}

// XML text or attribute value with &, <, >, " and ' escaped, and control characters
// other than tab, newline and carriage return (not allowed in XML 1.0) dropped.
inline void append_xml_escaped(std::string& out, std::string_view s) {
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') break;
        out += c;
    }
  }
}
inline std::string xml_escaped(std::string_view s) {
  std::string out;
  append_xml_escaped(out, s);
  return out;
}

// A JSON string literal (with the quotes), escaped by nlohmann-json; invalid UTF-8 is
// replaced (U+FFFD) rather than thrown, so a stray byte in an attribute cannot fail an export.
inline void append_json_string(std::string& out, std::string_view s) {
  out += nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// A GeoJSON position [x,y,z].
inline void append_json_coord(std::string& out, const Vec3& p) {
  out += '[';
  append_double(out, p.x);
  out += ',';
  append_double(out, p.y);
  out += ',';
  append_double(out, p.z);
  out += ']';
}

// A GeoJSON LineString through points (last to first when reversed), or null for fewer
// than two points.
template <class Points>
void append_json_line(std::string& out, const Points& points, bool reversed = false) {
  if (points.size() < 2) {
    out += "null";
    return;
  }
  out += "{\"type\":\"LineString\",\"coordinates\":[";
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (k) out += ',';
    append_json_coord(out, points[reversed ? points.size() - 1 - k : k]);
  }
  out += "]}";
}

}  // namespace tnm

#pragma once
// Text helpers of the text exports (LandXML, GeoJSON, GraphML); internal to src/export.
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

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

}  // namespace tnm

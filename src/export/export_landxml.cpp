// write_landxml: LandXML 1.2 surface with breaklines, written with plain buffered
// streams (export/output_file.hpp) so a national surface never sits in memory as text.
#include <cstdlib>
#include <ctime>

#include "core/error.hpp"
#include "export/extract_writers.hpp"
#include "export/output_file.hpp"
#include "export/text_format.hpp"

namespace tnm {
namespace {

// "YYYY-MM-DD" and "HH:MM:SS" (UTC) of SOURCE_DATE_EPOCH, or of now.
std::pair<std::string, std::string> stamp() {
  const std::time_t t = output_time();
  std::tm tm{};
  gmtime_r(&t, &tm);
  char d[16], h[16];
  std::strftime(d, sizeof d, "%Y-%m-%d", &tm);
  std::strftime(h, sizeof h, "%H:%M:%S", &tm);
  return {d, h};
}

void append_neh(std::string& s, const Vec3& p) {  // LandXML order: northing easting elevation
  append_double(s, p.y);
  s += ' ';
  append_double(s, p.x);
  s += ' ';
  append_double(s, p.z);
}

}  // namespace

void write_landxml(const LevelExtract& x, const std::filesystem::path& out) {
  const LevelSurface& s = x.surface;
  if (s.vertices.size() < 3 || s.triangles.empty())
    throw ConfigError("export landxml: the surface is empty (LandXML needs at least one face)");
  OutputFile f(out);
  const auto [date, time] = stamp();
  std::string b;
  b.reserve(1 << 16);
  const auto flush = [&](bool force) { drain(f, b, force); };
  b += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  b += "<LandXML xmlns=\"http://www.landxml.org/schema/LandXML-1.2\" "
       "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:schemaLocation=\"http://www.landxml.org/schema/LandXML-1.2 "
       "http://www.landxml.org/schema/LandXML-1.2/LandXML-1.2.xsd\" version=\"1.2\" date=\"" +
       date + "\" time=\"" + time + "\">\n";
  b += "  <Units><Metric areaUnit=\"squareMeter\" linearUnit=\"meter\" volumeUnit=\"cubicMeter\" "
       "temperatureUnit=\"celsius\" pressureUnit=\"HPA\" angularUnit=\"decimal degrees\" "
       "directionUnit=\"decimal degrees\"/></Units>\n";
  if (!x.crs_wkt.empty()) {
    b += "  <CoordinateSystem ogcWktCode=\"";
    append_xml_escaped(b, x.crs_wkt);
    b += "\"/>\n";
  }
  b += "  <Application name=\"tnm\" desc=\"TN-model terrain export\"/>\n";
  b += "  <Surfaces>\n";
  b += "    <Surface name=\"level " + std::to_string(x.level) + "\" desc=\"";
  b += "certified max vertical error ";
  append_double(b, x.tolerance);
  b += " m\">\n";
  // Breaklines: the networks' link parts (SourceData precedes Definition in the schema).
  std::size_t breaklines = 0;
  for (const auto& net : x.networks)
    for (const auto& l : net.links) breaklines += l.points.size() >= 2;
  if (breaklines) {
    b += "      <SourceData>\n        <Breaklines>\n";
    for (const auto& net : x.networks)
      for (const auto& l : net.links) {
        if (l.points.size() < 2) continue;
        b += "          <Breakline brkType=\"standard\" name=\"";
        std::string name = net.name;
        if (x.tiled) name.append(" ").append(x.tiles.at(l.tile));
        name.append(" ").append(std::to_string(l.id));
        append_xml_escaped(b, name);
        b += "\" desc=\"";
        append_xml_escaped(b, std::string(to_string(net.cls)) + " link " + std::to_string(l.id) +
                                  " from node " + std::to_string(l.from) + " to node " +
                                  std::to_string(l.to));
        b += "\"><PntList3D>";
        for (std::size_t i = 0; i < l.points.size(); ++i) {
          if (i) b += ' ';
          append_neh(b, l.points[i]);
        }
        b += "</PntList3D></Breakline>\n";
        flush(false);
      }
    b += "        </Breaklines>\n      </SourceData>\n";
  }
  b += "      <Definition surfType=\"TIN\">\n        <Pnts>\n";
  for (std::size_t i = 0; i < s.vertices.size(); ++i) {
    b += "          <P id=\"" + std::to_string(i + 1) + "\">";
    append_neh(b, s.vertices[i]);
    b += "</P>\n";
    flush(false);
  }
  b += "        </Pnts>\n        <Faces>\n";
  for (const auto& t : s.triangles) {
    b += "          <F>" + std::to_string(t[0] + 1) + ' ' + std::to_string(t[1] + 1) + ' ' +
         std::to_string(t[2] + 1) + "</F>\n";
    flush(false);
  }
  b += "        </Faces>\n      </Definition>\n    </Surface>\n  </Surfaces>\n</LandXML>\n";
  flush(true);
  f.commit();
}

}  // namespace tnm

#pragma once
// Internal: plain delimited text point files (ASCII LiDAR exports: one point per line,
// numbers only) parsed directly, in parallel blocks, instead of through one OGRFeature
// per line. GDAL's CSV driver spent about 1.2 us a point (1.2 s for a 1M-point file, all
// on one thread before any tile could start); std::from_chars gives the same doubles
// (both round correctly) at a fraction of that.
//
// The layout is taken from GDAL's own reading of the layer (field names, the x and y
// columns of X/Y_POSSIBLE_NAMES, the z field), and the first lines are checked against
// the features GDAL makes of them. Parsing stops at the first line that is not plain:
// numbers in [0-9.eE+-] only, the header's count of fields, one separator between
// them, no quote, no blank line. The driver then goes on from that feature (the lines
// before it are its features 1..n, in order), so bad values, quotes and blank lines get
// the driver's reading and messages as before.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

class GDALDataset;
class OGRLayer;

namespace tnm::io_detail {

// The names GDAL's CSV driver is given for the x and y columns (X_POSSIBLE_NAMES and
// Y_POSSIBLE_NAMES, matched without case; field_1 and field_2 without a header line).
inline constexpr const char* kCsvXNames = "x,X,easting,lon,longitude,field_1";
inline constexpr const char* kCsvYNames = "y,Y,northing,lat,latitude,field_2";

struct PlainCsv {
  std::string file;
  char sep = ',';
  int fields = 0;                 // per line
  int x = -1, y = -1, z = -1;     // columns
  std::uint64_t data_offset = 0;  // byte offset of the first data line
};

// The layout of a point layer that GDAL's CSV driver reads (dataset opened as
// "CSV:<file>"), if its lines can be parsed directly with the same result: the layer
// unfiltered, z_field a text field, no .csvt beside the file. nullopt otherwise.
std::optional<PlainCsv> plain_csv(GDALDataset& ds, OGRLayer& layer, int z_field, const std::string& path);

struct CsvPoint {
  double x, y, z;
};

// Calls emit with the points of the data lines in file order (the first of a call is
// feature `first_fid`; FIDs count from 1), in runs; stops at end of file or before the
// first line that is not plain. Returns the number of points emitted and whether the
// whole file was. Throws RuntimeError when the file cannot be read.
struct PlainCsvRead {
  std::uint64_t rows = 0;
  bool complete = false;
};
PlainCsvRead read_plain_csv(
    const PlainCsv& csv, const std::function<void(std::span<const CsvPoint>, std::uint64_t first_fid)>& emit);

}  // namespace tnm::io_detail

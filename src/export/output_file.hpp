#pragma once
// OutputFile: a buffered file written under "<out>.tmp.<pid>" and renamed over `out`
// by commit(), so an export that fails or is killed never leaves a partial file under
// the final name. Internal to the export module (the store has its own whole-buffer
// write_file_atomic; exports stream because they can be larger than a tile).
#include <ctime>
#include <filesystem>
#include <string>
#include <string_view>

namespace tnm {

class OutputFile {
 public:
  explicit OutputFile(std::filesystem::path out);  // throws RuntimeError naming out
  ~OutputFile();                                   // removes the temp file unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const void* data, std::size_t size);
  void write(std::string_view s) { write(s.data(), s.size()); }
  // Flushes, fsyncs, closes and renames into place.
  void commit();

 private:
  void flush();
  [[noreturn]] void fail(const std::string& step, int err);

  std::filesystem::path out_;
  std::string tmp_;
  int fd_ = -1;
  std::string buf_;
  bool committed_ = false;
};

// The time an export writes into its file (LandXML's date, GeoPackage's last_change):
// SOURCE_DATE_EPOCH's when it is set to a number of seconds (reproducible files), else now.
std::time_t output_time();

// The text writers build their output in a string with the text_format helpers: this
// hands it to f and clears it once it holds 64 KiB, or always with force.
inline void drain(OutputFile& f, std::string& text, bool force = false) {
  if (force || text.size() > (std::size_t{1} << 16)) {
    f.write(text);
    text.clear();
  }
}

}  // namespace tnm

#pragma once
// Progress reporting in GDAL's convention (GDALProgressFunc): fn(complete in [0, 1],
// message, data) returns nonzero to go on and 0 to ask the caller to stop. A library
// stage calls it from one thread at a time; the CLI supplies a terminal bar or plain
// log lines (app/progress.hpp), GDAL's own GDALTermProgress would do as well.
namespace tnm {

using ProgressFunc = int (*)(double complete, const char* message, void* data);

struct Progress {
  ProgressFunc fn = nullptr;
  void* data = nullptr;
  // True to go on (also when no function is set).
  bool operator()(double complete, const char* message) const {
    return !fn || fn(complete, message, data) != 0;
  }
};

}  // namespace tnm

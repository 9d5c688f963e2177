#pragma once
// OutputDir: a directory export (3D Tiles) built under "<dir>.tmp-<pid>" and swapped
// into place by commit(), so `dir` always holds either the previous complete output or
// the new complete one, never a mix. Internal to the export module.
//
// An existing `dir` is replaced only when it is empty or holds `marker` (the file that
// marks a previous output of the same kind, e.g. "tileset.json"); any other existing
// path is refused with a ConfigError before any work, so an export never deletes
// unrelated files. A temporary directory left by a killed export ("<dir>.tmp-<pid>" of
// another pid) is not touched.
#include <filesystem>
#include <string>

namespace tnm {

class OutputDir {
 public:
  OutputDir(std::filesystem::path dir, std::string marker);  // ConfigError / RuntimeError naming dir
  ~OutputDir();  // removes the temporary directory unless committed
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }  // where to write
  // Exchanges the temporary directory with an existing `dir` (renameat2
  // RENAME_EXCHANGE: one atomic step), or renames it when there is none, then removes
  // the previous output.
  void commit();

 private:
  void check_replaceable() const;

  std::filesystem::path dir_, tmp_;
  std::string marker_;
  bool committed_ = false;
};

}  // namespace tnm

// tnm: the command users run. It starts tnm-core, the program itself, from the same
// directory with the allocator's start-up tunables set (core/huge_pages.hpp). tnm-core
// would otherwise execute itself once more to set them, and it links GDAL with about
// 120 shared libraries whose loading and static initialisation take about 65 ms; this
// launcher links only the C++ runtime and starts in about 1 ms. Arguments, environment
// and exit code pass through unchanged (exec, not a child process).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/huge_pages.hpp"

int main(int, char** argv) {
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "tnm: cannot find its own path (/proc/self/exe): %s\n", std::strerror(errno));
    return 1;
  }
  std::string core(self, static_cast<std::size_t>(n));
  core = core.substr(0, core.rfind('/') + 1) + "tnm-core";
  tnm::exec_with_huge_pages(core.c_str(), argv, tnm::HeapUse::one_job);
  std::fprintf(stderr, "tnm: cannot start %s: %s\n", core.c_str(), std::strerror(errno));
  return 1;  // runtime failure (DESIGN.md section 5)
}

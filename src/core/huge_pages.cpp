#include "core/huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace tnm {

// Re-executes at most once (TNM_HUGEPAGES_TRIED), before anything else has run.
void reexec_with_huge_pages(char** argv) {
  if (std::getenv("TNM_NO_HUGEPAGES") || std::getenv("TNM_HUGEPAGES_TRIED")) return;
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(mode, line) || line.find("[madvise]") == std::string::npos) return;
  const char* old = std::getenv("GLIBC_TUNABLES");
  std::string tunables = old ? old : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables += (tunables.empty() ? "" : ":") + std::string("glibc.malloc.hugetlb=1");
  ::setenv("TNM_HUGEPAGES_TRIED", "1", 1);
  ::setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
  // The binary's own path (not /proc/self/exe, which would rename the process "exe").
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = '\0';
    ::execv(self, argv);
  }
  // exec failed: run as we are, with the environment as it was.
  if (old)
    ::setenv("GLIBC_TUNABLES", old, 1);
  else
    ::unsetenv("GLIBC_TUNABLES");
}

}  // namespace tnm

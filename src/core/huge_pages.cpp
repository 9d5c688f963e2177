#include "core/huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace tnm {
namespace {

// Sets GLIBC_TUNABLES (and TNM_HUGEPAGES_TRIED) for a program about to be executed;
// false when nothing is to change. old: GLIBC_TUNABLES as it was, for a failed exec.
bool set_tunables(HeapUse use, std::string* old_value, bool* had_old) {
  if (std::getenv("TNM_NO_HUGEPAGES") || std::getenv("TNM_HUGEPAGES_TRIED")) return false;
  const char* old = std::getenv("GLIBC_TUNABLES");
  *had_old = old != nullptr;
  if (old) *old_value = old;
  std::string tunables = old ? old : "";
  auto add = [&](const std::string& name, const std::string& value) {
    if (tunables.find(name) != std::string::npos) return false;
    tunables += (tunables.empty() ? "" : ":") + name + "=" + value;
    return true;
  };
  bool changed = false;
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (std::getline(mode, line) && line.find("[madvise]") != std::string::npos)
    changed |= add("glibc.malloc.hugetlb", "1");
  // A fixed mmap threshold (glibc's own moves up to 32 MiB with the frees it sees):
  // arrays of 1 MiB and more get mappings of their own, returned when freed, smaller
  // ones come from the heap. Session 6 set 32 MiB, so that a tile's short-lived arrays
  // reused heap pages freed before (then 9,200 -> 4,600 page faults on a 4 x 4-tile
  // 4.2M-cell job). With huge pages and the trim threshold below, the heap's freed room
  // then fragmented: one 4.2M-cell tile peaked at 567 or 664 MiB depending on nothing
  // but the job's path (the small strings shift the big arrays' layout). Session 14,
  // 1 MiB: that tile 555 MiB for 10 of 11 paths (602 for one), the in-process 4M case
  // 555 -> 511 MB, the 1M cases 141 / 140 -> 141 / 138 B/cell, times unchanged (A/B:
  // the 4 x 4-tile job 5.2 / 2.7 s at 1 / 2 threads, a 1M tile 1.85 s). 256 KiB gave
  // 555 MiB for all 11 paths but a 1M tile 8 % slower and the in-process fractal 1M
  // case 151 B/cell (mappings of less than a huge page each take one); 2 and 4 MiB
  // left 602 and 634 MiB for that path.
  changed |= add("glibc.malloc.mmap_threshold", "1048576");
  // A trim threshold of 4 GiB keeps freed heap for the next tile: on that job at two
  // threads 114,000 -> 21,000 page faults, 6.3 -> 5.9 s (peak 197 -> 188 MiB). In a
  // process that builds cases of different sizes the kept heap fragments (a 4M case
  // peaked at 632 MiB after a 1M case, 540 alone), so decimate_bench does not set it
  // (tnm_bench runs each case in a process of its own, as tnm).
  if (use == HeapUse::one_job) changed |= add("glibc.malloc.trim_threshold", "4294967296");
  // The trim threshold does not hold a thread arena's heaps (64 MiB mappings, glibc's
  // HEAP_MAX_SIZE): one wholly free is unmapped unless the top pad exceeds its free
  // room, so every tile on a second thread faulted its arrays in again. A pad of one
  // such heap keeps them (it only reserves address space; a page counts when touched).
  // On that job at two threads: 16,000 -> 2,600 page faults, 3.04-3.10 -> 2.94-2.97 s
  // (five alternating pairs); one thread unchanged (5.58-5.60 s).
  if (use == HeapUse::one_job) changed |= add("glibc.malloc.top_pad", "67108864");
  if (!changed) return false;
  ::setenv("TNM_HUGEPAGES_TRIED", "1", 1);
  ::setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
  return true;
}

void restore_tunables(const std::string& old_value, bool had_old) {
  ::unsetenv("TNM_HUGEPAGES_TRIED");
  if (had_old)
    ::setenv("GLIBC_TUNABLES", old_value.c_str(), 1);
  else
    ::unsetenv("GLIBC_TUNABLES");
}

}  // namespace

// Re-executes at most once (TNM_HUGEPAGES_TRIED), before anything else has run.
void reexec_with_huge_pages(char** argv, HeapUse use) {
  std::string old;
  bool had_old = false;
  if (!set_tunables(use, &old, &had_old)) return;
  // The binary's own path (not /proc/self/exe, which would rename the process "exe").
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = '\0';
    ::execv(self, argv);
  }
  // exec failed: run as we are, with the environment as it was.
  restore_tunables(old, had_old);
}

void exec_with_huge_pages(const char* path, char** argv, HeapUse use) {
  std::string old;
  bool had_old = false;
  const bool set = set_tunables(use, &old, &had_old);
  ::execv(path, argv);
  if (set) restore_tunables(old, had_old);
}

}  // namespace tnm

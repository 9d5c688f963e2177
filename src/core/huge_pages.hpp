#pragma once
// Transparent huge pages for the big arrays of a run. A tile's arrays (mesh, samples,
// queue) are large and each is touched once: with 4 KiB pages every 4 KiB costs a page
// fault, which measured 30 % of a 1M-cell run on a VM (8.0 s vs 5.7 s). glibc backs its
// large allocations with transparent huge pages when its tunable glibc.malloc.hugetlb=1
// is set, and it reads tunables only at start-up; so where the kernel gives huge pages
// on request (THP mode "madvise") the program runs itself again, once, with the tunable
// added to GLIBC_TUNABLES, together with glibc's largest mmap threshold so that short-
// lived arrays reuse freed pages (huge_pages.cpp). Nothing else changes
// (arguments, environment otherwise, the process name). TNM_NO_HUGEPAGES=1 turns it
// off; when exec fails it returns and the run goes on as it was.
namespace tnm {

// What the process does with the heap, for the allocator's trim threshold.
enum class HeapUse {
  // One job (tnm): freed heap is kept for the next tile instead of being returned and
  // faulted in again. Its tiles are of one size (a tiling's), so the kept heap is reused.
  one_job,
  // Cases of different sizes one after another in one process (decimate_bench): freed
  // heap is returned, since a small case's kept heap fragments a large one's.
  many_sizes,
};

// Call first thing in main(), with main's argv.
void reexec_with_huge_pages(char** argv, HeapUse use);

// Executes the program at path with argv and the tunables set (as reexec_with_huge_pages
// would have them), so that it need not execute itself again: the `tnm` launcher starts
// tnm-core this way (src/app/launcher.cpp). Returns only when exec fails (errno set),
// with the environment as it was.
void exec_with_huge_pages(const char* path, char** argv, HeapUse use);

}  // namespace tnm

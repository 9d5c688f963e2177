#pragma once
// Transparent huge pages for large flat arrays. The first touch of a 4 KiB page is a
// page fault; on a virtual machine each one traps to the hypervisor (about 10 us on
// the bench machine, more than the work done in the page): filling a new 100 MB array
// takes 0.3 s in 4 KiB pages and 0.015 s in 2 MiB pages. A tile's construction and
// encoding write a few hundred MB of new arrays, so this is most of their time.
#include <cstddef>
#include <string>
#include <vector>

namespace tnm {

// Asks the kernel to back the 2 MiB-aligned part of [p, p + bytes) with huge pages
// when it is first touched (Linux madvise MADV_HUGEPAGE; ranges under 4 MiB are left
// alone). A hint only: no effect where THP is off or unsupported, never fails, and
// the memory's contents are unchanged.
void advise_huge_pages(const void* p, std::size_t bytes);

// v.reserve(n) with the storage advised, before anything is written to it.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}
inline void reserve_huge(std::string& s, std::size_t n) {
  s.reserve(n);
  advise_huge_pages(s.data(), s.capacity());
}

}  // namespace tnm

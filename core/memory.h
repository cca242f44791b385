// Large arrays backed by transparent huge pages where the kernel offers them.
//
// The first touch of fresh memory costs a page fault per 4 KiB page; on a virtual machine
// that is about 15 us, so filling a new 16 MB array (one array of 10^6 samples) costs ~60 ms
// in faults alone, more than a pass of the fit over it. With the range advised as
// MADV_HUGEPAGE (the kernel's "madvise" mode, Debian's default) the kernel maps 2 MiB pages
// instead: one fault where there were 512. The advice changes nothing else: where the
// kernel has no huge pages, or the array is small, it is a no-op.
#pragma once

#include <cstddef>
#include <vector>

namespace anisofit {

// Advises [p, p + bytes) (its 2 MiB-aligned interior) for huge pages, before it is touched.
void advise_huge_pages(void* p, std::size_t bytes);

// Reserves room for n elements and advises it for huge pages (arrays of 1 MiB or more); then
// fill it by resize() or push_back() as usual.
template <typename T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  if (n * sizeof(T) >= (std::size_t{1} << 20)) advise_huge_pages(v.data(), n * sizeof(T));
}

// A vector of n value-initialised elements, reserved as above.
template <typename T>
void resize_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

}  // namespace anisofit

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
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace anisofit {

// A size in bytes for a message: "512 bytes", "3.2 KB", "35.0 MB", "12.3 GB" (powers of 1000).
std::string byte_size_text(double bytes);

// Throws OutOfMemory("out of memory: could not allocate 12.3 GB for WHAT"; core/error.h), the
// sentence the command line prints (exit status 1) instead of "std::bad_alloc".
[[noreturn]] void throw_out_of_memory(double bytes, std::string_view what);

// Runs `allocate`, which asks for `bytes` in all; if the memory is not there (std::bad_alloc,
// or std::length_error for a size beyond what a vector can hold), throws OutOfMemory.
template <typename F>
void allocate_or_explain(double bytes, std::string_view what, F&& allocate) {
  try {
    allocate();
  } catch (const std::bad_alloc&) {
    throw_out_of_memory(bytes, what);
  } catch (const std::length_error&) {
    throw_out_of_memory(bytes, what);
  }
}

// Advises the pages of [p, p + bytes) for huge pages, before they are touched (the kernel
// uses them for the 2 MiB-aligned extents inside).
void advise_huge_pages(void* p, std::size_t bytes);

// The byte count to ask for, at least `bytes`, whose allocation fills whole huge pages:
// glibc's malloc maps a large block with a header of 16 bytes, so a request 32 bytes short
// of a multiple of 2 MiB is mapped as exactly that multiple, which the kernel places on a
// 2 MiB boundary. Every extent of the array can then be a huge page, where a block placed
// anywhere has up to 2 MiB at either end in small pages (a fault each 4 KiB).
inline std::size_t huge_allocation_bytes(std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20, kHeader = 32;
  return (bytes + kHeader + kHuge - 1) / kHuge * kHuge - kHeader;
}

// Reserves room for n elements (arrays of 1 MiB or more: rounded up to whole huge pages, as
// above) and advises it for huge pages; then fill it by resize() or push_back() as usual.
// `what` says what the array is for when the memory runs out ("the table of FILE"): throws
// OutOfMemory.
template <typename T>
void reserve_huge(std::vector<T>& v, std::size_t n, std::string_view what) {
  if (n <= v.capacity()) return;
  const double asked = static_cast<double>(n) * sizeof(T);  // what a refusal names
  const bool large = n * sizeof(T) >= (std::size_t{1} << 20);
  if (large) n = huge_allocation_bytes(n * sizeof(T)) / sizeof(T);
  allocate_or_explain(asked, what, [&] { v.reserve(n); });
  if (large) advise_huge_pages(v.data(), n * sizeof(T));
}

// A vector of n value-initialised elements, reserved as above.
template <typename T>
void resize_huge(std::vector<T>& v, std::size_t n, std::string_view what) {
  reserve_huge(v, n, what);
  v.resize(n);
}

}  // namespace anisofit

namespace anisofit {

// Sets glibc's malloc so that the memory a command takes comes in huge pages and is used
// again once freed, instead of fresh pages faulted in one by one. On this kind of virtual
// machine a fresh 4 KiB page costs several microseconds to fault in, and a comparison of 10^5
// samples (its folds' copies, the renders' buffers, the fits' work arrays) took some 26000
// such faults, about a sixth of its CPU time. Blocks below 32 MiB come from the heap rather
// than a mapping of their own (M_MMAP_THRESHOLD); up to 1 GiB free at the heap's top stays
// (M_TRIM_THRESHOLD); every thread shares the one heap (M_ARENA_MAX 1; the threads' work is
// in large arrays, not in many small allocations); and that heap is grown at once by
// 256 MiB of address space advised for huge pages (memory is used only as it is touched).
// Call it first thing in main(), before any thread starts; a no-op under sanitizers (their
// malloc is not glibc's).
void keep_freed_memory();

}  // namespace anisofit

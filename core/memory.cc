#include "core/memory.h"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>

#include "core/error.h"
#include "core/format.h"

namespace anisofit {

std::string byte_size_text(double bytes) {
  if (bytes < 1000.0) return format_fixed(bytes, 0) + " bytes";
  static const char* kUnits[] = {"KB", "MB", "GB", "TB", "PB", "EB"};
  int unit = -1;
  while (bytes >= 999.95 && unit < 5) bytes /= 1000.0, ++unit;
  return format_fixed(bytes, 1) + " " + kUnits[unit];
}

void throw_out_of_memory(double bytes, std::string_view what) {
  throw OutOfMemory("out of memory: could not allocate " + byte_size_text(bytes) + " for " +
                    std::string(what));
}

void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t kPage = 4096;
  // The pages the range touches: a huge page may then start at the block's own first page,
  // whose first bytes are malloc's header (huge_allocation_bytes).
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(p) & ~(kPage - 1);
  const std::uintptr_t end =
      (reinterpret_cast<std::uintptr_t>(p) + bytes + kPage - 1) & ~(kPage - 1);
  // Advice only: a kernel without transparent huge pages refuses it, and nothing changes.
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void keep_freed_memory() {
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && defined(M_MMAP_THRESHOLD)
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
  return;
#endif
#endif
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_ARENA_MAX, 1);
  // Grow the heap by a block taken and given back (kept: trim threshold), then advise it.
  mallopt(M_MMAP_MAX, 0);
  void* block = std::malloc(std::size_t{256} << 20);
  mallopt(M_MMAP_MAX, 65536);
  if (block != nullptr) {
    advise_huge_pages(block, std::size_t{256} << 20);
    std::free(block);
  }
#endif
}

}  // namespace anisofit

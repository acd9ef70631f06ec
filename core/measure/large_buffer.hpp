// Large working buffers (a profile of millions of samples): filled once, so their cost is
// mostly the page faults of first touching them, one per 4 KiB page.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace roughscan::core {

// Reserves `count` elements of `v` and, when that is several MiB, asks the kernel to back
// it with transparent huge pages (2 MiB each; a hint only, ignored where the system does
// not offer them), so filling it takes a few faults instead of hundreds per MiB. Call it
// before the buffer is first written: pages already touched stay small.
template <class T, class Allocator>
void ReserveLarge(std::vector<T, Allocator>& v, std::size_t count) {
  v.reserve(count);
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const auto data = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t begin = (data + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t end = (data + v.capacity() * sizeof(T)) & ~(kHugePage - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#endif
}

}  // namespace roughscan::core

// An allocator for the large tables a run fills once from start to end (its output rows):
// memory of 2 MiB or more is 2 MiB-aligned and the kernel is advised to back it with
// transparent huge pages.
#pragma once

#include <cstddef>
#include <limits>
#include <new>

namespace legsync {
namespace memory_detail {

/// From 2 MiB up, a block is huge-page aligned and advised (below, operator new).
inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

/// `bytes` of memory aligned to `alignment` (a power of two); throws std::bad_alloc.
[[nodiscard]] void* allocate_block(std::size_t bytes, std::size_t alignment);
/// Frees a block of allocate_block(bytes, alignment).
void free_block(void* block, std::size_t bytes, std::size_t alignment) noexcept;

}  // namespace memory_detail

/// A std::allocator that puts blocks of 2 MiB or more in transparent huge pages (Linux's
/// madvise(MADV_HUGEPAGE); elsewhere, or where the kernel declines, ordinary pages).
///
/// Why: the first write to each 4 KiB page of fresh memory is a page fault. The paper run's
/// 15001 rows are 3.2 MB, about 800 faults; on the virtual machines this project is measured on
/// a fault costs about 12 us, so a run that computes its rows in 2 ms spent 10 ms more faulting
/// them in (docs/performance.md). A 2 MiB page is one fault. Stateless: all instances are equal.
template <class T>
class LargePageAllocator {
 public:
  using value_type = T;

  LargePageAllocator() noexcept = default;
  template <class U>
  LargePageAllocator(const LargePageAllocator<U>& /*other*/) noexcept {
  }  // NOLINT(google-explicit-constructor)

  [[nodiscard]] T* allocate(std::size_t count) {
    if (count > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(memory_detail::allocate_block(count * sizeof(T), alignof(T)));
  }
  void deallocate(T* block, std::size_t count) noexcept {
    memory_detail::free_block(block, count * sizeof(T), alignof(T));
  }

  template <class U>
  friend bool operator==(const LargePageAllocator& /*a*/, const LargePageAllocator<U>& /*b*/) noexcept {
    return true;
  }
};

}  // namespace legsync

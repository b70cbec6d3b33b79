#include "legsync/sim/large_page_allocator.hpp"

#include <cstdlib>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace legsync::memory_detail {
namespace {

bool is_large(std::size_t bytes) noexcept { return bytes >= kHugePageBytes; }

/// bytes rounded up to whole huge pages (aligned_alloc wants a multiple of the alignment).
std::size_t whole_huge_pages(std::size_t bytes) noexcept {
  return (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
}

/// The last large block this thread freed, kept for its next large allocation: glibc returns
/// a block this size to the system at once, and the next run would fault its pages in afresh
/// (a huge page's fault clears 2 MiB). One per thread, up to kLargestCachedBytes.
constexpr std::size_t kLargestCachedBytes = std::size_t{64} << 20;
struct CachedBlock {
  void* block = nullptr;
  std::size_t bytes = 0;  // whole huge pages
  CachedBlock() = default;
  CachedBlock(const CachedBlock&) = delete;
  CachedBlock& operator=(const CachedBlock&) = delete;
  ~CachedBlock() { std::free(block); }  // NOLINT(cppcoreguidelines-no-malloc): aligned_alloc's
};
thread_local CachedBlock cached_block;

}  // namespace

void* allocate_block(std::size_t bytes, std::size_t alignment) {
  if (!is_large(bytes)) return ::operator new(bytes, std::align_val_t(alignment));
  const std::size_t rounded = whole_huge_pages(bytes);
  if (rounded < bytes) throw std::bad_alloc();  // wrapped round
  if (cached_block.block != nullptr && cached_block.bytes >= rounded) {
    cached_block.bytes = 0;
    return std::exchange(cached_block.block, nullptr);
  }
  void* block = std::aligned_alloc(kHugePageBytes, rounded);
  if (block == nullptr) throw std::bad_alloc();
#if defined(__linux__)
  // Advice only: where transparent huge pages are off, the block is in ordinary pages.
  (void)madvise(block, rounded, MADV_HUGEPAGE);
#endif
  return block;
}

void free_block(void* block, std::size_t bytes, std::size_t alignment) noexcept {
  if (block == nullptr) return;
  if (!is_large(bytes)) {
    ::operator delete(block, std::align_val_t(alignment));
    return;
  }
  const std::size_t rounded = whole_huge_pages(bytes);
  // Keep the larger of this block and the one kept, within the cap.
  if (rounded <= kLargestCachedBytes && rounded > cached_block.bytes) {
    std::swap(block, cached_block.block);
    cached_block.bytes = rounded;
  }
  std::free(block);  // NOLINT(cppcoreguidelines-no-malloc): aligned_alloc's
}

}  // namespace legsync::memory_detail

// A counting global operator new for the tests that prove a hot path never allocates.
// Include it in exactly one source file of a test binary of its own: it replaces the
// binary's global allocation functions.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace legsync::test {
inline std::atomic<long> allocations{0};
inline int* volatile escaped = nullptr;  // keeps the control allocation from being optimized away

/// The number of operator new calls made while `work` runs.
template <class Work>
long allocations_during(Work&& work) {
  const long before = allocations.load();
  work();
  return allocations.load() - before;
}

/// The control case: an allocation the counter must see.
inline long control_allocations() {
  return allocations_during([] {
    escaped = new int(3);
    delete escaped;
  });
}
}  // namespace legsync::test

void* operator new(std::size_t size) {
  ++legsync::test::allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// Replaces the global operator new/delete with counting ones, for the allocation tests. Include it in
// exactly ONE translation unit of a test program (each allocation test is its own program), then read
// refshape::testing::NewCalls() before and after the code under test.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace refshape::testing {
inline std::atomic<long> g_new_calls{0};
inline long NewCalls() { return g_new_calls.load(std::memory_order_relaxed); }
}  // namespace refshape::testing

void* operator new(std::size_t n) {
  refshape::testing::g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  refshape::testing::g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

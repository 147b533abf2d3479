// Counts heap allocations made while `g_counting` is set, to check a steady-state "allocates
// nothing" promise. It replaces the global operator new and delete, so include it in exactly one
// source file of a test program. Not under AddressSanitizer (scripts/sanitize.sh): ASan must own
// operator new to check the heap, so SNGNN2D_COUNT_ALLOCATIONS is 0 there and the count is left
// to the normal build.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define SNGNN2D_COUNT_ALLOCATIONS 0
#else
#define SNGNN2D_COUNT_ALLOCATIONS 1
#endif
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
#if SNGNN2D_COUNT_ALLOCATIONS
void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// g++ 12 sees the replaced operator new inlined into std::allocator and flags free() here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

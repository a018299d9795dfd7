// The counting replacements of tests/common/counting_new.hpp: malloc/free underneath.
// GCC 12 at -O3 sees the replaced operator new inlined next to free() and warns of a mismatch
// that is not one (both sides use malloc/free).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include "tests/common/counting_new.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
thread_local std::uint64_t t_allocations = 0;

void count() noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
}
}  // namespace

namespace palpa::test {
std::uint64_t allocations() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}
std::uint64_t thread_allocations() noexcept {
  return t_allocations;
}
}  // namespace palpa::test

void* operator new(std::size_t size) {
  count();
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept {
  return operator new(size, t);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

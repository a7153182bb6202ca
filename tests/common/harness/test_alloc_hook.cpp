// The allocation hook counts every allocation form: each operator new (plain, array, nothrow,
// aligned, aligned nothrow) and, outside sanitizer builds, each malloc-family function. Calls go
// through volatile function pointers, so the compiler cannot elide a new/delete or malloc/free
// pair; a zero count in a no-heap test then means no allocation of any form.
#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "vigil/harness/alloc_counter.hpp"

namespace vigil::alloc {
namespace {

/// Allocations the calling thread makes in f (its frees do not count).
std::uint64_t allocations_in(const std::function<void()>& f) {
  ThreadAllocations a;
  f();
  return a.count();
}

constexpr std::align_val_t kAlign{64};

TEST(AllocHook, IsInstalled) { EXPECT_TRUE(hook_installed()); }

TEST(AllocHook, CountsEveryOperatorNewForm) {
  void* (*volatile plain)(std::size_t) = &::operator new;
  void* (*volatile array)(std::size_t) = &::operator new[];
  void* (*volatile nothrow)(std::size_t, const std::nothrow_t&) noexcept = &::operator new;
  void* (*volatile nothrow_array)(std::size_t, const std::nothrow_t&) noexcept = &::operator new[];
  void* (*volatile aligned)(std::size_t, std::align_val_t) = &::operator new;
  void* (*volatile aligned_array)(std::size_t, std::align_val_t) = &::operator new[];
  void* (*volatile aligned_nothrow)(std::size_t, std::align_val_t, const std::nothrow_t&) noexcept =
      &::operator new;
  void* (*volatile aligned_nothrow_array)(std::size_t, std::align_val_t,
                                          const std::nothrow_t&) noexcept = &::operator new[];
  EXPECT_EQ(allocations_in([&] { ::operator delete(plain(24)); }), 1u) << "new";
  EXPECT_EQ(allocations_in([&] { ::operator delete[](array(24)); }), 1u) << "new[]";
  EXPECT_EQ(allocations_in([&] { ::operator delete(nothrow(24, std::nothrow)); }), 1u)
      << "new(nothrow)";
  EXPECT_EQ(allocations_in([&] { ::operator delete[](nothrow_array(24, std::nothrow)); }), 1u)
      << "new[](nothrow)";
  EXPECT_EQ(allocations_in([&] {
              void* p = aligned(24, kAlign);
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u);
              ::operator delete(p, kAlign);
            }),
            1u)
      << "new(align)";
  EXPECT_EQ(allocations_in([&] { ::operator delete[](aligned_array(24, kAlign), kAlign); }), 1u)
      << "new[](align)";
  EXPECT_EQ(
      allocations_in([&] { ::operator delete(aligned_nothrow(24, kAlign, std::nothrow), kAlign); }),
      1u)
      << "new(align, nothrow)";
  EXPECT_EQ(allocations_in([&] {
              ::operator delete[](aligned_nothrow_array(24, kAlign, std::nothrow), kAlign);
            }),
            1u)
      << "new[](align, nothrow)";
}

// (A bare new-expression may be elided by the compiler, so containers stand for them here.)
TEST(AllocHook, CountsContainers) {
  EXPECT_GE(allocations_in([] {
              std::vector<int> v(100, 1);
              EXPECT_EQ(v.size(), 100u);
            }),
            1u);
  EXPECT_GE(allocations_in([] {
              std::string s(1000, 'x');
              EXPECT_EQ(s.size(), 1000u);
            }),
            1u);
}

TEST(AllocHook, CountsEveryMallocForm) {
  if (!counts_malloc()) GTEST_SKIP() << "sanitizer build: the sanitizer owns malloc";
  void* (*volatile m)(std::size_t) = &std::malloc;
  void* (*volatile c)(std::size_t, std::size_t) = &std::calloc;
  void* (*volatile r)(void*, std::size_t) = &std::realloc;
  void* (*volatile aa)(std::size_t, std::size_t) = &std::aligned_alloc;
  void* (*volatile ma)(std::size_t, std::size_t) = &::memalign;
  int (*volatile pm)(void**, std::size_t, std::size_t) = &::posix_memalign;
  void* (*volatile va)(std::size_t) = &::valloc;
  void* (*volatile pva)(std::size_t) = &::pvalloc;
  EXPECT_EQ(allocations_in([&] { std::free(m(24)); }), 1u) << "malloc";
  EXPECT_EQ(allocations_in([&] { std::free(c(3, 8)); }), 1u) << "calloc";
  EXPECT_EQ(allocations_in([&] { std::free(r(nullptr, 24)); }), 1u) << "realloc";
  EXPECT_EQ(allocations_in([&] { std::free(aa(64, 128)); }), 1u) << "aligned_alloc";
  EXPECT_EQ(allocations_in([&] { std::free(ma(64, 24)); }), 1u) << "memalign";
  EXPECT_EQ(allocations_in([&] {
              void* p = nullptr;
              EXPECT_EQ(pm(&p, 64, 24), 0);
              EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u);
              std::free(p);
            }),
            1u)
      << "posix_memalign";
  EXPECT_EQ(allocations_in([&] { std::free(va(24)); }), 1u) << "valloc";
  EXPECT_EQ(allocations_in([&] { std::free(pva(24)); }), 1u) << "pvalloc";
  void* p = nullptr;
  EXPECT_EQ(pm(&p, 3, 24), 22) << "posix_memalign refuses an alignment that is no power of two";
}

TEST(AllocHook, CountsOnlyThreadsThatCount) {
  constexpr int kOtherThreadAllocations = 10;
  ThreadAllocations a;
  std::thread other([] {  // not counting on this thread
    void* (*volatile plain)(std::size_t) = &::operator new;
    for (int i = 0; i < kOtherThreadAllocations; ++i) ::operator delete(plain(24));
  });
  other.join();
  // This thread allocated std::thread's start-up state (one block); the other thread's ten
  // must be missing.
  EXPECT_LT(a.count(), static_cast<std::uint64_t>(kOtherThreadAllocations));
  end_counting_this_thread();
  const std::uint64_t before = counted();
  void* (*volatile plain)(std::size_t) = &::operator new;
  ::operator delete(plain(24));
  EXPECT_EQ(counted(), before) << "counting was ended on this thread";
  begin_counting_this_thread();
}

}  // namespace
}  // namespace vigil::alloc

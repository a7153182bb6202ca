// Heap-allocation counter (harness): the hook in src/alloc_hook.cpp replaces every global
// operator new/delete form and, outside sanitizer builds, malloc & co. over glibc's. Linked
// only into executables that count (vigil-controller's report, the no-heap tests).
#pragma once

#include <cstdint>

namespace vigil::alloc {

/// True when the counting hook is linked into this program.
bool hook_installed() noexcept;
/// Starts counting allocations made by the calling thread (call when init is done).
void begin_counting_this_thread() noexcept;
/// Stops counting on the calling thread (before the report is written).
void end_counting_this_thread() noexcept;
/// Allocations counted so far, all threads: every operator new form (plain, array, nothrow,
/// aligned), and outside sanitizer builds malloc, calloc, realloc, aligned_alloc, memalign,
/// posix_memalign, valloc, pvalloc.
std::uint64_t counted() noexcept;
/// False in sanitizer builds: the sanitizer owns malloc, so only operator new is counted.
bool counts_malloc() noexcept;

/// Counts the calling thread's allocations from construction to destruction:
///   alloc::ThreadAllocations a;  work();  EXPECT_EQ(a.count(), 0u);
class ThreadAllocations {
 public:
  ThreadAllocations() noexcept : before_(counted()) { begin_counting_this_thread(); }
  ~ThreadAllocations() { end_counting_this_thread(); }
  ThreadAllocations(const ThreadAllocations&) = delete;
  ThreadAllocations& operator=(const ThreadAllocations&) = delete;
  /// Allocations since construction (other counting threads' included, if any).
  [[nodiscard]] std::uint64_t count() const noexcept { return counted() - before_; }

 private:
  std::uint64_t before_;
};

namespace detail {
/// Called by the hook on every allocation; counts when the thread is enabled.
void on_allocation() noexcept;
void mark_hook_installed() noexcept;
}  // namespace detail

}  // namespace vigil::alloc

// Counter state behind the allocation hook (the hook itself is in alloc_hook.cpp).
#include <atomic>

#include "vigil/harness/alloc_counter.hpp"

namespace vigil::alloc {
namespace {
std::atomic<std::uint64_t> g_count{0};
std::atomic<bool> g_hook{false};
thread_local bool t_counting = false;  // constant-initialised: no allocation on first use
}  // namespace

bool hook_installed() noexcept { return g_hook.load(std::memory_order_relaxed); }
void begin_counting_this_thread() noexcept { t_counting = true; }
void end_counting_this_thread() noexcept { t_counting = false; }
std::uint64_t counted() noexcept { return g_count.load(std::memory_order_relaxed); }
bool counts_malloc() noexcept {
#if defined(VIGIL_SANITIZE)
  return false;
#else
  return true;
#endif
}

namespace detail {
void on_allocation() noexcept {
  if (t_counting) g_count.fetch_add(1, std::memory_order_relaxed);
}
void mark_hook_installed() noexcept { g_hook.store(true, std::memory_order_relaxed); }
}  // namespace detail

}  // namespace vigil::alloc

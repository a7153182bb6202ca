// Heap-allocation counter for the loop thread (hook in src/alloc_counter.cpp, executable only).
#pragma once

#include <cstdint>

namespace vigil::sim::alloc {

/// True when the counting operator new / malloc hook is linked into this program.
bool hook_installed() noexcept;
/// Starts counting allocations made by the calling thread (call when init is done).
void begin_counting_this_thread() noexcept;
/// Stops counting on the calling thread (before the report is written).
void end_counting_this_thread() noexcept;
/// Allocations counted so far (operator new, malloc, calloc, realloc, aligned variants).
std::uint64_t counted() noexcept;

namespace detail {
/// Called by the hook on every allocation; counts when the thread is enabled.
void on_allocation() noexcept;
void mark_hook_installed() noexcept;
}  // namespace detail

}  // namespace vigil::sim::alloc

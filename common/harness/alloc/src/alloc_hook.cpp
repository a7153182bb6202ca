// Global allocation hook: replaces every operator new/delete form and, outside sanitizer builds,
// interposes malloc & co. over glibc's (forwarding to __libc_malloc and friends).
// Replacement allocation functions pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <cstdlib>
#include <new>

#include "vigil/harness/alloc_counter.hpp"

using vigil::alloc::detail::on_allocation;

namespace {
struct Installer {
  Installer() noexcept { vigil::alloc::detail::mark_hook_installed(); }
} const g_installer;

void* checked(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

#if !defined(VIGIL_SANITIZE)
extern "C" {
void* __libc_malloc(std::size_t);                 // NOLINT
void* __libc_calloc(std::size_t, std::size_t);    // NOLINT
void* __libc_realloc(void*, std::size_t);         // NOLINT
void* __libc_memalign(std::size_t, std::size_t);  // NOLINT
void* __libc_valloc(std::size_t);                 // NOLINT
void* __libc_pvalloc(std::size_t);                // NOLINT
void __libc_free(void*);                          // NOLINT

void* malloc(std::size_t n) {
  on_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  on_allocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  on_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* aligned_alloc(std::size_t al, std::size_t n) {
  on_allocation();
  return __libc_memalign(al, n);
}
void* memalign(std::size_t al, std::size_t n) {
  on_allocation();
  return __libc_memalign(al, n);
}
void* valloc(std::size_t n) {
  on_allocation();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  on_allocation();
  return __libc_pvalloc(n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  on_allocation();
  // EINVAL unless a power of two multiple of sizeof(void*), as glibc's own.
  if (al % sizeof(void*) != 0 || (al & (al - 1)) != 0 || al == 0) return 22;
  void* p = __libc_memalign(al, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#define VIGIL_RAW_ALLOC(n) __libc_malloc(n)
#define VIGIL_RAW_ALIGNED(al, n) __libc_memalign(al, n)
#define VIGIL_RAW_FREE(p) __libc_free(p)
#else
#define VIGIL_RAW_ALLOC(n) std::malloc(n)
#define VIGIL_RAW_ALIGNED(al, n) std::aligned_alloc(al, ((n) + (al)-1) / (al) * (al))
#define VIGIL_RAW_FREE(p) std::free(p)
#endif

namespace {
void* raw_new(std::size_t n) noexcept {
  on_allocation();
  return VIGIL_RAW_ALLOC(n ? n : 1);
}
void* raw_new_aligned(std::size_t n, std::align_val_t al) noexcept {
  on_allocation();
  return VIGIL_RAW_ALIGNED(static_cast<std::size_t>(al), n ? n : 1);
}
}  // namespace

void* operator new(std::size_t n) { return checked(raw_new(n)); }
void* operator new[](std::size_t n) { return checked(raw_new(n)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return raw_new(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return raw_new(n); }
void* operator new(std::size_t n, std::align_val_t al) { return checked(raw_new_aligned(n, al)); }
void* operator new[](std::size_t n, std::align_val_t al) { return checked(raw_new_aligned(n, al)); }
void* operator new(std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  return raw_new_aligned(n, al);
}
void* operator new[](std::size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  return raw_new_aligned(n, al);
}
void operator delete(void* p) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::size_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::size_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  VIGIL_RAW_FREE(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  VIGIL_RAW_FREE(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }

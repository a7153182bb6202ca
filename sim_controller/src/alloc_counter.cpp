// Global allocation hook, linked into vigil-controller (and tests that want it): replaces
// operator new/delete and, outside sanitizer builds, interposes malloc & co. over glibc's.
#include <cstdlib>
#include <new>

#include "vigil/sim/alloc_counter.hpp"

using vigil::sim::alloc::detail::on_allocation;

namespace {
struct Installer {
  Installer() noexcept { vigil::sim::alloc::detail::mark_hook_installed(); }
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
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  on_allocation();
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

void* operator new(std::size_t n) {
  on_allocation();
  return checked(VIGIL_RAW_ALLOC(n ? n : 1));
}
void* operator new[](std::size_t n) {
  on_allocation();
  return checked(VIGIL_RAW_ALLOC(n ? n : 1));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  on_allocation();
  return VIGIL_RAW_ALLOC(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  on_allocation();
  return VIGIL_RAW_ALLOC(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t al) {
  on_allocation();
  return checked(VIGIL_RAW_ALIGNED(static_cast<std::size_t>(al), n ? n : 1));
}
void* operator new[](std::size_t n, std::align_val_t al) {
  on_allocation();
  return checked(VIGIL_RAW_ALIGNED(static_cast<std::size_t>(al), n ? n : 1));
}
void operator delete(void* p) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::size_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::size_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { VIGIL_RAW_FREE(p); }

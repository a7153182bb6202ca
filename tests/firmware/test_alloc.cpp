// Zero heap allocations after init: global operator new / malloc hooks count every
// allocation while 10,000 cycles of a busy program and of a jog sequence run.
// Replacement allocation functions pair malloc with free on purpose.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "rig.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

void* operator new(std::size_t n) {
  note();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return ::operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n, std::align_val_t a) { return ::operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#if !defined(VIGIL_SANITIZE) && defined(__GLIBC__)
// malloc family too (glibc exports the __libc_ entry points); not under the sanitizers,
// which own malloc themselves.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
}
#endif

namespace vigil::firmware::test {
namespace {

struct Counting {
  Counting() {
    g_allocations = 0;
    g_counting = true;
  }
  ~Counting() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(Alloc, HookCountsAllocations) {  // the hook itself works (so zero below means zero)
  Counting c;
  void* p = ::operator new(24);  // a direct call: new-expressions may be elided
  const long n = c.count();
  ::operator delete(p);
  EXPECT_GE(n, 1);
}

TEST(Alloc, BusyProgramTenThousandCyclesAllocatesNothing) {
  ControllerConfig cfg = reference_config();
  cfg.heartbeat.enabled = true;
  cfg.noise.enabled = true;
  cfg.noise.amplitude_rad = 1e-4;
  Rig rig(cfg);
  std::vector<MoveSpec> prog;
  JointArray q = home_q();
  for (int i = 0; i < 8; ++i) {
    q[0] = home_q()[0] + 0.3 * (i % 3);
    q[2] = home_q()[2] - 0.2 * (i % 2);
    prog.push_back(joint_move(q, 100));
    Iso3 T = tool(cfg, q);
    T.translation() += Vec3(0.03 * (i % 2 ? 1 : -1), 0.04, -0.03);
    prog.push_back(linear_to(T, 0.1 * i, 100));
  }
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  std::uint32_t seq = 0, done = 0, restarts = 0;
  {
    Counting c;
    for (int i = 0; i < 10000; ++i) {
      if (i % 2 == 0) rig.heartbeat();
      if (i % 50 == 0) rig.send(speed_msg(40.0 + (i % 3) * 30.0, ++seq));
      if (i % 200 == 0) {
        HostMessage f;
        f.kind = HostMessageKind::PendantFeedback;
        f.seq = ++seq;
        f.beep_level = static_cast<std::uint8_t>(i % 11);
        rig.send(f);
      }
      rig.in.pendant.start_pressed =
          rig.out->program_state == ProgramState::Completed && !rig.in.pendant.start_pressed;
      if (rig.in.pendant.start_pressed) ++restarts;
      rig.step();
    }
    EXPECT_EQ(c.count(), 0);
    done = rig.out->instructions_done;
  }
  EXPECT_GT(done, 50u) << to_string(rig.out->last_stop_reason) << " fault "
                       << rig.out->fault_code;  // it really was busy
  EXPECT_GT(restarts, 2u);
}

TEST(Alloc, JogSequenceTenThousandCyclesAllocatesNothing) {
  Rig rig;
  rig.in.pendant.mode_switch = Mode::Manual;
  long moving = 0;
  {
    Counting c;
    for (int i = 0; i < 10000; ++i) {
      const int phase = (i / 60) % 14;
      rig.in.pendant.jog_mode =
          phase < 7 ? JogMode::Joint : (phase < 11 ? JogMode::World : JogMode::Tool);
      rig.in.pendant.jog_axis = static_cast<std::uint8_t>(phase < 7 ? phase : phase % 6);
      rig.in.pendant.jog_direction = (i % 60) < 45 ? ((i / 840) % 2 ? 1 : -1) : 0;
      rig.in.pendant.jog_speed_pct = 30.0 + (i % 7) * 10.0;
      rig.step();
      moving += rig.out->moving ? 1 : 0;
    }
    EXPECT_EQ(c.count(), 0);
  }
  EXPECT_GT(moving, 3000);
}

}  // namespace
}  // namespace vigil::firmware::test

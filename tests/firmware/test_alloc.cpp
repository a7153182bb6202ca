// Zero heap allocations after init: the allocation hook (common/harness/alloc: every operator
// new form, and malloc & co.) counts while 10,000 cycles of a busy program and of a jog
// sequence run.

#include <gtest/gtest.h>

#include <cstdlib>

#include "rig.hpp"
#include "vigil/harness/alloc_counter.hpp"

namespace vigil::firmware::test {
namespace {

struct Counting : alloc::ThreadAllocations {
  long count() const { return static_cast<long>(ThreadAllocations::count()); }
};

TEST(Alloc, HookCountsAllocations) {  // the hook itself works (so zero below means zero)
  ASSERT_TRUE(alloc::hook_installed());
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

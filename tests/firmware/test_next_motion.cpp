// The next-move look-ahead the controller publishes (RobotState::motion.next / next_delay_s): the
// following joint/linear instruction of the host queue, then of the program, with the DELAYs
// in between summed, at most kNextMotionLookahead instructions ahead, nothing once the program
// has completed or was aborted.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

MoveSpec with_id(MoveSpec m, std::uint32_t id) {
  m.id = id;
  return m;
}

MoveSpec delay(Scalar s, std::uint32_t id) {
  MoveSpec m;
  m.type = MoveType::Delay;
  m.delay_s = s;
  m.id = id;
  return m;
}

JointArray pose_a() { return {0.6, -0.9, 2.6, 0.0, 1.0, 0.4, 0.3, 0.0}; }
JointArray pose_b() { return {0.0, -1.1, 2.9, 0.4, 0.8, -0.2, -0.4, 0.0}; }

// Every field of the published next move equals the instruction as written (Cartesian target
// not resolved).
void expect_same_spec(const MoveSpec& got, const MoveSpec& want, const char* where) {
  EXPECT_EQ(got.type, want.type) << where;
  EXPECT_EQ(got.id, want.id) << where;
  EXPECT_EQ(got.cartesian_target, want.cartesian_target) << where;
  EXPECT_EQ(got.q_target_rad, want.q_target_rad) << where;
  EXPECT_EQ(got.p_target_m, want.p_target_m) << where;
  EXPECT_EQ(got.quat_target_wxyz, want.quat_target_wxyz) << where;
  EXPECT_EQ(got.table_target_rad, want.table_target_rad) << where;
  EXPECT_EQ(got.speed_pct, want.speed_pct) << where;
  EXPECT_EQ(got.accel_pct, want.accel_pct) << where;
  EXPECT_EQ(got.decel_pct, want.decel_pct) << where;
}

TEST(NextMotion, FollowingProgramMoveWithTheDelaysBetweenSummed) {
  Rig rig;
  const ControllerConfig cfg = reference_config();
  Iso3 T = tool(cfg, pose_a());
  T.translation() += Vec3(0.0, 0.05, -0.04);
  MoveSpec line = with_id(linear_to(T, 0.1, 70.0), 4);
  line.accel_pct = 80.0;
  line.decel_pct = 60.0;
  const std::vector<MoveSpec> prog = {with_id(joint_move(pose_a(), 80.0), 1), delay(0.2, 2),
                                      delay(0.3, 3), line, with_id(joint_move(pose_b(), 90.0), 5)};
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  // What must be published while instruction `id` runs: the next motion's index and the delay.
  struct Want {
    int next_index;  // -1: none
    Scalar delay_s;
  };
  const std::map<std::uint32_t, Want> want = {
      {1, {3, 0.5}}, {2, {3, 0.3}}, {3, {3, 0.0}}, {4, {4, 0.0}}, {5, {-1, 0.0}}};
  std::map<std::uint32_t, int> seen;
  int idle_between = 0;
  for (int k = 0; k < 3000 && rig.out->program_state != ProgramState::Completed; ++k) {
    const StepOutput& o = rig.step();
    const protocol::MotionState& m = o.motion;
    std::uint32_t id = 0;
    if (o.current.active) {
      id = m.spec.id;
    } else {
      // Between two moves (the cycle a move is done): the next is what follows the done one.
      ++idle_between;
      if (o.program_state == ProgramState::Completed) break;
      // Ids are 1-based program lines: the instruction after the done one starts next cycle;
      // the next motion published now is the first joint/linear from it on.
      const std::uint32_t upcoming = o.instructions_done + 1;
      const Want& w = want.at(upcoming);
      if (prog[upcoming - 1].type != MoveType::Delay) {
        // The upcoming instruction itself is the next motion.
        expect_same_spec(m.next, prog[upcoming - 1], "between moves");
        EXPECT_EQ(m.next_delay_s, 0.0);
      } else {
        ASSERT_GE(w.next_index, 0);
        expect_same_spec(m.next, prog[static_cast<std::size_t>(w.next_index)],
                         "between moves, delay ahead");
        // The upcoming DELAY counts too.
        EXPECT_NEAR(m.next_delay_s, w.delay_s + prog[upcoming - 1].delay_s, 1e-15);
      }
      continue;
    }
    ++seen[id];
    const Want& w = want.at(id);
    if (w.next_index < 0) {
      EXPECT_EQ(m.next.type, MoveType::None) << "the last move has no next, cycle " << k;
      EXPECT_EQ(m.next_delay_s, 0.0);
    } else {
      expect_same_spec(m.next, prog[static_cast<std::size_t>(w.next_index)], "running");
      EXPECT_NEAR(m.next_delay_s, w.delay_s, 1e-15) << "while " << id << " runs";
    }
  }
  ASSERT_EQ(rig.out->program_state, ProgramState::Completed);
  EXPECT_EQ(rig.out->instructions_done, 5u);
  for (std::uint32_t id = 1; id <= 5; ++id)
    EXPECT_GT(seen[id], 0) << "instruction " << id << " never observed";
  EXPECT_GT(idle_between, 0);
  // Completed: nothing ahead, and it stays so.
  for (int k = 0; k < 5; ++k) {
    const StepOutput& o = rig.step();
    EXPECT_EQ(o.motion.next.type, MoveType::None);
    EXPECT_EQ(o.motion.next_delay_s, 0.0);
  }
}

TEST(NextMotion, ReadyProgramPublishesItsFirstMoveWhileHeld) {
  ControllerConfig cfg = reference_config();
  cfg.heartbeat.enabled = true;  // no heartbeat yet: Waiting holds the program at Ready
  Rig rig(cfg);
  const std::vector<MoveSpec> prog = {delay(0.25, 1), with_id(joint_move(pose_a()), 2)};
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  rig.run(3);
  ASSERT_EQ(rig.out->program_state, ProgramState::Ready);
  ASSERT_FALSE(rig.out->current.active);
  expect_same_spec(rig.out->motion.next, prog[1], "ready");
  EXPECT_DOUBLE_EQ(rig.out->motion.next_delay_s, 0.25);
}

TEST(NextMotion, HostQueuedMotionComesBeforeTheProgram) {
  Rig rig;
  const std::vector<MoveSpec> prog = {with_id(joint_move(pose_a(), 30.0), 1),
                                      with_id(joint_move(pose_b()), 2)};
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  rig.run(3);
  ASSERT_TRUE(rig.out->current.active);
  ASSERT_EQ(rig.out->motion.spec.id, 1u);
  expect_same_spec(rig.out->motion.next, prog[1], "program only");

  // The PC queues a DELAY then a joint move: they run before program line 2, so they are next.
  const MoveSpec host_delay = delay(0.15, 100);
  const MoveSpec host_move = with_id(joint_move(home_q(), 55.0), 101);
  rig.send(motion_msg(host_delay, 1));
  rig.send(motion_msg(host_move, 2));
  rig.step();  // received
  rig.step();  // applied (the controller applies a cycle's messages at the next cycle)
  ASSERT_EQ(rig.out->motion.queue_length, 2u);
  ASSERT_EQ(rig.out->motion.spec.id, 1u);
  expect_same_spec(rig.out->motion.next, host_move, "host queue");
  EXPECT_DOUBLE_EQ(rig.out->motion.next_delay_s, 0.15);

  // During the host DELAY the host move is next (no delay left before it) and during the host
  // move the program's line 2 is.
  bool saw_delay = false, saw_host_move = false;
  for (int k = 0; k < 3000 && rig.out->program_state != ProgramState::Completed; ++k) {
    const StepOutput& o = rig.step();
    if (!o.current.active) continue;
    if (o.motion.spec.id == 100) {
      saw_delay = true;
      expect_same_spec(o.motion.next, host_move, "during the host delay");
      EXPECT_EQ(o.motion.next_delay_s, 0.0);
    } else if (o.motion.spec.id == 101) {
      saw_host_move = true;
      expect_same_spec(o.motion.next, prog[1], "during the host move");
      EXPECT_EQ(o.motion.next_delay_s, 0.0);
    } else if (o.motion.spec.id == 2) {
      EXPECT_TRUE(saw_host_move) << "program line 2 ran before the queued host move";
      EXPECT_EQ(o.motion.next.type, MoveType::None);
    }
  }
  EXPECT_TRUE(saw_delay);
  EXPECT_TRUE(saw_host_move);
  EXPECT_EQ(rig.out->program_state, ProgramState::Completed);
}

TEST(NextMotion, DelaysInTheHostQueueAddToTheProgramsNextMove) {
  Rig rig;
  const std::vector<MoveSpec> prog = {with_id(joint_move(pose_a(), 30.0), 1), delay(0.4, 2),
                                      with_id(joint_move(pose_b()), 3)};
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  rig.run(2);
  rig.send(motion_msg(delay(0.125, 100), 1));
  rig.run(2);
  ASSERT_EQ(rig.out->motion.spec.id, 1u);
  ASSERT_EQ(rig.out->motion.queue_length, 1u);
  // Queue (0.125 s) then the program (0.4 s) up to line 3.
  expect_same_spec(rig.out->motion.next, prog[2], "queue delay + program");
  EXPECT_DOUBLE_EQ(rig.out->motion.next_delay_s, 0.525);
}

TEST(NextMotion, HostMotionWithoutAProgram) {
  Rig rig;
  const MoveSpec a = with_id(joint_move(pose_a(), 40.0), 7);
  const MoveSpec b = with_id(joint_move(pose_b(), 40.0), 8);
  rig.send(motion_msg(a, 1));
  rig.send(motion_msg(b, 2));
  bool saw_a = false, saw_b = false;
  for (int k = 0; k < 3000; ++k) {
    const StepOutput& o = rig.step();
    if (!o.current.active) {
      if (saw_b) break;
      continue;
    }
    if (o.motion.spec.id == 7) {
      saw_a = true;
      expect_same_spec(o.motion.next, b, "during a");
    } else if (o.motion.spec.id == 8) {
      saw_b = true;
      EXPECT_EQ(o.motion.next.type, MoveType::None);
    }
  }
  EXPECT_TRUE(saw_a);
  EXPECT_TRUE(saw_b);
  EXPECT_EQ(rig.out->motion.next.type, MoveType::None);
}

// A move followed by n DELAYs and then a joint move.
std::vector<MoveSpec> delays_then_move(std::size_t n) {
  std::vector<MoveSpec> p;
  p.push_back(with_id(joint_move(pose_a(), 30.0), 1));
  for (std::size_t i = 0; i < n; ++i) p.push_back(delay(0.05, static_cast<std::uint32_t>(2 + i)));
  p.push_back(with_id(joint_move(pose_b()), static_cast<std::uint32_t>(2 + n)));
  return p;
}

TEST(NextMotion, LooksAtMostTheLookaheadInstructionsAhead) {
  static_assert(kNextMotionLookahead >= 2);
  {
    // kNextMotionLookahead - 1 DELAYs: the move is the kNextMotionLookahead-th instruction.
    Rig rig;
    const auto prog = delays_then_move(kNextMotionLookahead - 1);
    ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
    rig.run(2);
    ASSERT_EQ(rig.out->motion.spec.id, 1u);
    expect_same_spec(rig.out->motion.next, prog.back(), "within the look-ahead");
    EXPECT_NEAR(rig.out->motion.next_delay_s, 0.05 * static_cast<Scalar>(kNextMotionLookahead - 1),
                1e-12);
  }
  {
    // kNextMotionLookahead DELAYs: the move lies beyond; nothing is published (no delay either).
    Rig rig;
    const auto prog = delays_then_move(kNextMotionLookahead);
    ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
    rig.run(2);
    ASSERT_EQ(rig.out->motion.spec.id, 1u);
    EXPECT_EQ(rig.out->motion.next.type, MoveType::None);
    EXPECT_EQ(rig.out->motion.next_delay_s, 0.0);
    // Once the first DELAY runs the move is within reach again, with the remaining DELAYs.
    const int n = rig.run_until(
        [](const StepOutput& o) { return o.current.active && o.motion.spec.id == 2; }, 3000);
    ASSERT_GT(n, 0);
    expect_same_spec(rig.out->motion.next, prog.back(), "after the first delay started");
    EXPECT_NEAR(rig.out->motion.next_delay_s, 0.05 * static_cast<Scalar>(kNextMotionLookahead - 1),
                1e-12);
  }
  {
    // The queue counts towards the look-ahead: host DELAYs plus program DELAYs.
    Rig rig;
    const auto prog = delays_then_move(3);
    ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
    rig.run(2);
    for (std::uint32_t i = 0; i < kNextMotionLookahead - 3; ++i)
      rig.send(motion_msg(delay(0.01, 200 + i), i + 1));
    rig.run(2);
    ASSERT_EQ(rig.out->motion.spec.id, 1u);
    ASSERT_EQ(rig.out->motion.queue_length, kNextMotionLookahead - 3);
    EXPECT_EQ(rig.out->motion.next.type, MoveType::None);
  }
}

TEST(NextMotion, NoneOnceTheProgramIsAborted) {
  for (const bool host : {false, true}) {
    Rig rig;
    const std::vector<MoveSpec> prog = {with_id(joint_move(pose_a(), 40.0), 1), delay(0.2, 2),
                                        with_id(joint_move(pose_b()), 3)};
    ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
    rig.run(15);
    ASSERT_TRUE(rig.out->current.active);
    ASSERT_TRUE(rig.out->moving);
    expect_same_spec(rig.out->motion.next, prog[2], "before the stop");
    if (host) {
      HostMessage e;
      e.kind = HostMessageKind::EStop;
      e.seq = 1;
      rig.send(e);
    } else {
      rig.in.pendant.estop_pressed = true;
    }
    const int n = rig.run_until(
        [](const StepOutput& o) { return o.program_state == ProgramState::Aborted; }, 500);
    ASSERT_GT(n, 0) << (host ? "host" : "pendant");
    EXPECT_EQ(rig.out->motion.next.type, MoveType::None);
    EXPECT_EQ(rig.out->motion.next_delay_s, 0.0);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(rig.step().motion.next.type, MoveType::None);
  }
}

}  // namespace
}  // namespace vigil::firmware::test

// V+-like program parser: every instruction and every error names file:line.
#include <gtest/gtest.h>

#include "vigil/program/program.hpp"

namespace vigil::program {
namespace {

kinematics::ArmKinematics make_arm() {
  kinematics::ArmKinematics a;
  const double lo[6] = {-170, -190, -29, -190, -120, -360};
  const double hi[6] = {170, 45, 256, 190, 120, 360};
  for (int j = 0; j < 6; ++j) {
    a.q_min[j] = deg2rad(lo[j]);
    a.q_max[j] = deg2rad(hi[j]);
    a.qd_max[j] = deg2rad(300);
  }
  return a;
}

struct Fixture : ::testing::Test {
  kinematics::ArmKinematics arm = make_arm();
  ProgramContext ctx;
  void SetUp() override {
    ctx.arm = &arm;
    ctx.dof = 7;
    ctx.table_q_index = 6;
    for (int j = 0; j < 6; ++j) {
      ctx.q_min_rad[j] = arm.q_min[j];
      ctx.q_max_rad[j] = arm.q_max[j];
    }
    ctx.q_min_rad[6] = deg2rad(-360);
    ctx.q_max_rad[6] = deg2rad(360);
    ctx.initial_q_rad[6] = deg2rad(10);
  }
  Error<ProgramError> error_of(const std::string& text) {
    auto r = parse_program_text(text, "p.prg", ctx);
    EXPECT_FALSE(r.ok()) << "accepted: " << text;
    return r.ok() ? Error<ProgramError>{} : r.error();
  }
  Program ok(const std::string& text) {
    auto r = parse_program_text(text, "p.prg", ctx);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r).value() : Program{};
  }
};

// A reachable tool pose in the base frame: the flange pose at a comfortable joint set.
std::string reachable_trans(const kinematics::ArmKinematics& arm) {
  const ArmJoints q{0.0, deg2rad(-60), deg2rad(150), 0.0, deg2rad(-40), 0.0};
  const Iso3 T = arm.T_world_base.inverse() * arm.tool_pose(q);
  // ZYZ angles of T: R = Rz(a) Ry(b) Rz(c).
  const Mat3 R = T.linear();
  const double b = std::atan2(std::hypot(R(2, 0), R(2, 1)), R(2, 2));
  const double a = std::atan2(R(1, 2), R(0, 2));
  const double c = std::atan2(R(2, 1), -R(2, 0));
  char buf[256];
  std::snprintf(buf, sizeof buf, "TRANS(%.6f, %.6f, %.6f, %.6f, %.6f, %.6f)",
                T.translation().x() * 1e3, T.translation().y() * 1e3, T.translation().z() * 1e3,
                rad2deg(a), rad2deg(b), rad2deg(c));
  return buf;
}

TEST_F(Fixture, ParsesAllInstructions) {
  const std::string trans = reachable_trans(arm);
  const auto p =
      ok(".PROGRAM tour()\n"
         "  ; a comment line\n"
         "  SPEED 50 ALWAYS\n"
         "  ACCEL 80, 60\n"
         "  MOVE #PPOINT(0, -90, 180, 0, 0, 0)   ; home\n"
         "  SPEED 20\n"
         "  MOVE #PPOINT(10, -80, 170, 0, 10, 0, 45)\n"
         "  MOVE " +
         trans +
         "\n"
         "  move " +
         trans +
         "\n"
         "  MOVES " +
         trans +
         "\n"
         "  DELAY 0.5\n"
         ".END\n");
  EXPECT_EQ(p.name, "tour");
  ASSERT_EQ(p.moves.size(), 6u);
  const auto& m0 = p.moves[0];
  EXPECT_EQ(m0.type, firmware::MoveType::Joint);
  EXPECT_FALSE(m0.cartesian_target);
  EXPECT_DOUBLE_EQ(m0.speed_pct, 50.0);
  EXPECT_DOUBLE_EQ(m0.accel_pct, 80.0);
  EXPECT_DOUBLE_EQ(m0.decel_pct, 60.0);
  EXPECT_NEAR(m0.q_target_rad[2], deg2rad(180), 1e-12);
  EXPECT_NEAR(m0.q_target_rad[6], deg2rad(10), 1e-12);  // table keeps its initial angle
  EXPECT_EQ(m0.id, 5u);                                 // source line
  EXPECT_DOUBLE_EQ(p.moves[1].speed_pct, 20.0);         // SPEED without ALWAYS: this move only
  EXPECT_NEAR(p.moves[1].q_target_rad[6], deg2rad(45), 1e-12);
  EXPECT_DOUBLE_EQ(p.moves[2].speed_pct, 50.0);
  EXPECT_TRUE(p.moves[2].cartesian_target);
  EXPECT_EQ(p.moves[2].type, firmware::MoveType::Joint);
  EXPECT_NEAR(p.moves[2].table_target_rad, deg2rad(45), 1e-12);  // table stays where it went
  EXPECT_EQ(p.moves[3].type, firmware::MoveType::Joint);         // lower-case keywords
  EXPECT_EQ(p.moves[4].type, firmware::MoveType::Linear);
  EXPECT_TRUE(p.moves[4].cartesian_target);
  EXPECT_EQ(p.moves[5].type, firmware::MoveType::Delay);
  EXPECT_DOUBLE_EQ(p.moves[5].delay_s, 0.5);
}

TEST_F(Fixture, CartesianTargetIsTheWorldPoseOfTrans) {
  const std::string trans = reachable_trans(arm);
  const auto p = ok("MOVE " + trans + "\n");
  ASSERT_EQ(p.moves.size(), 1u);
  const ArmJoints q{0.0, deg2rad(-60), deg2rad(150), 0.0, deg2rad(-40), 0.0};
  const Iso3 T = arm.tool_pose(q);
  EXPECT_NEAR(p.moves[0].p_target_m[0], T.translation().x(), 1e-6);
  EXPECT_NEAR(p.moves[0].p_target_m[1], T.translation().y(), 1e-6);
  EXPECT_NEAR(p.moves[0].p_target_m[2], T.translation().z(), 1e-6);
  const Quat qt(T.linear());
  const Quat qp(p.moves[0].quat_target_wxyz[0], p.moves[0].quat_target_wxyz[1],
                p.moves[0].quat_target_wxyz[2], p.moves[0].quat_target_wxyz[3]);
  EXPECT_NEAR(std::abs(qt.dot(qp)), 1.0, 1e-9);
}

TEST(ProgramTrans, EulerZyzAsVplus) {
  // Pitch 180: tool z axis points down; yaw and roll both turn about z.
  const Iso3 T = trans_to_pose(100, 200, 300, 0, 180, 0);
  EXPECT_NEAR((T.linear() * Vec3::UnitZ() - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((T.translation() - Vec3(0.1, 0.2, 0.3)).norm(), 0.0, 1e-15);
  const Iso3 Y = trans_to_pose(0, 0, 0, 90, 0, 0);
  EXPECT_NEAR((Y.linear() * Vec3::UnitX() - Vec3::UnitY()).norm(), 0.0, 1e-12);
  const Iso3 A = trans_to_pose(0, 0, 0, 30, 40, 50);
  const Mat3 R = (Eigen::AngleAxisd(deg2rad(30), Vec3::UnitZ()) *
                  Eigen::AngleAxisd(deg2rad(40), Vec3::UnitY()) *
                  Eigen::AngleAxisd(deg2rad(50), Vec3::UnitZ()))
                     .toRotationMatrix();
  EXPECT_NEAR((A.linear() - R).norm(), 0.0, 1e-12);
}

TEST_F(Fixture, ErrorsNameFileAndLine) {
  struct Case {
    std::string text;
    ProgramError code;
    std::string where;
  };
  const std::vector<Case> cases = {
      {"SPEED 50\nJUMP 3\n", ProgramError::Syntax, "p.prg:2:"},
      {"SPEED 0\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"SPEED 150 ALWAYS\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"SPEED 50 SOMETIMES\n", ProgramError::Syntax, "p.prg:1:"},
      {"SPEED fast\n", ProgramError::Syntax, "p.prg:1:"},
      {"SPEED\n", ProgramError::Syntax, "p.prg:1:"},
      {"ACCEL 0\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"ACCEL 50, 200\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"ACCEL 1 2 3\n", ProgramError::Syntax, "p.prg:1:"},
      {"\n\nMOVES #PPOINT(0, -90, 180, 0, 0, 0)\n", ProgramError::Structure, "p.prg:3:"},
      {"MOVE #PPOINT(0, -90, 180, 0, 0)\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE #PPOINT(0, -90, 180, 0, 0, 0, 0, 0)\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE #PPOINT(0, -90, 1x0, 0, 0, 0)\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE #PPOINT 0, -90, 180, 0, 0, 0\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE #PPOINT(0, -90, 300, 0, 0, 0)\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"MOVE #PPOINT(0, -90, 180, 0, 0, 0, 400)\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"MOVE TRANS(5000, 0, 0, 0, 180, 0)\n", ProgramError::Unreachable, "p.prg:1:"},
      {"MOVE TRANS(100, 0, 0)\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE HERE\n", ProgramError::Syntax, "p.prg:1:"},
      {"MOVE\n", ProgramError::Syntax, "p.prg:1:"},
      {"DELAY -1\n", ProgramError::OutOfRange, "p.prg:1:"},
      {"DELAY\n", ProgramError::Syntax, "p.prg:1:"},
      {"DELAY 1 2\n", ProgramError::Syntax, "p.prg:1:"},
      {"DELAY nan\n", ProgramError::Syntax, "p.prg:1:"},
      {"DELAY 1\n.END\n", ProgramError::Structure, "p.prg:2:"},
      {".PROGRAM a()\nDELAY 1\n", ProgramError::Structure, "p.prg:"},
      {".PROGRAM a()\nDELAY 1\n.END\nDELAY 1\n", ProgramError::Structure, "p.prg:4:"},
      {"DELAY 1\n.PROGRAM a()\n.END\n", ProgramError::Structure, "p.prg:2:"},
      {".PROGRAM\nDELAY 1\n.END\n", ProgramError::Syntax, "p.prg:1:"},
      {"; only comments\n\n", ProgramError::Structure, "p.prg:"},
  };
  for (const auto& c : cases) {
    const auto e = error_of(c.text);
    EXPECT_EQ(e.code, c.code) << c.text << " -> " << e.message;
    EXPECT_EQ(e.message.rfind(c.where, 0), 0u) << c.text << " -> " << e.message;
  }
}

TEST_F(Fixture, TooManyInstructions) {
  ctx.max_instructions = 3;
  const auto e = error_of("DELAY 1\nDELAY 1\nDELAY 1\nDELAY 1\n");
  EXPECT_EQ(e.code, ProgramError::Structure);
  EXPECT_EQ(e.message.rfind("p.prg:4:", 0), 0u) << e.message;
}

TEST_F(Fixture, MissingFile) {
  auto r = parse_program("/nonexistent/x.prg", ctx);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ProgramError::FileNotFound);
  EXPECT_NE(r.error().message.find("/nonexistent/x.prg"), std::string::npos);
}

TEST(ProgramErrors, HaveNames) {
  for (int i = 0; i <= static_cast<int>(ProgramError::Structure); ++i) {
    EXPECT_STRNE(to_string(static_cast<ProgramError>(i)), "unknown program error");
  }
}

}  // namespace
}  // namespace vigil::program

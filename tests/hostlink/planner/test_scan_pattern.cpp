// Scan patterns: spacing, standoff, view direction, passes, parameter errors.
#include <gtest/gtest.h>

#include <cmath>

#include "vigil/planner/scan_pattern.hpp"

namespace vigil::planner {
namespace {

void expect_spacing(const ScanPath& s, Scalar max_step_m) {
  for (std::size_t i = 1; i < s.size(); ++i) {
    const Scalar d = (s.T_part_tool[i].translation() - s.T_part_tool[i - 1].translation()).norm();
    EXPECT_LE(d, max_step_m * (1 + 1e-9)) << "step " << i;
    EXPECT_GT(d, 0.0) << "repeated pose at step " << i;
  }
  for (const Iso3& T : s.T_part_tool) {
    EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
    EXPECT_NEAR((T.linear().transpose() * T.linear() - Mat3::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(ScanPattern, CylindricalRingsLookAtTheAxisAtTheStandoff) {
  ScanParams p;
  p.kind = PatternKind::Cylindrical;
  p.part_radius_m = 0.05;
  p.part_height_m = 0.09;
  p.passes = 3;
  p.standoff_m = 0.1;
  p.speed_m_s = 0.05;
  p.dt_s = 0.2;
  auto s = make_scan(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_spacing(*s, 0.01);
  // Ring circumference 2 pi 0.15 = 0.942 m at 1 cm: 95 steps each; two 3 cm climbs of 3.
  EXPECT_EQ(s->size(), 1 + 95 * 3 + 3 * 2);
  for (std::size_t i = 0; i < s->size(); ++i) {
    const Iso3& T = s->T_part_tool[i];
    const Vec3 pos = T.translation();
    EXPECT_NEAR(std::hypot(pos.x(), pos.y()), 0.15, 1e-12);
    // z axis points at the part's axis, horizontally.
    const Vec3 z = T.linear().col(2);
    EXPECT_NEAR(z.dot(-Vec3(pos.x(), pos.y(), 0).normalized()), 1.0, 1e-12);
    if (s->pass[i] >= 0) {
      EXPECT_NEAR(pos.z(), 0.09 * (s->pass[i] + 0.5) / 3, 1e-12);
    }
  }
  EXPECT_EQ(s->pass.front(), 0);
  EXPECT_EQ(s->pass.back(), 2);
}

TEST(ScanPattern, SphericalAndGridKeepTheStandoff) {
  ScanParams p;
  p.kind = PatternKind::Spherical;
  p.passes = 2;
  auto s = make_scan(p);
  ASSERT_TRUE(s.ok());
  expect_spacing(*s, p.speed_m_s * p.dt_s);
  const Vec3 c(0, 0, 0.5 * p.part_height_m);
  for (const Iso3& T : s->T_part_tool) {
    EXPECT_NEAR((T.translation() - c).norm(), p.part_radius_m + p.standoff_m, 1e-12);
    EXPECT_NEAR(T.linear().col(2).dot((c - T.translation()).normalized()), 1.0, 1e-12);
  }
  p.kind = PatternKind::Grid;
  p.passes = 4;
  auto g = make_scan(p);
  ASSERT_TRUE(g.ok());
  expect_spacing(*g, p.speed_m_s * p.dt_s);
  for (const Iso3& T : g->T_part_tool) {
    EXPECT_NEAR(T.translation().z(), p.part_height_m + p.standoff_m, 1e-12);
    EXPECT_NEAR(T.linear().col(2).z(), -1.0, 1e-12);
    EXPECT_LE(std::abs(T.translation().x()), 0.5 * p.grid_size_x_m + 1e-12);
  }
}

TEST(ScanPattern, BadParametersNameTheField) {
  ScanParams p;
  p.speed_m_s = 0.0;
  auto s = make_scan(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ScanError::InvalidParameter);
  EXPECT_NE(s.error().message.find("speed"), std::string::npos);
  p = ScanParams{};
  p.passes = 0;
  EXPECT_NE(make_scan(p).error().message.find("passes"), std::string::npos);
  p = ScanParams{};
  p.dt_s = 1e-4;
  auto big = make_scan(p, 500);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().code, ScanError::TooManySteps);
  PatternKind k{};
  EXPECT_TRUE(parse_pattern("spherical", k));
  EXPECT_EQ(k, PatternKind::Spherical);
  EXPECT_FALSE(parse_pattern("helix", k));
}

}  // namespace
}  // namespace vigil::planner

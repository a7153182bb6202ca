// Ground truth of the emulator: contacts, minimum clearance and its pair, the bounded query
// against the exhaustive one, and no heap in the per-cycle update.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/harness/alloc_counter.hpp"
#include "vigil/sim/ground_truth.hpp"

namespace {

using vigil::JointArray;
using vigil::Scalar;

const vigil::cell::CellModel& cell() {
  static const vigil::cell::CellModel c = [] {
    auto r = vigil::cell::load_cell(vigil::cell::reference_cell_dir());
    if (!r) {
      ADD_FAILURE() << r.error().message;
      return vigil::cell::CellModel{};
    }
    return std::move(*r);
  }();
  return c;
}

// Joints that put the tool centre point at p (world, m) with the probe pointing down.
JointArray pointing_down_at(const vigil::Vec3& p) {
  vigil::Iso3 T = vigil::Iso3::Identity();
  T.linear() = Eigen::AngleAxisd(vigil::kPi, vigil::Vec3::UnitX()).toRotationMatrix();
  T.translation() = p;
  vigil::ArmJoints seed{};
  for (std::size_t i = 0; i < vigil::kArmJoints; ++i) seed[i] = cell().home[i];
  vigil::ArmJoints q{};
  EXPECT_TRUE(cell().arm.solve_nearest(T, seed, q)) << p.transpose();
  JointArray out = cell().home;
  for (std::size_t i = 0; i < vigil::kArmJoints; ++i) out[i] = q[i];
  return out;
}

}  // namespace

TEST(GroundTruth, HomeIsClearAndTheProbeInThePartIsAContact) {
  auto gt = vigil::sim::GroundTruth::create(cell());
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  auto& g = **gt;
  EXPECT_GT(g.pair_count(), 20u);
  EXPECT_TRUE(std::isnan(g.last_clearance_mm()));
  const auto& home = g.update(cell().home);
  EXPECT_FALSE(home.contact);
  EXPECT_GT(home.clearance_m, 0.0);
  EXPECT_EQ(g.contacts(), 0u);
  EXPECT_EQ(g.first_contact_s(), -1.0);

  // Above the part (part top at z = 0.34 m; the lens is 45 mm above the TCP): clear.
  const auto& above = g.update(pointing_down_at({0.42, 0.0, 0.45}));
  EXPECT_FALSE(above.contact);
  EXPECT_GT(above.clearance_m, 0.0);
  EXPECT_LT(above.clearance_m, 0.10);
  // TCP 90 mm below the part's top: the lens is inside the part.
  const auto& inside = g.update(pointing_down_at({0.42, 0.0, 0.25}));
  EXPECT_TRUE(inside.contact);
  EXPECT_LT(inside.clearance_m, 0.0);
  EXPECT_EQ(g.contacts(), 1u);
  EXPECT_DOUBLE_EQ(g.first_contact_s(), 2 * 0.016);
  EXPECT_LT(g.min_clearance_m(), 0.0);
  const std::string pair = g.min_pair_name();
  EXPECT_NE(pair.find("part"), std::string::npos) << pair;
  EXPECT_NE(pair.find("probe"), std::string::npos) << pair;
  EXPECT_LT(g.last_clearance_mm(), 0.0);
  // Back out: the contact count stays, the minimum is kept.
  g.update(cell().home);
  EXPECT_EQ(g.contacts(), 1u);
  EXPECT_EQ(g.cycles(), 4u);
  EXPECT_LT(g.min_clearance_m(), 0.0);
}

// The bounded query (exact only within exact_within_m) must agree with the exhaustive
// per-pair query on contact, and on the clearance whenever that is below the bound.
TEST(GroundTruth, BoundedQueryAgreesWithExhaustiveQuery) {
  vigil::sim::GroundTruthOptions opt;
  opt.exact_within_m = 0.10;
  auto gt = vigil::sim::GroundTruth::create(cell(), opt);
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  auto oracle = vigil::cell::scene_from_cell(cell());
  ASSERT_TRUE(oracle.ok());
  vigil::geometry::ClearanceRequest req;
  req.per_pair = true;
  auto res = std::make_unique<vigil::geometry::ClearanceResult>();
  std::mt19937_64 rng(12345);
  int contacts = 0, near = 0;
  for (int k = 0; k < 400; ++k) {
    JointArray q = cell().home;
    for (std::size_t j = 0; j < vigil::kArmJoints; ++j) {
      std::uniform_real_distribution<Scalar> u(cell().arm.q_min[j], cell().arm.q_max[j]);
      q[j] = u(rng);
    }
    q[6] = std::uniform_real_distribution<Scalar>(-vigil::kPi, vigil::kPi)(rng);
    const auto s = (*gt)->update(q);
    oracle->clearance(q, req, *res);
    const bool oracle_contact = res->collision || res->min_distance < 0.0;
    ASSERT_EQ(s.contact, oracle_contact)
        << "case " << k << ": " << s.clearance_m << " vs " << res->min_distance;
    if (oracle_contact) ++contacts;
    if (res->min_distance < opt.exact_within_m) {
      ++near;
      EXPECT_NEAR(s.clearance_m, res->min_distance, 1e-6) << "case " << k;
    } else {
      EXPECT_GT(s.clearance_m, 0.0);
      EXPECT_LE(s.clearance_m, res->min_distance + 1e-9) << "a lower bound, case " << k;
    }
  }
  // Random joint values hit something often; the sample must exercise both branches.
  EXPECT_GT(contacts, 20);
  EXPECT_GT(near, contacts);
}

TEST(GroundTruth, UpdateDoesNotAllocate) {
  auto gt = vigil::sim::GroundTruth::create(cell());
  ASSERT_TRUE(gt.ok());
  auto& g = **gt;
  ASSERT_TRUE(vigil::alloc::hook_installed());
  JointArray q = cell().home;
  g.update(q);  // warm-up
  vigil::alloc::begin_counting_this_thread();
  const std::uint64_t before = vigil::alloc::counted();
  for (int k = 0; k < 2000; ++k) {
    q[0] = 0.8 * std::sin(k * 0.01);
    q[1] = cell().home[1] + 0.6 * std::sin(k * 0.013);
    q[6] = k * 0.002;
    g.update(q);
  }
  const std::uint64_t after = vigil::alloc::counted();
  vigil::alloc::end_counting_this_thread();
  EXPECT_EQ(after - before, 0u);
  EXPECT_EQ(g.cycles(), 2001u);
  EXPECT_GT(g.query_cost().count(), 0u);
}

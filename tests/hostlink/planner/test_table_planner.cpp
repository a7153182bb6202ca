// Ray shooting and the DP optimum on synthetic maps: limits, forbidden cells, optimality.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "vigil/planner/table_planner.hpp"

namespace vigil::planner {
namespace {

constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();

TableLimits limits_deg(Scalar omega_deg_s, Scalar alpha_deg_s2, bool continuous = true) {
  TableLimits l;
  l.omega_max_rad_s = deg2rad(omega_deg_s);
  l.alpha_max_rad_s2 = deg2rad(alpha_deg_s2);
  l.continuous = continuous;
  return l;
}

/// Random map: smooth-ish values with forbidden blobs.
ConfigMap random_map(std::mt19937& rng, std::size_t rows, std::size_t cols, double p_zero) {
  ConfigMap m(rows, cols, 1.0F);
  std::uniform_real_distribution<float> u(0.05F, 1.0F);
  std::bernoulli_distribution zero(p_zero);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) m.at(r, c) = zero(rng) ? 0.0F : u(rng);
  }
  return m;
}

/// Checks a path against the lattice rules independently of TableLattice::step_cost.
void expect_legal(const TableLattice& l, const std::vector<int>& p, const TableLimits& lim) {
  ASSERT_EQ(p.size(), l.steps());
  const Scalar delta = l.delta_rad();
  const Scalar dt = l.dt_s();
  int v_prev = 0;
  for (std::size_t t = 0; t + 1 < p.size(); ++t) {
    const int v = p[t + 1] - p[t];
    EXPECT_LE(std::abs(v) * delta / dt, lim.omega_max_rad_s * (1 + 1e-12)) << "speed at step " << t;
    EXPECT_LE(std::abs(v - v_prev) * delta / (dt * dt), lim.alpha_max_rad_s2 * (1 + 1e-12))
        << "acceleration at step " << t;
    v_prev = v;
    // The segment's supercover is nonzero: rows up to the midpoint in column t, from the
    // midpoint on in column t + 1 (independent float arithmetic).
    const double s = l.substeps();
    const auto rows = static_cast<int>(l.map().rows());
    auto row_at = [&](double q) { return static_cast<int>(std::floor(q / s + 0.5)); };
    const int ra = row_at(p[t]);
    const int rm = row_at(0.5 * (p[t] + p[t + 1]));
    const int rb = row_at(p[t + 1]);
    auto expect_clear = [&](int r0, int r1, std::size_t col) {
      for (int r = std::min(r0, r1); r <= std::max(r0, r1); ++r) {
        const int row = ((r % rows) + rows) % rows;
        EXPECT_GT(l.map().at(static_cast<std::size_t>(row), col), 0.0F)
            << "t " << col << " row " << row;
      }
    };
    expect_clear(ra, rm, t);
    expect_clear(rm, rb, t + 1);
  }
  EXPECT_GT(l.f_at(p[0], 0), 0.0F);
}

TEST(TableLattice, DerivesLimitsFromTheTable) {
  ConfigMap m(360, 10, 1.0F);  // 1 deg rows
  auto l = TableLattice::make(m, 0.1, 4, limits_deg(60.0, 90.0), {});
  ASSERT_TRUE(l.ok()) << l.error().message;
  EXPECT_NEAR(rad2deg(l->delta_rad()), 0.25, 1e-12);
  EXPECT_EQ(l->v_max(), 24);  // 60 deg/s * 0.1 s / 0.25 deg
  EXPECT_EQ(l->n_max(), 3);   // 90 deg/s^2 * 0.01 s^2 / 0.25 deg = 3.6
  EXPECT_EQ(l->period(), 1440);
}

TEST(TableLattice, RejectsTooCoarseAndBadArguments) {
  ConfigMap m(36, 10, 1.0F);  // 10 deg rows
  auto coarse = TableLattice::make(m, 0.05, 1, limits_deg(60.0, 90.0), {});
  ASSERT_FALSE(coarse.ok());
  EXPECT_EQ(coarse.error().code, PlanError::LatticeTooCoarse);
  EXPECT_NE(coarse.error().message.find("substeps"), std::string::npos);
  EXPECT_EQ(TableLattice::make(m, 0.0, 1, limits_deg(60, 90), {}).error().code,
            PlanError::InvalidArgument);
  EXPECT_EQ(TableLattice::make(ConfigMap{}, 0.1, 1, limits_deg(60, 90), {}).error().code,
            PlanError::InvalidArgument);
  CostWeights w;
  w.k_a = -1.0;
  EXPECT_EQ(TableLattice::make(m, 0.1, 1, limits_deg(60, 90), w).error().code,
            PlanError::InvalidArgument);
}

TEST(TableLattice, RowsWrapAndCrossingsAreChecked) {
  ConfigMap m(8, 3, 1.0F);
  m.at(2, 1) = 0.0F;
  auto l = TableLattice::make(m, 1.0, 2, limits_deg(400.0, 400.0), {});
  ASSERT_TRUE(l.ok());
  EXPECT_EQ(l->row_of(0), 0U);
  EXPECT_EQ(l->row_of(1), 1U);   // 0.5 row rounds up
  EXPECT_EQ(l->row_of(-1), 0U);  // -0.5 rounds up to row 0
  EXPECT_EQ(l->row_of(-2), 7U);  // wraps
  EXPECT_EQ(l->row_of(16), 0U);
  // Row 1 -> row 3 from column 0: rows 1..2 in column 0, rows 2..3 in column 1, where
  // row 2 is forbidden.
  EXPECT_FALSE(l->passable(2, 6, 0));
  // Row 3 -> row 1 from column 1: rows 3..2 in column 1 (forbidden row 2).
  EXPECT_FALSE(l->passable(6, 2, 1));
  // Row 0 -> row 2 from column 1: rows 0..1 in column 1, rows 1..2 in column 2: clear.
  EXPECT_TRUE(l->passable(0, 4, 1));
  // Row 1 -> row 3 from column 1 reaches row 2 in column 1 only if the midpoint does:
  // midpoint p = 4 is row 2: blocked.
  EXPECT_FALSE(l->passable(2, 6, 1));
  EXPECT_TRUE(l->passable(6, 8, 1));   // rows 3..4 in columns 1, 2
  EXPECT_FALSE(l->passable(6, 8, 2));  // no column after the last one
  // A forbidden start column is rejected as a start.
  EXPECT_EQ(l->cell_cost(4, 1), kInf);
}

TEST(TableLattice, CostMatchesHandComputation) {
  ConfigMap m(4, 3, 0.5F);
  CostWeights w{2.0, 3.0, 10.0};
  auto l = TableLattice::make(m, 0.5, 1, limits_deg(720.0, 1440.0), w);
  ASSERT_TRUE(l.ok());
  const Scalar d = kPi / 2;  // one row
  // Path 0 -> 1 -> 1 rows: speeds 1, 0; accels 1, -1 (rows per step).
  const std::vector<int> p{0, 1, 1};
  const Scalar dt = 0.5;
  const Scalar omega = d / dt;
  const Scalar alpha = d / (dt * dt);
  const Scalar expect = dt * 10.0 * 0.5  // start cell
                        + dt * (2.0 * alpha * alpha + 3.0 * omega * omega) + dt * 10.0 * 0.5 +
                        dt * (2.0 * alpha * alpha) + dt * 10.0 * 0.5;
  EXPECT_NEAR(path_cost(*l, p), expect, 1e-9 * expect);
}

TEST(RayShooting, FollowsAnOpenCorridor) {
  // A diagonal corridor: rows r = t (plus neighbours) open, all else forbidden.
  const std::size_t rows = 40;
  const std::size_t cols = 30;
  ConfigMap m(rows, cols, 0.0F);
  for (std::size_t t = 0; t < cols; ++t) {
    for (int dr = -2; dr <= 2; ++dr) {
      m.at(static_cast<std::size_t>((static_cast<int>(t) + dr + 40) % 40), t) =
          dr == 0 ? 1.0F : 0.6F;
    }
  }
  // One row per step needs 9 deg/step: dt = 0.1 s, 90 deg/s; alpha must reach it.
  const TableLimits lim = limits_deg(180.0, 900.0);
  auto l = TableLattice::make(m, 0.1, 2, lim, {});
  ASSERT_TRUE(l.ok()) << l.error().message;
  auto rs = ray_shoot(*l, {});
  ASSERT_TRUE(rs.ok()) << rs.error().message;
  expect_legal(*l, rs->p, lim);
  auto dp = optimum_dp(*l, {});
  ASSERT_TRUE(dp.ok()) << dp.error().message;
  expect_legal(*l, dp->p, lim);
  EXPECT_LE(dp->cost, rs->cost * (1 + 1e-12));
  EXPECT_GT(path_min_map_f(*l, rs->p), 0.0F);
}

TEST(RayShooting, ReportsNoPathWhenAWallBlocks) {
  ConfigMap m(20, 10, 1.0F);
  for (std::size_t r = 0; r < 20; ++r) m.at(r, 5) = 0.0F;
  auto l = TableLattice::make(m, 0.1, 2, limits_deg(180.0, 900.0), {});
  ASSERT_TRUE(l.ok());
  auto rs = ray_shoot(*l, {});
  ASSERT_FALSE(rs.ok());
  EXPECT_EQ(rs.error().code, PlanError::NoPath);
  auto dp = optimum_dp(*l, {});
  ASSERT_FALSE(dp.ok());
  EXPECT_EQ(dp.error().code, PlanError::NoPath);
}

TEST(RayShooting, PropertyNeverCrossesZeroAndHoldsLimitsOnRandomMaps) {
  std::mt19937 rng(20261212);
  int solved = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const std::size_t rows = 12 + rng() % 30;
    const std::size_t cols = 5 + rng() % 25;
    ConfigMap m = random_map(rng, rows, cols, 0.05 + 0.25 * (trial % 4) / 3.0);
    const int substeps = 1 + static_cast<int>(rng() % 4);
    const Scalar dt = 0.1;
    TableLimits lim = limits_deg(60.0, 90.0, trial % 3 != 0);
    lim.theta_min_rad = -deg2rad(200.0);
    lim.theta_max_rad = deg2rad(200.0);
    // Pick the row count so that one unit fits the acceleration limit.
    const Scalar delta = 2 * kPi / static_cast<Scalar>(rows) / substeps;
    if (lim.alpha_max_rad_s2 * dt * dt < delta) {
      lim.alpha_max_rad_s2 = delta / (dt * dt) * (1.0 + (rng() % 3));
      lim.omega_max_rad_s = std::max(lim.omega_max_rad_s, lim.alpha_max_rad_s2 * dt * 2);
    }
    CostWeights w{std::uniform_real_distribution<double>(0, 1)(rng),
                  std::uniform_real_distribution<double>(0, 1)(rng),
                  std::uniform_real_distribution<double>(0, 20)(rng)};
    auto l = TableLattice::make(m, dt, substeps, lim, w);
    ASSERT_TRUE(l.ok()) << l.error().message;
    RayShootingOptions ro;
    ro.horizon = 1 + rng() % 8;
    auto rs = ray_shoot(*l, ro);
    auto dp = optimum_dp(*l, {});
    if (rs.ok()) {
      ++solved;
      ASSERT_TRUE(dp.ok()) << "DP must find a path when ray shooting does";
      // Independent limit and crossing check (limits from the lattice's own rounding).
      const Scalar omega = lim.omega_max_rad_s;
      const Scalar alpha = lim.alpha_max_rad_s2;
      int v_prev = 0;
      for (std::size_t t = 0; t + 1 < rs->p.size(); ++t) {
        const int v = rs->p[t + 1] - rs->p[t];
        ASSERT_LE(std::abs(v) * l->delta_rad() / dt, omega * (1 + 1e-12));
        ASSERT_LE(std::abs(v - v_prev) * l->delta_rad() / (dt * dt), alpha * (1 + 1e-12));
        ASSERT_TRUE(l->in_range(rs->p[t + 1]));
        v_prev = v;
      }
      ASSERT_GT(path_min_map_f(*l, rs->p), 0.0F);
      ASSERT_LT(rs->cost, kInf);
      ASSERT_LE(dp->cost, rs->cost * (1 + 1e-12) + 1e-12);
      ASSERT_GT(path_min_map_f(*l, dp->p), 0.0F);
      ASSERT_NEAR(path_cost(*l, dp->p), dp->cost, 1e-9 * (1 + dp->cost));
    } else {
      ASSERT_EQ(rs.error().code, PlanError::NoPath);
    }
  }
  EXPECT_GT(solved, 60);  // the battery exercises mostly solvable maps
}

/// Exhaustive search over every acceleration sequence from every start.
Scalar brute_force(const TableLattice& l) {
  Scalar best = kInf;
  const std::vector<int> starts = l.start_positions(1, std::nullopt);
  std::vector<int> p;
  std::function<void(int, int)> rec = [&](int v_prev, int depth) {
    if (p.size() == l.steps()) {
      best = std::min(best, path_cost(l, p));
      return;
    }
    for (int n = -l.n_max(); n <= l.n_max(); ++n) {
      const int v = v_prev + n;
      if (std::abs(v) > l.v_max()) continue;
      p.push_back(p.back() + v);
      rec(v, depth + 1);
      p.pop_back();
    }
  };
  for (int s : starts) {
    p.assign(1, s);
    rec(0, 0);
  }
  return best;
}

TEST(OptimumDp, MatchesBruteForceOnTinyMaps) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const std::size_t rows = 4 + rng() % 5;
    const std::size_t cols = 3 + rng() % 4;
    ConfigMap m = random_map(rng, rows, cols, 0.2);
    const Scalar delta = 2 * kPi / static_cast<Scalar>(rows);
    TableLimits lim;
    lim.alpha_max_rad_s2 = delta * (1 + rng() % 2);  // dt = 1: n_max 1..2
    lim.omega_max_rad_s = delta * (1 + rng() % 3);
    lim.continuous = trial % 2 == 0;
    lim.theta_min_rad = -delta * 3;
    lim.theta_max_rad = delta * 4;
    CostWeights w{0.3, 0.7, 5.0};
    auto l = TableLattice::make(m, 1.0, 1, lim, w);
    ASSERT_TRUE(l.ok()) << l.error().message;
    const Scalar bf = brute_force(*l);
    auto dp = optimum_dp(*l, {});
    if (bf == kInf) {
      ASSERT_FALSE(dp.ok());
      continue;
    }
    ASSERT_TRUE(dp.ok()) << dp.error().message;
    EXPECT_NEAR(dp->cost, bf, 1e-9 * (1 + bf)) << "trial " << trial;
    auto rs = ray_shoot(*l, {});
    if (rs.ok()) {
      EXPECT_GE(rs->cost, bf * (1 - 1e-12));
    }
  }
}

TEST(OptimumDp, RespectsTheTableRangeAndFixedStart) {
  ConfigMap m(36, 20, 1.0F);
  // The best rows (f = 1) lie at 180 deg; others at 0.2.
  for (std::size_t r = 0; r < 36; ++r) {
    for (std::size_t c = 0; c < 20; ++c) m.at(r, c) = r == 18 ? 1.0F : 0.2F;
  }
  TableLimits lim = limits_deg(60.0, 60.0, false);
  lim.theta_min_rad = deg2rad(-30.0);
  lim.theta_max_rad = deg2rad(30.0);
  auto l = TableLattice::make(m, 0.2, 8, lim, {});
  ASSERT_TRUE(l.ok()) << l.error().message;
  DpOptions o;
  o.start_p = 0;
  auto dp = optimum_dp(*l, o);
  ASSERT_TRUE(dp.ok());
  EXPECT_EQ(dp->p.front(), 0);
  for (int p : dp->p) {
    EXPECT_GE(p * l->delta_rad(), lim.theta_min_rad - 1e-12);
    EXPECT_LE(p * l->delta_rad(), lim.theta_max_rad + 1e-12);
  }
  RayShootingOptions ro;
  ro.start_p = 0;
  auto rs = ray_shoot(*l, ro);
  ASSERT_TRUE(rs.ok());
  EXPECT_EQ(rs->p.front(), 0);
  for (int p : rs->p) EXPECT_TRUE(l->in_range(p));
}

TEST(OptimumDp, RejectsAStateSpaceBeyondTheBudget) {
  ConfigMap m(360, 100, 1.0F);
  auto l = TableLattice::make(m, 0.1, 4, limits_deg(60.0, 90.0), {});
  ASSERT_TRUE(l.ok());
  DpOptions o;
  o.max_states = 1000;
  auto dp = optimum_dp(*l, o);
  ASSERT_FALSE(dp.ok());
  EXPECT_EQ(dp.error().code, PlanError::TooLarge);
}

}  // namespace
}  // namespace vigil::planner

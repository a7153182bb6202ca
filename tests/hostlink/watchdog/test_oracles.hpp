// Analytic clearance oracles for the watchdog tests: a ball moved by two prismatic joints.
#pragma once

#include <algorithm>
#include <cmath>

#include "vigil/watchdog/clearance_oracle.hpp"

namespace vigil::watchdog::testing {

/// A ball of radius r at (q0, q1) (m), a slab wall x in [x0, x1] (infinite in y), and a floor
/// y = floor_y below which the ball must not go. Pair 0: ball-wall, pair 1: ball-floor.
class WallOracle final : public ClearanceOracle {
 public:
  Scalar r = 0.01, x0 = 0.5, x1 = 0.501, floor_y = -1.0;
  Scalar low[2] = {0.020, 0.020}, high[2] = {0.050, 0.050};
  bool fail = false;
  int queries = 0;

  std::size_t pair_count() const noexcept override { return 2; }
  Scalar d_low(std::size_t p) const noexcept override { return low[p]; }
  Scalar d_high(std::size_t p) const noexcept override { return high[p]; }
  const char* pair_name(std::size_t p) const noexcept override {
    return p == 0 ? "ball-wall" : "ball-floor";
  }
  Scalar wall(Scalar x) const noexcept {
    if (x < x0) return x0 - x - r;
    if (x > x1) return x - x1 - r;
    return -std::min(x - x0, x1 - x) - r;
  }
  bool query(const JointArray& q, std::span<Scalar> out) noexcept override {
    ++queries;
    if (fail) return false;
    out[0] = wall(q[0]);
    out[1] = q[1] - floor_y - r;
    return true;
  }
  void sweep_coefficients(std::size_t, JointArray& c) const noexcept override {
    c.fill(0.0);
    c[0] = 1.0;
    c[1] = 1.0;
  }
};

}  // namespace vigil::watchdog::testing

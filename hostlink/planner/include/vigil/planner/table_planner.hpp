// Rotary-table path planning on a configuration map: the discrete motion model, its cost,
// the Ray Shooting heuristic (paper section IV, ref. [5]) and the exact dynamic-programming
// optimum on the same model.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/planner/config_map.hpp"

namespace vigil::planner {

enum class PlanError : std::uint8_t {
  InvalidArgument,   ///< a parameter out of its range (named in the message)
  LatticeTooCoarse,  ///< the acceleration limit is below one position unit per step^2
  TooLarge,          ///< the DP state space would not fit the memory budget
  NoPath,            ///< no path from the start column to the end column avoids f = 0
  OutputFailed,      ///< a picture or file of the plan could not be written
};
const char* to_string(PlanError e) noexcept;
using PlanErrorInfo = Error<PlanError>;

/// Dynamic limits of the rotary table.
struct TableLimits {
  Scalar omega_max_rad_s = deg2rad(60.0);
  Scalar alpha_max_rad_s2 = deg2rad(60.0);
  bool continuous = true;             ///< no position limits: the angle wraps
  Scalar theta_min_rad = -2.0 * kPi;  ///< used when !continuous
  Scalar theta_max_rad = 2.0 * kPi;
};

/// Weights of the path cost (per second of scan):
///   J = sum_t dt * (k_a * alpha_t^2 + k_omega * omega_t^2 + k_f * (1 - f_t))
/// with alpha in rad/s^2, omega in rad/s and f the map value of the cell reached.
struct CostWeights {
  Scalar k_a = 1.0;      ///< s^3/rad^2 per s
  Scalar k_omega = 1.0;  ///< s/rad^2 per s
  Scalar k_f = 10.0;     ///< per s of scan at f = 0
};

/// The discrete motion model both planners share. Positions p are integers in units
/// delta = dtheta / substeps (theta = p * delta, unwrapped); v_t = p_{t+1} - p_t is the
/// constant speed over step t (units delta/dt), n_t = v_t - v_{t-1} the acceleration
/// (units delta/dt^2). The table starts at rest (v_{-1} = 0). Every step obeys
/// |v| <= v_max = floor(omega_max dt / delta) and |n| <= n_max = floor(alpha_max dt^2 / delta),
/// so the executed table motion holds the limits exactly. Cells span half a step and half a
/// row around their centres; a step is forbidden when the straight segment (t, p) ->
/// (t+1, p+v) touches a cell with f = 0: rows from p's to the midpoint's in column t, from
/// the midpoint's to p+v's in column t+1 (a supercover of the segment).
class TableLattice {
 public:
  [[nodiscard]] static Result<TableLattice, PlanErrorInfo> make(const ConfigMap& map, Scalar dt_s,
                                                                int substeps,
                                                                const TableLimits& limits,
                                                                const CostWeights& weights);

  [[nodiscard]] const ConfigMap& map() const noexcept { return *map_; }
  [[nodiscard]] std::size_t steps() const noexcept { return map_->cols(); }
  [[nodiscard]] int substeps() const noexcept { return substeps_; }
  [[nodiscard]] Scalar dt_s() const noexcept { return dt_s_; }
  [[nodiscard]] Scalar delta_rad() const noexcept { return delta_rad_; }
  [[nodiscard]] int v_max() const noexcept { return v_max_; }
  [[nodiscard]] int n_max() const noexcept { return n_max_; }
  [[nodiscard]] bool periodic() const noexcept { return periodic_; }
  /// Positions of one revolution (periodic) or of the table's range.
  [[nodiscard]] int period() const noexcept { return period_; }
  [[nodiscard]] int p_min() const noexcept { return p_min_; }
  [[nodiscard]] int p_max() const noexcept { return p_max_; }
  [[nodiscard]] const CostWeights& weights() const noexcept { return weights_; }

  /// Map row of position p (nearest row centre, wrapped).
  [[nodiscard]] std::size_t row_of(int p) const noexcept;
  [[nodiscard]] bool in_range(int p) const noexcept {
    return periodic_ || (p >= p_min_ && p <= p_max_);
  }
  [[nodiscard]] float f_at(int p, std::size_t col) const noexcept {
    return map_->at(row_of(p), col);
  }
  /// False when the step from p (column t) to q (column t+1) touches a cell with f = 0.
  [[nodiscard]] bool passable(int p, int q, std::size_t t) const noexcept;
  /// Cost of being at p at column col (the k_f term), or +inf when f = 0 there.
  [[nodiscard]] Scalar cell_cost(int p, std::size_t col) const noexcept;
  /// Speed and acceleration terms of one step.
  [[nodiscard]] Scalar motion_cost(int v_prev, int v) const noexcept;
  /// Full cost of the step from (p, v_prev) at column t with speed v; +inf when forbidden
  /// or outside the limits.
  [[nodiscard]] Scalar step_cost(int p, int v_prev, int v, std::size_t t) const noexcept;

  /// Start positions tried by both planners: row centres p = r * substeps (every
  /// `stride`-th row) within range, or just `fixed` when set.
  [[nodiscard]] std::vector<int> start_positions(std::size_t stride,
                                                 std::optional<int> fixed) const;

 private:
  const ConfigMap* map_ = nullptr;
  CostWeights weights_;
  Scalar dt_s_ = 0.0;
  Scalar delta_rad_ = 0.0;
  int substeps_ = 1;
  int v_max_ = 0;
  int n_max_ = 0;
  bool periodic_ = true;
  int period_ = 0;
  int p_min_ = 0;
  int p_max_ = 0;
};

/// A table path over all columns: p[t] (unwrapped, delta units) for t = 0..T-1.
struct TablePath {
  std::vector<int> p;
  Scalar cost = 0.0;
  std::size_t starts_tried = 0;
  std::size_t starts_succeeded = 0;

  [[nodiscard]] Scalar theta_rad(std::size_t t, Scalar delta_rad) const noexcept {
    return static_cast<Scalar>(p[t]) * delta_rad;
  }
};

/// Cost of a path under the lattice's model (start cell term plus every step); +inf when a
/// step is forbidden or breaks a limit. Both planners report exactly this value.
[[nodiscard]] Scalar path_cost(const TableLattice& lattice, const std::vector<int>& p);

/// Minimum f over the cells a path touches (its supercover, as in passable()).
[[nodiscard]] float path_min_map_f(const TableLattice& lattice, const std::vector<int>& p);

struct RayShootingOptions {
  std::size_t horizon = 12;      ///< look-ahead steps of each ray
  std::size_t start_stride = 1;  ///< try every n-th row centre of the first column
  std::optional<int> start_p;    ///< fixed start position (delta units)
};

/// Ray Shooting: at every step, from the current (p, v) shoot one constant-acceleration ray
/// per acceleration n in [-n_max, n_max] (speed saturating at +-v_max) over the look-ahead,
/// sum the step costs along it, and take the first step of the cheapest ray among those that
/// stay clear of f = 0 the longest. Repeated from every start position; the cheapest
/// complete path wins. NoPath when every start runs into a dead end.
[[nodiscard]] Result<TablePath, PlanErrorInfo> ray_shoot(const TableLattice& lattice,
                                                         const RayShootingOptions& options);

struct DpOptions {
  std::size_t start_stride = 1;
  std::optional<int> start_p;
  std::size_t max_states = 400'000'000;  ///< back-pointer budget (bytes), TooLarge beyond
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< per column, optional
};

/// Exact optimum of path_cost over the lattice (states: column, position, speed), from the
/// same start positions as ray shooting. NoPath when no feasible path exists.
[[nodiscard]] Result<TablePath, PlanErrorInfo> optimum_dp(const TableLattice& lattice,
                                                          const DpOptions& options);

}  // namespace vigil::planner

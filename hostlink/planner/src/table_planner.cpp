#include "vigil/planner/table_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace vigil::planner {
namespace {

constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();

int floor_div(int a, int b) noexcept {
  const int q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

int floor_mod(int a, int b) noexcept { return a - floor_div(a, b) * b; }

PlanErrorInfo invalid(const std::string& what) { return {PlanError::InvalidArgument, what}; }

}  // namespace

const char* to_string(PlanError e) noexcept {
  switch (e) {
    case PlanError::InvalidArgument:
      return "InvalidArgument";
    case PlanError::LatticeTooCoarse:
      return "LatticeTooCoarse";
    case PlanError::TooLarge:
      return "TooLarge";
    case PlanError::NoPath:
      return "NoPath";
    case PlanError::OutputFailed:
      return "OutputFailed";
  }
  return "?";
}

Result<TableLattice, PlanErrorInfo> TableLattice::make(const ConfigMap& map, Scalar dt_s,
                                                       int substeps, const TableLimits& limits,
                                                       const CostWeights& weights) {
  if (map.rows() < 2 || map.cols() < 1) return invalid("configuration map is empty");
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return invalid("time step dt must be > 0 s");
  if (substeps < 1 || substeps > 64) return invalid("substeps must be in [1, 64]");
  if (!(limits.omega_max_rad_s > 0.0) || !(limits.alpha_max_rad_s2 > 0.0)) {
    return invalid("table max angular speed and acceleration must be > 0");
  }
  if (!(weights.k_a >= 0.0) || !(weights.k_omega >= 0.0) || !(weights.k_f >= 0.0)) {
    return invalid("cost weights k_a, k_omega, k_f must be >= 0");
  }
  TableLattice l;
  l.map_ = &map;
  l.weights_ = weights;
  l.dt_s_ = dt_s;
  l.substeps_ = substeps;
  l.delta_rad_ = map.dtheta_rad() / substeps;
  const Scalar v = std::floor(limits.omega_max_rad_s * dt_s / l.delta_rad_ + 1e-9);
  const Scalar n = std::floor(limits.alpha_max_rad_s2 * dt_s * dt_s / l.delta_rad_ + 1e-9);
  if (n < 1.0) {
    std::ostringstream os;
    os << "table acceleration limit " << rad2deg(limits.alpha_max_rad_s2)
       << " deg/s^2 moves less than one position unit (" << rad2deg(l.delta_rad_)
       << " deg) per step^2 at dt = " << dt_s << " s: raise substeps or the time step";
    return PlanErrorInfo{PlanError::LatticeTooCoarse, os.str()};
  }
  // n is stored in an int8 back-pointer; a smaller n_max still holds the limit.
  l.n_max_ = static_cast<int>(std::min<Scalar>(n, 100.0));
  l.v_max_ = static_cast<int>(std::min<Scalar>(v, 100000.0));
  l.periodic_ = limits.continuous;
  l.period_ = static_cast<int>(map.rows()) * substeps;
  if (!l.periodic_) {
    if (!(limits.theta_max_rad > limits.theta_min_rad)) {
      return invalid("table theta_max must be above theta_min");
    }
    l.p_min_ = static_cast<int>(std::ceil(limits.theta_min_rad / l.delta_rad_ - 1e-9));
    l.p_max_ = static_cast<int>(std::floor(limits.theta_max_rad / l.delta_rad_ + 1e-9));
    if (l.p_max_ < l.p_min_) return invalid("table range is below one position unit");
  } else {
    l.p_min_ = 0;
    l.p_max_ = l.period_ - 1;
  }
  return l;
}

std::size_t TableLattice::row_of(int p) const noexcept {
  const int r = floor_div(2 * p + substeps_, 2 * substeps_);
  return static_cast<std::size_t>(floor_mod(r, static_cast<int>(map_->rows())));
}

bool TableLattice::passable(int p, int q, std::size_t t) const noexcept {
  if (t + 1 >= map_->cols()) return false;
  // Cells span half a step either side of their column and half a row either side of their
  // row: the straight segment (t, p) -> (t + 1, q) lies in column t up to half-time (rows
  // from p's to the midpoint's) and in column t + 1 after it (midpoint's to q's).
  const int two_s = 2 * substeps_;
  const int ra = floor_div(2 * p + substeps_, two_s);
  const int rm = floor_div(p + q + substeps_, two_s);
  const int rb = floor_div(2 * q + substeps_, two_s);
  const int rows = static_cast<int>(map_->rows());
  auto clear = [&](int r0, int r1, std::size_t col) {
    const int lo = std::min(r0, r1);
    const int span = std::min(std::max(r0, r1) - lo, rows);  // bounded even past a revolution
    for (int k = 0; k <= span; ++k) {
      if (map_->at(static_cast<std::size_t>(floor_mod(lo + k, rows)), col) <= 0.0F) return false;
    }
    return true;
  };
  return clear(ra, rm, t) && clear(rm, rb, t + 1);
}

Scalar TableLattice::cell_cost(int p, std::size_t col) const noexcept {
  if (!in_range(p) || col >= map_->cols()) return kInf;
  const float f = f_at(p, col);
  if (!(f > 0.0F)) return kInf;
  return dt_s_ * weights_.k_f * (1.0 - static_cast<Scalar>(f));
}

Scalar TableLattice::motion_cost(int v_prev, int v) const noexcept {
  const Scalar omega = static_cast<Scalar>(v) * delta_rad_ / dt_s_;
  const Scalar alpha = static_cast<Scalar>(v - v_prev) * delta_rad_ / (dt_s_ * dt_s_);
  return dt_s_ * (weights_.k_a * alpha * alpha + weights_.k_omega * omega * omega);
}

Scalar TableLattice::step_cost(int p, int v_prev, int v, std::size_t t) const noexcept {
  if (std::abs(v) > v_max_ || std::abs(v - v_prev) > n_max_) return kInf;
  const int q = p + v;
  if (!in_range(q) || !passable(p, q, t)) return kInf;
  return motion_cost(v_prev, v) + cell_cost(q, t + 1);
}

std::vector<int> TableLattice::start_positions(std::size_t stride, std::optional<int> fixed) const {
  std::vector<int> out;
  if (fixed) {
    out.push_back(*fixed);
    return out;
  }
  const int s = static_cast<int>(std::max<std::size_t>(stride, 1));
  int k_lo = 0;
  int k_hi = static_cast<int>(map_->rows()) - 1;
  if (!periodic_) {
    k_lo = -floor_div(-p_min_, substeps_);  // ceil(p_min / S)
    k_hi = floor_div(p_max_, substeps_);
  }
  for (int k = k_lo; k <= k_hi; k += s) {
    const int p = k * substeps_;
    if (cell_cost(p, 0) < kInf) out.push_back(p);
  }
  return out;
}

Scalar path_cost(const TableLattice& lattice, const std::vector<int>& p) {
  if (p.size() != lattice.steps()) return kInf;
  Scalar c = lattice.cell_cost(p[0], 0);
  int v_prev = 0;
  for (std::size_t t = 0; t + 1 < p.size(); ++t) {
    const int v = p[t + 1] - p[t];
    c += lattice.step_cost(p[t], v_prev, v, t);
    v_prev = v;
  }
  return c;
}

float path_min_map_f(const TableLattice& lattice, const std::vector<int>& p) {
  if (p.empty()) return 0.0F;
  const ConfigMap& map = lattice.map();
  const int s = lattice.substeps();
  const int rows = static_cast<int>(map.rows());
  float f = lattice.f_at(p[0], 0);
  auto scan = [&](int r0, int r1, std::size_t col) {
    const int lo = std::min(r0, r1);
    const int span = std::min(std::max(r0, r1) - lo, rows);
    for (int k = 0; k <= span; ++k) {
      f = std::min(f, map.at(static_cast<std::size_t>(floor_mod(lo + k, rows)), col));
    }
  };
  for (std::size_t t = 0; t + 1 < p.size(); ++t) {
    const int ra = floor_div(2 * p[t] + s, 2 * s);
    const int rm = floor_div(p[t] + p[t + 1] + s, 2 * s);
    const int rb = floor_div(2 * p[t + 1] + s, 2 * s);
    scan(ra, rm, t);
    scan(rm, rb, t + 1);
  }
  return f;
}

Result<TablePath, PlanErrorInfo> ray_shoot(const TableLattice& lattice,
                                           const RayShootingOptions& options) {
  if (options.horizon < 1) return invalid("ray shooting horizon must be >= 1 step");
  const std::size_t steps = lattice.steps();
  const int n_max = lattice.n_max();
  const int v_max = lattice.v_max();
  // Accelerations in the order 0, -1, +1, -2, +2, ...: ties keep the gentler ray.
  std::vector<int> accels;
  accels.push_back(0);
  for (int n = 1; n <= n_max; ++n) {
    accels.push_back(-n);
    accels.push_back(n);
  }

  TablePath best;
  best.cost = kInf;
  const std::vector<int> starts = lattice.start_positions(options.start_stride, options.start_p);
  std::vector<int> path;
  path.reserve(steps);
  for (const int start : starts) {
    ++best.starts_tried;
    Scalar cost = lattice.cell_cost(start, 0);
    if (!(cost < kInf)) continue;
    path.assign(1, start);
    int p = start;
    int v = 0;
    bool dead_end = false;
    for (std::size_t t = 0; t + 1 < steps; ++t) {
      const std::size_t horizon = std::min(options.horizon, steps - 1 - t);
      std::size_t best_survived = 0;
      Scalar best_ray_cost = kInf;
      int best_v = 0;
      for (const int n : accels) {
        int pp = p;
        int vp = v;
        Scalar ray_cost = 0.0;
        std::size_t survived = 0;
        int first_v = 0;
        for (std::size_t h = 1; h <= horizon; ++h) {
          const int vn = std::clamp(vp + n, -v_max, v_max);
          const Scalar sc = lattice.step_cost(pp, vp, vn, t + h - 1);
          if (!(sc < kInf)) break;
          if (h == 1) first_v = vn;
          ray_cost += sc;
          pp += vn;
          vp = vn;
          survived = h;
        }
        if (survived > best_survived ||
            (survived == best_survived && survived > 0 && ray_cost < best_ray_cost)) {
          best_survived = survived;
          best_ray_cost = ray_cost;
          best_v = first_v;
        }
      }
      if (best_survived == 0) {
        dead_end = true;
        break;
      }
      cost += lattice.step_cost(p, v, best_v, t);
      p += best_v;
      v = best_v;
      path.push_back(p);
    }
    if (dead_end) continue;
    ++best.starts_succeeded;
    if (cost < best.cost) {
      best.cost = cost;
      best.p = path;
    }
  }
  if (best.p.empty()) {
    std::ostringstream os;
    os << "ray shooting: every one of " << best.starts_tried
       << " start positions runs into f = 0 (dead end)";
    return PlanErrorInfo{PlanError::NoPath, os.str()};
  }
  best.cost = path_cost(lattice, best.p);
  return best;
}

namespace {

/// The DP's state space: (position index, speed) per column, `layer` states each.
struct DpGrid {
  const TableLattice& lattice;
  std::size_t steps = 0;
  int n_max = 0, v_max = 0;
  bool periodic = true;
  int np = 0, nv = 0;
  std::size_t layer = 0;
  int p_base = 0;

  explicit DpGrid(const TableLattice& l)
      : lattice(l),
        steps(l.steps()),
        n_max(l.n_max()),
        v_max(l.v_max()),
        periodic(l.periodic()),
        np(periodic ? l.period() : l.p_max() - l.p_min() + 1),
        nv(2 * v_max + 1),
        layer(static_cast<std::size_t>(np) * static_cast<std::size_t>(nv)),
        p_base(periodic ? 0 : l.p_min()) {}

  [[nodiscard]] int index_of(int p) const { return periodic ? floor_mod(p, np) : p - p_base; }
};

/// Column 0: the start positions at rest, with their cell cost.
void seed_starts(const DpGrid& g, const DpOptions& options, std::vector<Scalar>& cur,
                 TablePath& out) {
  const std::vector<int> starts = g.lattice.start_positions(options.start_stride, options.start_p);
  for (const int s : starts) {
    ++out.starts_tried;
    if (!g.lattice.in_range(s)) continue;
    const Scalar c = g.lattice.cell_cost(s, 0);
    const std::size_t i = static_cast<std::size_t>(g.index_of(s)) * g.nv + g.v_max;
    if (c < cur[i]) cur[i] = c;
  }
}

/// Per (position, speed) of column t: the speed term plus the cell cost of the step's end, or
/// +inf when the step is forbidden.
void step_base_costs(const DpGrid& g, std::size_t t, std::vector<Scalar>& base) {
  for (int pi = 0; pi < g.np; ++pi) {
    const int p = pi + g.p_base;
    for (int v = -g.v_max; v <= g.v_max; ++v) {
      const int q = p + v;
      Scalar b = kInf;
      if (g.lattice.in_range(q) && g.lattice.passable(p, q, t)) {
        b = g.lattice.motion_cost(v, v) + g.lattice.cell_cost(q, t + 1);
      }
      base[static_cast<std::size_t>(pi) * g.nv + (v + g.v_max)] = b;
    }
  }
}

/// One column forward: every reachable state of `cur` tries every acceleration; the cheapest
/// arrival at each state of `next` keeps its acceleration in `bp`.
void relax_column(const DpGrid& g, const std::vector<Scalar>& cur, const std::vector<Scalar>& base,
                  const std::vector<Scalar>& accel_cost, std::vector<Scalar>& next,
                  std::int8_t* bp) {
  std::fill(next.begin(), next.end(), kInf);
  for (int pi = 0; pi < g.np; ++pi) {
    const std::size_t row = static_cast<std::size_t>(pi) * g.nv;
    for (int vp = -g.v_max; vp <= g.v_max; ++vp) {
      const Scalar c = cur[row + (vp + g.v_max)];
      if (!(c < kInf)) continue;
      const int n_lo = std::max(-g.n_max, -g.v_max - vp);
      const int n_hi = std::min(g.n_max, g.v_max - vp);
      for (int n = n_lo; n <= n_hi; ++n) {
        const int v = vp + n;
        const Scalar b = base[row + (v + g.v_max)];
        if (!(b < kInf)) continue;
        const Scalar total = c + b + accel_cost[n + g.n_max];
        const std::size_t j =
            static_cast<std::size_t>(g.index_of(pi + g.p_base + v)) * g.nv + (v + g.v_max);
        if (total < next[j]) {
          next[j] = total;
          bp[j] = static_cast<std::int8_t>(n + g.n_max);
        }
      }
    }
  }
}

/// Walks the back-pointers from the final state best_j: speeds of each step, then the start.
std::vector<int> trace_back(const DpGrid& g, const std::vector<std::int8_t>& back,
                            std::size_t best_j) {
  std::vector<int> speeds(g.steps > 0 ? g.steps - 1 : 0);
  int pi = static_cast<int>(best_j / g.nv);
  int v = static_cast<int>(best_j % g.nv) - g.v_max;
  for (std::size_t t = g.steps - 1; t >= 1; --t) {
    const int n = back[t * g.layer + static_cast<std::size_t>(pi) * g.nv + (v + g.v_max)] - g.n_max;
    speeds[t - 1] = v;
    pi = g.index_of(pi + g.p_base - v);
    v -= n;
  }
  std::vector<int> p(g.steps);
  p[0] = pi + g.p_base;
  for (std::size_t t = 0; t + 1 < g.steps; ++t) p[t + 1] = p[t] + speeds[t];
  return p;
}

}  // namespace

Result<TablePath, PlanErrorInfo> optimum_dp(const TableLattice& lattice, const DpOptions& options) {
  const DpGrid g(lattice);
  if (g.layer * g.steps > options.max_states) {
    std::ostringstream os;
    os << "DP needs " << g.layer * g.steps << " states (" << g.steps << " steps x " << g.np
       << " positions x " << g.nv << " speeds), budget " << options.max_states
       << ": lower the resolution or substeps";
    return PlanErrorInfo{PlanError::TooLarge, os.str()};
  }
  TablePath out;
  std::vector<Scalar> cur(g.layer, kInf);
  std::vector<Scalar> next(g.layer, kInf);
  std::vector<std::int8_t> back(g.layer * g.steps, -1);
  seed_starts(g, options, cur, out);

  std::vector<Scalar> accel_cost(2 * g.n_max + 1);
  // motion_cost(v_prev, v) = speed term(v) + acceleration term(v - v_prev); the speed term
  // goes into base, the acceleration term is motion_cost(-n, 0).
  for (int n = -g.n_max; n <= g.n_max; ++n) accel_cost[n + g.n_max] = lattice.motion_cost(-n, 0);
  std::vector<Scalar> base(g.layer);
  for (std::size_t t = 0; t + 1 < g.steps; ++t) {
    step_base_costs(g, t, base);
    relax_column(g, cur, base, accel_cost, next, back.data() + (t + 1) * g.layer);
    cur.swap(next);
    if (options.progress) options.progress(t + 1, g.steps - 1);
  }

  std::size_t best_j = g.layer;
  Scalar best_c = kInf;
  for (std::size_t j = 0; j < g.layer; ++j) {
    if (cur[j] < best_c) {
      best_c = cur[j];
      best_j = j;
    }
  }
  if (best_j == g.layer) {
    return PlanErrorInfo{PlanError::NoPath,
                         "no path from the start column to the end column avoids f = 0"};
  }
  out.p = trace_back(g, back, best_j);
  out.starts_succeeded = 1;
  out.cost = path_cost(lattice, out.p);
  return out;
}

}  // namespace vigil::planner

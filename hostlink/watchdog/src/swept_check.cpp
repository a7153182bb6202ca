// Swept check: lazy skipping where the bound proves "fully clear", bisection where it does not;
// only the pairs the bound has not cleared are queried.
#include "vigil/watchdog/swept_check.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

namespace {

/// A result with no query, no pair swept and no violation yet.
void reset(SweptResult& out, std::size_t pairs) noexcept {
  out.ok = true;
  out.budget_exhausted = false;
  out.queries = 0;
  out.pair_count = pairs;
  out.first_violation_pair = -1;
  out.first_violation_sigma = kNoViolation;
  out.first_unproven_pair = -1;
  out.first_unproven_sigma = kNoViolation;
  for (std::size_t p = 0; p < pairs; ++p) out.pairs[p] = PairSweep{};
}

/// The level tau of each pair from its clearance at the first path point, and whether that
/// point is inside d_low; true when any pair is.
bool set_levels(const std::array<Scalar, kMaxPairs>& now,
                const std::array<Scalar, kMaxPairs>& d_low, Scalar closer_epsilon_m,
                std::size_t pairs, SweptResult& out, std::array<Scalar, kMaxPairs>& tau,
                std::array<bool, kMaxPairs>& inside) noexcept {
  for (std::size_t p = 0; p < pairs; ++p) {
    out.pairs[p].now_m = now[p];
    out.pairs[p].min_bound_m = now[p];
    // Outside d_low, entering it is the violation. Already inside (a start pose, a stop that
    // ended there), only getting closer by more than the noise is; min(d_low, now - eps) would
    // trail a slow approach by eps every sample and let it creep through d_low.
    tau[p] = now[p] >= d_low[p] ? d_low[p] : now[p] - closer_epsilon_m;
    inside[p] = now[p] < d_low[p];
  }
  return std::any_of(inside.begin(), inside.begin() + static_cast<std::ptrdiff_t>(pairs),
                     [](bool i) { return i; });
}

}  // namespace

SweptChecker::SweptChecker(ClearanceOracle& oracle, const SweptConfig& config) noexcept
    : oracle_(oracle), config_(config) {
  config_.max_depth = std::min(config_.max_depth, kMaxSweepDepth);
  config_.max_queries = std::max<std::size_t>(config_.max_queries, 1);
  if (!(config_.sample_band_m >= 0.0) || !std::isfinite(config_.sample_band_m))
    config_.sample_band_m = 0.0;
  pairs_ = std::min(oracle_.pair_count(), kMaxPairs);
  for (std::size_t p = 0; p < pairs_; ++p) {
    oracle_.sweep_coefficients(p, coef_[p]);
    for (auto& c : coef_[p]) c = std::isfinite(c) ? std::abs(c) : 1e3;  // unknown: huge bound
    d_low_[p] = oracle_.d_low(p);
    d_high_[p] = std::max(oracle_.d_high(p), d_low_[p]);
  }
}

Scalar SweptChecker::motion_bound(std::size_t pair, const JointArray& a,
                                  const JointArray& b) const noexcept {
  Scalar m = 0.0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) m += coef_[pair][j] * std::abs(b[j] - a[j]);
  return std::isfinite(m) ? m : std::numeric_limits<Scalar>::infinity();
}

bool SweptChecker::query(const JointArray& q, const Mask& wanted, Distances& d, SweptResult& out,
                         Scalar sigma) noexcept {
  ++out.queries;
  const bool every =
      std::all_of(wanted.begin(), wanted.begin() + static_cast<std::ptrdiff_t>(pairs_),
                  [](bool w) { return w; });
  const std::span<Scalar> values(d.data(), pairs_);
  const bool ok =
      every ? oracle_.query(q, values)
            : oracle_.query_pairs(q, std::span<const bool>(wanted.data(), pairs_), values);
  if (!ok) {
    out.ok = false;
    return false;
  }
  for (std::size_t p = 0; p < pairs_; ++p) {
    if (!wanted[p]) continue;
    if (!std::isfinite(d[p]) && !(d[p] > 0)) {  // NaN or -inf from the oracle: fail safe
      out.ok = false;
      return false;
    }
    PairSweep& ps = out.pairs[p];
    if (d[p] < ps.min_sample_m) {
      ps.min_sample_m = d[p];
      ps.sigma_min_sample = sigma;
    }
  }
  return true;
}

bool SweptChecker::query_next(const Distances& d_prev, const Distances& m, const JointArray& q,
                              Distances& d, SweptResult& out, Scalar sigma) noexcept {
  // Carried bound: no point moves relative to the other body by more than m on the way, so
  // d(q) >= d_prev - m. A pair that stays clear of its level by one more such step keeps it.
  for (std::size_t p = 0; p < pairs_; ++p) {
    const Scalar carried = d_prev[p] - m[p];
    wanted_[p] = tracked(p, out) && !(carried - m[p] >= clear_level(p));
    if (!wanted_[p]) d[p] = carried;
  }
  return query(q, wanted_, d, out, sigma);
}

void SweptChecker::step_bounds(std::span<const PathPoint> path, std::size_t k) noexcept {
  if (step_k_ == k) return;
  for (std::size_t p = 0; p < pairs_; ++p)
    step_[p] = motion_bound(p, path[k - 1].q_rad, path[k].q_rad);
  step_k_ = k;
}

void SweptChecker::mark(std::size_t p, Scalar sigma, bool unproven, SweptResult& out) noexcept {
  PairSweep& ps = out.pairs[p];
  if (unproven) {
    ps.sigma_unproven = std::min(ps.sigma_unproven, sigma);
    if (sigma < out.first_unproven_sigma) {
      out.first_unproven_sigma = sigma;
      out.first_unproven_pair = static_cast<int>(p);
    }
  } else {
    ps.sigma_violation = std::min(ps.sigma_violation, sigma);
    if (sigma < out.first_violation_sigma) {
      out.first_violation_sigma = sigma;
      out.first_violation_pair = static_cast<int>(p);
    }
  }
}

void SweptChecker::segment(const PathPoint& a, const Distances& da, const PathPoint& b,
                           const Distances& db, const Distances& m, std::size_t depth,
                           const Mask& known, const Mask& active, SweptResult& out) noexcept {
  Mask& child = masks_[depth];
  Mask& sample = known_[depth];
  bool need = false;
  for (std::size_t p = 0; p < pairs_; ++p) {
    child[p] = false;
    sample[p] = false;
    if (!known[p] || !tracked(p, out)) continue;
    const Scalar lb = std::min({0.5 * (da[p] + db[p] - m[p]), da[p], db[p]});
    // A pair whose bound clears d_high (and tau) here needs no value inside: every sample would
    // be fully clear. The others are sampled (their smallest clearance drives the beep).
    sample[p] = lb < clear_level(p);
    if (!active[p]) continue;
    if (lb >= tau_[p]) {
      out.pairs[p].min_bound_m = std::min(out.pairs[p].min_bound_m, lb);
    } else {
      child[p] = true;
      need = true;
    }
  }
  if (!need) return;
  if (depth >= config_.max_depth || out.queries >= config_.max_queries) {
    // At the deepest level the bound (or a sample) is below tau: a predicted violation. Out of
    // budget before that: unproven, its own cause.
    const bool unproven = depth < config_.max_depth;
    if (unproven) out.budget_exhausted = true;
    for (std::size_t p = 0; p < pairs_; ++p) {
      if (!child[p]) continue;
      const Scalar lb = std::min({0.5 * (da[p] + db[p] - m[p]), da[p], db[p]});
      PairSweep& ps = out.pairs[p];
      ps.min_bound_m = std::min(ps.min_bound_m, lb);
      // A queried end below tau is a violation whatever the budget.
      mark(p, a.sigma, unproven && std::min(da[p], db[p]) >= tau_[p], out);
    }
    return;
  }
  PathPoint mid;
  for (std::size_t j = 0; j < kMaxJoints; ++j) mid.q_rad[j] = 0.5 * (a.q_rad[j] + b.q_rad[j]);
  mid.sigma = 0.5 * (a.sigma + b.sigma);
  Distances& dm = pool_[depth];
  if (!query(mid.q_rad, sample, dm, out, mid.sigma)) return;
  // Each half of a straight joint segment moves half as far; the factor covers the rounding of
  // the midpoint.
  Distances& half = half_[depth];
  for (std::size_t p = 0; p < pairs_; ++p)
    if (sample[p]) half[p] = 0.5 * m[p] * (1.0 + 1e-12);
  segment(a, da, mid, dm, half, depth + 1, sample, child, out);
  if (!out.ok) return;
  segment(mid, dm, b, db, half, depth + 1, sample, child, out);
}

void SweptChecker::check(std::span<const PathPoint> path, SweptResult& out) noexcept {
  reset(out, pairs_);
  const std::size_t n = std::min(path.size(), kMaxPathPoints);
  if (n == 0) return;
  for (std::size_t p = 0; p < pairs_; ++p) all_[p] = true;
  if (!query(path[0].q_rad, all_, anchor_, out, path[0].sigma)) return;
  const bool any_inside =
      set_levels(anchor_, d_low_, config_.closer_epsilon_m, pairs_, out, tau_, inside_);
  // Only the first pairs_ entries are used: filling the whole capacity (kMaxPairs) per sample
  // and per re-anchor would cost more than the scene's queries in a small cell.
  Distances cum;  // bound accumulated from the anchor along the polyline
  std::fill_n(cum.begin(), pairs_, 0.0);
  step_k_ = 0;
  std::size_t anchor = 0;
  std::size_t k = 1;
  while (k < n) {
    // Past the first violation only the pairs inside d_low matter (stop_after_violation).
    if (config_.stop_after_violation && out.first_violation_pair >= 0 && !any_inside) return;
    step_bounds(path, k);
    bool certified = true;
    for (std::size_t p = 0; p < pairs_ && certified; ++p) {
      if (!tracked(p, out)) continue;
      const Scalar c = cum[p] + step_[p];
      if (anchor_[p] - c < std::max(d_high_[p], tau_[p])) certified = false;
    }
    if (certified) {  // path[k] and everything before it proven fully clear from the anchor
      for (std::size_t p = 0; p < pairs_; ++p) {
        cum[p] += step_[p];
        out.pairs[p].min_bound_m = std::min(out.pairs[p].min_bound_m, anchor_[p] - cum[p]);
      }
      ++k;
      continue;
    }
    if (k - 1 > anchor) {  // re-anchor at the last certified point, then retry k from there
      if (out.queries >= config_.max_queries) {
        out.budget_exhausted = true;
      } else {
        // cum: the polyline's bound from the anchor to path[k - 1] (never below the chord's).
        if (!query_next(anchor_, cum, path[k - 1].q_rad, anchor_, out, path[k - 1].sigma)) return;
        anchor = k - 1;
        std::fill_n(cum.begin(), pairs_, 0.0);
        continue;
      }
    }
    if (out.queries >= config_.max_queries) {
      // No budget left for the rest of the path: unproven from the first unproven point for
      // every pair the bound cannot clear (a violation if the anchor itself is below tau).
      out.budget_exhausted = true;
      for (std::size_t p = 0; p < pairs_; ++p) {
        if (!tracked(p, out)) continue;
        Scalar c = cum[p];
        for (std::size_t i = k; i < n; ++i) c += motion_bound(p, path[i - 1].q_rad, path[i].q_rad);
        const Scalar lb = anchor_[p] - c;
        out.pairs[p].min_bound_m = std::min(out.pairs[p].min_bound_m, lb);
        if (lb < tau_[p]) mark(p, path[k - 1].sigma, anchor_[p] >= tau_[p], out);
      }
      return;
    }
    // Segment anchor -> k (the anchor is path[k - 1] here): query its end and sweep it.
    if (!query_next(anchor_, step_, path[k].q_rad, next_, out, path[k].sigma)) return;
    segment(path[k - 1], anchor_, path[k], next_, step_, 0, all_, all_, out);
    if (!out.ok) return;
    anchor_ = next_;
    anchor = k;
    std::fill_n(cum.begin(), pairs_, 0.0);
    ++k;
  }
}

}  // namespace vigil::watchdog

// Swept check: lazy skipping where the bound proves "fully clear", bisection where it does not.
#include "vigil/watchdog/swept_check.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

SweptChecker::SweptChecker(ClearanceOracle& oracle, const SweptConfig& config) noexcept
    : oracle_(oracle), config_(config) {
  config_.max_depth = std::min(config_.max_depth, kMaxSweepDepth);
  config_.max_queries = std::max<std::size_t>(config_.max_queries, 1);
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

bool SweptChecker::query(const JointArray& q, Distances& d, SweptResult& out,
                         Scalar sigma) noexcept {
  ++out.queries;
  if (!oracle_.query(q, std::span<Scalar>(d.data(), pairs_))) {
    out.ok = false;
    return false;
  }
  for (std::size_t p = 0; p < pairs_; ++p) {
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
                           const Distances& db, std::size_t depth, const Mask& active,
                           SweptResult& out) noexcept {
  Mask& child = masks_[depth];
  bool need = false;
  for (std::size_t p = 0; p < pairs_; ++p) {
    child[p] = false;
    if (!active[p]) continue;
    const Scalar m = motion_bound(p, a.q_rad, b.q_rad);
    const Scalar lb = std::min({0.5 * (da[p] + db[p] - m), da[p], db[p]});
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
      const Scalar m = motion_bound(p, a.q_rad, b.q_rad);
      const Scalar lb = std::min({0.5 * (da[p] + db[p] - m), da[p], db[p]});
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
  if (!query(mid.q_rad, dm, out, mid.sigma)) return;
  segment(a, da, mid, dm, depth + 1, child, out);
  if (!out.ok) return;
  segment(mid, dm, b, db, depth + 1, child, out);
}

void SweptChecker::check(std::span<const PathPoint> path, SweptResult& out) noexcept {
  out.ok = true;
  out.budget_exhausted = false;
  out.queries = 0;
  out.pair_count = pairs_;
  out.first_violation_pair = -1;
  out.first_violation_sigma = kNoViolation;
  out.first_unproven_pair = -1;
  out.first_unproven_sigma = kNoViolation;
  for (std::size_t p = 0; p < pairs_; ++p) out.pairs[p] = PairSweep{};
  const std::size_t n = std::min(path.size(), kMaxPathPoints);
  if (n == 0) return;
  if (!query(path[0].q_rad, anchor_, out, path[0].sigma)) return;
  for (std::size_t p = 0; p < pairs_; ++p) {
    out.pairs[p].now_m = anchor_[p];
    out.pairs[p].min_bound_m = anchor_[p];
    // Outside d_low, entering it is the violation. Already inside (a start pose, a stop that
    // ended there), only getting closer by more than the noise is; min(d_low, now - eps) would
    // trail a slow approach by eps every sample and let it creep through d_low.
    tau_[p] = anchor_[p] >= d_low_[p] ? d_low_[p] : anchor_[p] - config_.closer_epsilon_m;
  }
  // Only the first pairs_ entries are used: filling the whole capacity (kMaxPairs) per sample
  // and per re-anchor would cost more than the scene's queries in a small cell.
  Mask all;
  std::fill_n(all.begin(), pairs_, true);
  std::array<Scalar, kMaxPairs> cum;  // bound accumulated from the anchor along the polyline
  std::fill_n(cum.begin(), pairs_, 0.0);
  std::size_t anchor = 0;
  std::size_t k = 1;
  while (k < n) {
    bool certified = true;
    for (std::size_t p = 0; p < pairs_ && certified; ++p) {
      const Scalar c = cum[p] + motion_bound(p, path[k - 1].q_rad, path[k].q_rad);
      if (anchor_[p] - c < std::max(d_high_[p], tau_[p])) certified = false;
    }
    if (certified) {  // path[k] and everything before it proven fully clear from the anchor
      for (std::size_t p = 0; p < pairs_; ++p) {
        cum[p] += motion_bound(p, path[k - 1].q_rad, path[k].q_rad);
        out.pairs[p].min_bound_m = std::min(out.pairs[p].min_bound_m, anchor_[p] - cum[p]);
      }
      ++k;
      continue;
    }
    if (k - 1 > anchor) {  // re-anchor at the last certified point, then retry k from there
      if (out.queries >= config_.max_queries) {
        out.budget_exhausted = true;
      } else {
        if (!query(path[k - 1].q_rad, anchor_, out, path[k - 1].sigma)) return;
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
        Scalar c = cum[p];
        for (std::size_t i = k; i < n; ++i) c += motion_bound(p, path[i - 1].q_rad, path[i].q_rad);
        const Scalar lb = anchor_[p] - c;
        out.pairs[p].min_bound_m = std::min(out.pairs[p].min_bound_m, lb);
        if (lb < tau_[p]) mark(p, path[k - 1].sigma, anchor_[p] >= tau_[p], out);
      }
      return;
    }
    // Segment anchor -> k (the anchor is path[k - 1] here): query its end and sweep it.
    if (!query(path[k].q_rad, next_, out, path[k].sigma)) return;
    segment(path[k - 1], anchor_, path[k], next_, 0, all, out);
    if (!out.ok) return;
    anchor_ = next_;
    anchor = k;
    std::fill_n(cum.begin(), pairs_, 0.0);
    ++k;
  }
}

}  // namespace vigil::watchdog

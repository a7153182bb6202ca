// Swept clearance along a predicted joint-space path: certified lower bounds between samples.
//
// Between two configurations on a straight joint segment, no point of a pair's bodies moves
// relative to the other by more than M = sum_j coef_j |dq_j| (ClearanceOracle). With the exact
// (or lower-bound) clearances d_a, d_b at the ends, every intermediate clearance is at least
// (d_a + d_b - M) / 2. Where that bound falls below the level that matters, the segment is
// bisected (bounded depth and query budget). A segment still below the level at the deepest
// bisection is a predicted violation; one left unproven because the query budget ran out is
// reported apart (sigma_unproven: "budget exhausted on pair X"), and the decision treats it
// like a violation there (fail safe). Nothing thin can slip between two samples.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <span>

#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/watchdog/clearance_oracle.hpp"

namespace vigil::watchdog {

/// One predicted configuration; sigma is the path coordinate (monotone; unit set by the
/// predictor: m of TCP travel for jogs, seconds of nominal motion for AUTO).
struct PathPoint {
  JointArray q_rad{};
  Scalar sigma = 0.0;
};

struct SweptConfig {
  std::size_t max_depth = 6;         ///< bisection depth per segment (<= kMaxSweepDepth)
  std::size_t max_queries = 96;      ///< oracle queries per check, path points included
  Scalar closer_epsilon_m = 1.0e-3;  ///< "closer than now" must beat measurement noise
  /// Pairs are sampled while their bound is below d_high + this (m): the decision's beep
  /// hysteresis reads predicted clearances up to that far above d_high (beep_leave_band).
  Scalar sample_band_m = 0.0;
  /// Once a violation is found, sweep on only the pairs already inside d_low (a violation of
  /// theirs anywhere is an e-stop). The decision reads no other pair beyond the first
  /// violation (it stops or slows for the first one), so the rest of the budget is not spent
  /// there; per-pair figures (min_sample_m, sigma_violation) then end at that point. Off for
  /// the pre-motion check, whose refusal names the smallest clearance along the whole move.
  bool stop_after_violation = false;
};

inline constexpr Scalar kNoViolation = std::numeric_limits<Scalar>::infinity();

struct PairSweep {
  Scalar now_m = kNoViolation;         ///< clearance at the first path point
  Scalar min_sample_m = kNoViolation;  ///< smallest exact/queried clearance along the path
  Scalar min_bound_m = kNoViolation;   ///< certified lower bound over the whole path
  Scalar sigma_min_sample = 0.0;       ///< where min_sample_m was seen
  /// First path coordinate where the certified bound drops below tau = d_low (now >= d_low) or
  /// now - eps (already inside d_low) at the deepest bisection (kNoViolation: none).
  /// Conservative: the start of the offending sub-segment.
  Scalar sigma_violation = kNoViolation;
  /// First path coordinate the query budget left unproven for this pair (kNoViolation: none).
  Scalar sigma_unproven = kNoViolation;
};

struct SweptResult {
  bool ok = true;                 ///< false: a query failed (treat as collision)
  bool budget_exhausted = false;  ///< some segment stayed unproven (first_unproven_*)
  std::size_t queries = 0;
  std::size_t pair_count = 0;
  std::array<PairSweep, kMaxPairs> pairs{};
  int first_violation_pair = -1;  ///< pair of the earliest predicted violation
  Scalar first_violation_sigma = kNoViolation;
  int first_unproven_pair = -1;  ///< pair of the earliest budget-unproven segment
  Scalar first_unproven_sigma = kNoViolation;
};

class SweptChecker {
 public:
  /// Keeps a reference to the oracle; reads its pairs and sweep coefficients once.
  SweptChecker(ClearanceOracle& oracle, const SweptConfig& config) noexcept;
  explicit SweptChecker(ClearanceOracle& oracle) noexcept : SweptChecker(oracle, SweptConfig{}) {}

  /// Checks the polyline through path[0..n) (path[0] = now). noexcept, no heap.
  void check(std::span<const PathPoint> path, SweptResult& out) noexcept;

  [[nodiscard]] const SweptConfig& config() const noexcept { return config_; }
  [[nodiscard]] ClearanceOracle& oracle() noexcept { return oracle_; }
  /// Motion bound of a pair between two configurations, m.
  [[nodiscard]] Scalar motion_bound(std::size_t pair, const JointArray& a,
                                    const JointArray& b) const noexcept;

 private:
  using Distances = std::array<Scalar, kMaxPairs>;
  using Mask = std::array<bool, kMaxPairs>;
  /// Queries the pairs of `wanted` at q into d (the others of d are left as they are).
  bool query(const JointArray& q, const Mask& wanted, Distances& d, SweptResult& out,
             Scalar sigma) noexcept;
  /// A path point after `prev` (values at the previous path point): a pair whose carried bound
  /// d_prev - M stays clear of its level by one more such step is not queried, it keeps the
  /// carried bound (exact or lower bound, never more).
  /// m: each pair's motion bound from q_prev to q.
  bool query_next(const Distances& d_prev, const Distances& m, const JointArray& q, Distances& d,
                  SweptResult& out, Scalar sigma) noexcept;
  /// step_[p] = motion bound of path[k - 1] -> path[k] (computed once per k).
  void step_bounds(std::span<const PathPoint> path, std::size_t k) noexcept;
  void mark(std::size_t pair, Scalar sigma, bool unproven, SweptResult& out) noexcept;
  /// known: the pairs whose values da, db hold (the others are proven fully clear on the
  /// segment); active: those of them whose bound is still below tau.
  /// m: each known pair's motion bound on the segment (halved for each bisection).
  void segment(const PathPoint& a, const Distances& da, const PathPoint& b, const Distances& db,
               const Distances& m, std::size_t depth, const Mask& known, const Mask& active,
               SweptResult& out) noexcept;
  /// False for a pair the sweep no longer follows (stop_after_violation).
  [[nodiscard]] bool tracked(std::size_t p, const SweptResult& out) const noexcept {
    return !config_.stop_after_violation || out.first_violation_pair < 0 || inside_[p];
  }
  /// The level above which a pair needs no value: fully clear (d_high + sample band) and above tau.
  [[nodiscard]] Scalar clear_level(std::size_t p) const noexcept {
    return std::max(d_high_[p] + config_.sample_band_m, tau_[p]);
  }

  ClearanceOracle& oracle_;
  SweptConfig config_;
  std::size_t pairs_ = 0;
  std::array<JointArray, kMaxPairs> coef_{};
  std::array<Scalar, kMaxPairs> d_low_{}, d_high_{}, tau_{};
  std::array<Distances, kMaxSweepDepth + 1> pool_{}, half_{};
  Distances step_{};
  std::size_t step_k_ = 0;  ///< the k of step_ (0: none yet)
  std::array<Mask, kMaxSweepDepth + 1> masks_{}, known_{};
  Mask all_{}, wanted_{};
  Mask inside_{};  ///< pairs inside d_low at the first path point
  Distances anchor_{}, next_{};
};

}  // namespace vigil::watchdog

// What the watchdog needs from geometry: per-pair clearance at a configuration, and how far a
// pair can move per joint step (for the swept bound). SceneOracle adapts geometry::Scene.
#pragma once

#include <cstddef>
#include <span>

#include "vigil/core/types.hpp"

namespace vigil::watchdog {

class ClearanceOracle {
 public:
  virtual ~ClearanceOracle() = default;
  [[nodiscard]] virtual std::size_t pair_count() const noexcept = 0;
  /// The pair's thresholds, m (paper: d_low never enter, d_high fully clear).
  [[nodiscard]] virtual Scalar d_low(std::size_t pair) const noexcept = 0;
  [[nodiscard]] virtual Scalar d_high(std::size_t pair) const noexcept = 0;
  /// Short pair name for messages (static storage or owned by the oracle).
  [[nodiscard]] virtual const char* pair_name(std::size_t pair) const noexcept = 0;
  /// Signed clearance of every pair at joints q, m; out.size() == pair_count(). Each value is
  /// exact or a proven lower bound. False when the query failed (the caller treats it as a
  /// collision). noexcept, no heap.
  [[nodiscard]] virtual bool query(const JointArray& q, std::span<Scalar> out_m) noexcept = 0;
  /// The same for the pairs with wanted[p] only (the swept check's bisection needs the few
  /// pairs its bound has not cleared yet); out_m[p] of the others is unspecified. Each wanted
  /// value is exact below the pair's d_high and a proven lower bound above it. The default
  /// computes every pair.
  [[nodiscard]] virtual bool query_pairs(const JointArray& q, std::span<const bool> wanted,
                                         std::span<Scalar> out_m) noexcept {
    (void)wanted;
    return query(q, out_m);
  }
  /// Swept bound: along the straight joint segment q_a -> q_b, no point of the pair's bodies
  /// moves relative to the other body by more than sum_j coef[j] * |q_b[j] - q_a[j]| (m).
  virtual void sweep_coefficients(std::size_t pair, JointArray& coef_m_per_rad) const noexcept = 0;
};

}  // namespace vigil::watchdog

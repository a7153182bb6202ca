// DistanceProvider over the geometry Scene: per-pair distances and the Scene's d_low/d_high.
#pragma once

#include <vector>

#include "vigil/geometry/scene.hpp"
#include "vigil/planner/constraints.hpp"

namespace vigil::planner {

/// Wraps a Scene (one per thread: queries mutate its warm starts). Pair thresholds are read
/// once at construction, so set them on the Scene first. Distances of pairs the Scene culls
/// are lower bounds above the pair's d_high, which eq. 5 maps to 1 exactly as the true value
/// would; a failed pair query is reported as distance 0 (a collision).
class SceneDistances final : public DistanceProvider {
 public:
  explicit SceneDistances(geometry::Scene& scene);
  [[nodiscard]] std::span<const Pair> pairs() const noexcept override { return pairs_; }
  [[nodiscard]] bool distances(const JointArray& q, std::span<Scalar> out) override;
  /// Last query's full result (witness points, closest pair).
  [[nodiscard]] const geometry::ClearanceResult& last() const noexcept { return result_; }

 private:
  geometry::Scene& scene_;
  std::vector<Pair> pairs_;
  geometry::ClearanceRequest request_;
  geometry::ClearanceResult result_;
};

}  // namespace vigil::planner

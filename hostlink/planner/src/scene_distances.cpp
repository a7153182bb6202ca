#include "vigil/planner/scene_distances.hpp"

#include <algorithm>

namespace vigil::planner {

SceneDistances::SceneDistances(geometry::Scene& scene) : scene_(scene) {
  request_.all_depths = true;  // eq. 5 of every overlapping pair from its true depth
  pairs_.reserve(scene.pair_count());
  for (std::size_t i = 0; i < scene.pair_count(); ++i) {
    const geometry::ScenePair& p = scene.pair(static_cast<int>(i));
    pairs_.push_back({scene.pair_name(static_cast<int>(i)), p.d_low, p.d_high});
  }
}

bool SceneDistances::distances(const JointArray& q, std::span<Scalar> out) {
  scene_.clearance(q, request_, result_);
  const std::size_t n = std::min(out.size(), pairs_.size());
  for (std::size_t i = 0; i < n; ++i) {
    const geometry::PairDistance& d = result_.pairs[i];
    out[i] =
        geometry::counts_as_collision(d.status) ? std::min<Scalar>(d.distance, 0.0) : d.distance;
  }
  return true;
}

}  // namespace vigil::planner

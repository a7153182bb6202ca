// The start-pose check: a cell whose home (or configured start) pose is in collision is an
// error at load, in every executable that models the robot (docs/cell.md, "Bring your own cell").
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "vigil/geometry/scene.hpp"

namespace vigil::geometry {

/// Fine when no pair of the scene overlaps at q; else StartPoseInCollision, the message naming
/// the pair: "probe/tip <-> part/cube overlap by 3.2 mm" (a failed query counts as an overlap:
/// fail safe). Not real-time (allocates).
[[nodiscard]] inline Status<GeometryResultError> check_start_pose(Scene& scene,
                                                                  const JointArray& q) {
  ClearanceRequest request;
  auto result = std::make_unique<ClearanceResult>();
  scene.clearance(q, request, *result);
  if (!result->collision && result->min_distance >= 0.0) return {};
  const std::string pair =
      result->closest_pair >= 0 ? scene.pair_name(result->closest_pair) : "a pair";
  char depth[64];
  std::snprintf(depth, sizeof depth, "%.1f mm", -result->min_distance * 1000.0);
  return GeometryResultError{
      GeometryError::StartPoseInCollision,
      pair + (result->min_distance < 0.0 ? " overlap by " + std::string(depth)
                                         : " collide (query failed)")};
}

}  // namespace vigil::geometry

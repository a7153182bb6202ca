// Generated cells of many bodies for the scale benchmarks and tests (never a product cell): the
// reference cell's arm among fences, racks and fixtures placed from a seed, optionally with
// further copies of the arm (docs/geometry.md, "Scale").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/result.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::geometry::scale {

struct ScaleCellSpec {
  /// Bodies of the one-robot cell: the reference cell's 23 plus generated static ones (at
  /// least the reference cell). Further robots add their own bodies on top.
  std::size_t bodies = 100;
  /// Arms in the cell (1..kMaxScaleRobots). Copies of the reference arm on their own bases,
  /// driven by the same joint values as the first (the joint vector holds one arm: kMaxJoints).
  int robots = 1;
  std::uint64_t seed = 1;
};

/// Arms a generated cell can hold (their bases: docs/geometry.md, "Scale").
inline constexpr int kMaxScaleRobots = 4;

struct ScaleCell {
  cell::CellModel cell;  ///< the reference cell plus the arm copies (links "r<k>_<name>")
  Scene scene;  ///< every pair (cell::scene_from_cell rules), generated bodies on the world
  /// Per body: the robot whose MOVING part it is (1..robots; the rotary table counts for robot
  /// 1, whose cell it is), 0 for bodies fixed to the world (robot pedestals included).
  std::vector<int> robot_of_body;
  std::size_t generated = 0;  ///< static bodies added to the reference cell
};

/// Builds the cell: deterministic for a spec. The static bodies keep out of every arm's reach
/// (the first kMaxScaleRobots bases, whatever `robots` is), so each spec has the same obstacles.
/// robot = 0: every pair (cell::scene_from_cell rules). robot = k (1..robots): only the pairs one
/// watchdog of robot k guards, those with a moving body of robot k (robot-robot pairs are then
/// in both robots' scenes); several of these in one process are one watchdog per robot.
/// Error text when the spec is out of range or the capacities (kMaxLinks, kMaxBodies,
/// kMaxPairs) do not hold it.
[[nodiscard]] Result<ScaleCell, std::string> make_scale_cell(const cell::CellModel& reference,
                                                             const ScaleCellSpec& spec,
                                                             int robot = 0);

/// n joint configurations drawn uniformly within the tree's joint limits (+-pi where unlimited).
[[nodiscard]] std::vector<JointArray> random_configurations(const kinematics::Tree& tree, int n,
                                                            std::uint64_t seed);

}  // namespace vigil::geometry::scale

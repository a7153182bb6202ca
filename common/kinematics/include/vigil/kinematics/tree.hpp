// Kinematic tree of a cell (from URDF): forward kinematics of every link, fixed memory.
#pragma once

#include <array>
#include <cstdint>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"

namespace vigil::kinematics {

enum class JointType : std::uint8_t { Fixed, Revolute, Prismatic };

/// One URDF joint. Links are numbered in topological order (parent before child),
/// link 0 is the root ("world").
struct TreeJoint {
  JointType type = JointType::Fixed;
  std::int16_t parent_link = -1;
  std::int16_t child_link = -1;
  std::int16_t q_index = -1;               ///< index into JointArray, -1 for fixed joints
  Iso3 T_parent_joint = Iso3::Identity();  ///< joint frame in the parent link frame at q = 0
  Vec3 axis = Vec3::UnitZ();               ///< unit axis in the joint frame
  Scalar lower = 0.0, upper = 0.0;         ///< position limits, rad or m (+-inf if continuous)
  bool continuous = false;                 ///< URDF "continuous": revolute without limits
  Scalar velocity_limit = 0.0;             ///< rad/s or m/s
};

/// Poses of all links, world frame.
using LinkPoses = std::array<Iso3, kMaxLinks>;

class Tree {
 public:
  /// Joints in topological order (each child link appears once).
  FixedVector<TreeJoint, kMaxLinks> joints;
  std::size_t link_count = 1;  ///< including the root
  std::size_t dof = 0;         ///< number of movable joints (q indices 0..dof-1)

  /// T_world_link for every link at joint values q. Bounded work, no heap.
  void forward(const JointArray& q, LinkPoses& T_world_link) const noexcept;
};

}  // namespace vigil::kinematics

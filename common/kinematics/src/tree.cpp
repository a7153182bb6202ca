// Forward kinematics of a URDF tree: one pass over the joints in topological order.
#include "vigil/kinematics/tree.hpp"

#include <cmath>

namespace vigil::kinematics {

void Tree::forward(const JointArray& q, LinkPoses& T_world_link) const noexcept {
  T_world_link[0] = Iso3::Identity();
  for (std::size_t i = 1; i < kMaxLinks; ++i) T_world_link[i] = Iso3::Identity();
  for (const TreeJoint& j : joints) {
    if (j.parent_link < 0 || j.child_link < 0 ||
        static_cast<std::size_t>(j.child_link) >= kMaxLinks ||
        static_cast<std::size_t>(j.parent_link) >= kMaxLinks) {
      continue;  // malformed joint (the loader never produces one): leave the child at identity
    }
    Scalar v = 0.0;
    if (j.q_index >= 0 && static_cast<std::size_t>(j.q_index) < kMaxJoints)
      v = q[static_cast<std::size_t>(j.q_index)];
    if (!std::isfinite(v)) v = 0.0;
    Iso3 T = T_world_link[static_cast<std::size_t>(j.parent_link)] * j.T_parent_joint;
    switch (j.type) {
      case JointType::Revolute:
        T.rotate(Eigen::AngleAxis<Scalar>(v, j.axis));
        break;
      case JointType::Prismatic:
        T.translate(j.axis * v);
        break;
      case JointType::Fixed:
        break;
    }
    T_world_link[static_cast<std::size_t>(j.child_link)] = T;
  }
}

}  // namespace vigil::kinematics

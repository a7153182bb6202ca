// Scene adapter. The reach bound: a revolute joint's axis passes through its child link's
// origin, so every point of a body lies within (chain of link offsets + sphere) of every
// ancestor joint's axis, whatever the configuration.
#include "vigil/watchdog/scene_oracle.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

std::vector<JointArray> body_reach(const geometry::Scene& scene) {
  const kinematics::Tree& tree = scene.tree();
  std::vector<int> parent_joint(kMaxLinks, -1);
  for (std::size_t j = 0; j < tree.joints.size(); ++j) {
    const int child = tree.joints[j].child_link;
    if (child >= 0 && static_cast<std::size_t>(child) < kMaxLinks) parent_joint[static_cast<std::size_t>(child)] = static_cast<int>(j);
  }
  std::vector<JointArray> reach(scene.body_count());
  for (std::size_t b = 0; b < scene.body_count(); ++b) {
    const geometry::SceneBody& body = scene.body(static_cast<int>(b));
    JointArray r{};
    Scalar len = body.sphere_link.centre.norm() + body.sphere_link.radius;
    int link = body.link;
    for (std::size_t guard = 0; guard < kMaxLinks && link > 0; ++guard) {
      const int ji = parent_joint[static_cast<std::size_t>(link)];
      if (ji < 0) break;
      const kinematics::TreeJoint& j = tree.joints[static_cast<std::size_t>(ji)];
      if (j.q_index >= 0 && static_cast<std::size_t>(j.q_index) < kMaxJoints) {
        const auto qi = static_cast<std::size_t>(j.q_index);
        if (j.type == kinematics::JointType::Revolute) {
          r[qi] += len;
        } else if (j.type == kinematics::JointType::Prismatic) {
          r[qi] += 1.0;
          len += std::max(std::abs(j.lower), std::abs(j.upper));
        }
      }
      len += j.T_parent_joint.translation().norm();
      link = j.parent_link;
    }
    reach[b] = r;
  }
  return reach;
}

SceneOracle::SceneOracle(geometry::Scene& scene) : scene_(scene) {
  const auto reach = body_reach(scene_);
  const std::size_t n = scene_.pair_count();
  names_.resize(n);
  coef_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const geometry::ScenePair& sp = scene_.pair(static_cast<int>(p));
    names_[p] = scene_.pair_name(static_cast<int>(p));
    for (std::size_t j = 0; j < kMaxJoints; ++j) coef_[p][j] = reach[sp.body_a][j] + reach[sp.body_b][j];
  }
  refresh_thresholds();
}

void SceneOracle::refresh_thresholds() {
  const std::size_t n = scene_.pair_count();
  d_low_.resize(n);
  d_high_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    d_low_[p] = scene_.pair(static_cast<int>(p)).d_low;
    d_high_[p] = scene_.pair(static_cast<int>(p)).d_high;
  }
}

bool SceneOracle::query(const JointArray& q, std::span<Scalar> out) noexcept {
  scene_.clearance(q, request_, result_);
  const std::size_t n = std::min(out.size(), scene_.pair_count());
  for (std::size_t p = 0; p < n; ++p) {
    const geometry::PairDistance& pd = result_.pairs[p];
    // Overlap is a real (negative) clearance; a failed or invalid query is not a number we
    // may trust: fail safe. IterationLimit keeps its proven lower bound.
    if (pd.status == geometry::DistanceStatus::InvalidInput ||
        pd.status == geometry::DistanceStatus::PenetrationFailed || std::isnan(pd.distance)) {
      return false;
    }
    out[p] = pd.distance;
  }
  return true;
}

}  // namespace vigil::watchdog

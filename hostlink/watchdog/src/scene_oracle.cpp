// Scene adapter. The reach bound: a revolute joint's axis passes through its child link's
// origin, so every point of a body lies within (chain of link offsets + sphere) of every
// ancestor joint's axis, whatever the configuration. A pair's bound counts only the joints on
// the tree path between its two bodies.
#include "vigil/watchdog/scene_oracle.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

namespace {

/// A distance the watchdog may use: overlap is a real (negative) clearance and IterationLimit
/// keeps its proven lower bound; a failed or invalid query is not a number we may trust (the
/// caller fails safe).
bool trusted(geometry::DistanceStatus status, Scalar distance) noexcept {
  return status != geometry::DistanceStatus::InvalidInput &&
         status != geometry::DistanceStatus::PenetrationFailed && !std::isnan(distance);
}

/// One joint on a body's chain to the root, with the reach of the body from its axis.
struct ChainJoint {
  std::size_t tree_joint = 0;
  std::size_t q_index = 0;
  Scalar reach = 0.0;  ///< m per rad (revolute) or 1 per m (prismatic)
};

/// The movable joints from a body's link up to the root, nearest first, with its reach from
/// each: the link offsets from that joint down to the body plus the bounding sphere.
std::vector<ChainJoint> body_chain(const geometry::Scene& scene, std::size_t b) {
  const kinematics::Tree& tree = scene.tree();
  std::vector<int> parent_joint(kMaxLinks, -1);
  for (std::size_t j = 0; j < tree.joints.size(); ++j) {
    const int child = tree.joints[j].child_link;
    if (child >= 0 && static_cast<std::size_t>(child) < kMaxLinks)
      parent_joint[static_cast<std::size_t>(child)] = static_cast<int>(j);
  }
  std::vector<ChainJoint> chain;
  const geometry::SceneBody& body = scene.body(static_cast<int>(b));
  Scalar len = body.sphere_link.centre.norm() + body.sphere_link.radius;
  int link = body.link;
  for (std::size_t guard = 0; guard < kMaxLinks && link > 0; ++guard) {
    const int ji = parent_joint[static_cast<std::size_t>(link)];
    if (ji < 0) break;
    const kinematics::TreeJoint& j = tree.joints[static_cast<std::size_t>(ji)];
    if (j.q_index >= 0 && static_cast<std::size_t>(j.q_index) < kMaxJoints) {
      const auto qi = static_cast<std::size_t>(j.q_index);
      if (j.type == kinematics::JointType::Revolute) {
        chain.push_back({static_cast<std::size_t>(ji), qi, len});
      } else if (j.type == kinematics::JointType::Prismatic) {
        chain.push_back({static_cast<std::size_t>(ji), qi, 1.0});
        len += std::max(std::abs(j.lower), std::abs(j.upper));
      }
    }
    len += j.T_parent_joint.translation().norm();
    link = j.parent_link;
  }
  return chain;
}

bool on_chain(const std::vector<ChainJoint>& chain, std::size_t tree_joint) {
  return std::any_of(chain.begin(), chain.end(),
                     [&](const ChainJoint& c) { return c.tree_joint == tree_joint; });
}

}  // namespace

std::vector<JointArray> body_reach(const geometry::Scene& scene) {
  std::vector<JointArray> reach(scene.body_count());
  for (std::size_t b = 0; b < scene.body_count(); ++b) {
    JointArray r{};
    for (const ChainJoint& c : body_chain(scene, b)) r[c.q_index] += c.reach;
    reach[b] = r;
  }
  return reach;
}

JointArray pair_motion_coefficients(const geometry::Scene& scene, std::size_t body_a,
                                    std::size_t body_b) {
  const auto chain_a = body_chain(scene, body_a);
  const auto chain_b = body_chain(scene, body_b);
  JointArray coef{};
  // A joint on both chains (upstream of the two bodies' common ancestor) moves them rigidly
  // together: it cannot change their distance. Only the joints between them count.
  for (const ChainJoint& c : chain_a)
    if (!on_chain(chain_b, c.tree_joint)) coef[c.q_index] += c.reach;
  for (const ChainJoint& c : chain_b)
    if (!on_chain(chain_a, c.tree_joint)) coef[c.q_index] += c.reach;
  return coef;
}

SceneOracle::SceneOracle(geometry::Scene& scene) : scene_(scene) {
  // Every overlapping pair with its exact depth: a pair already inside d_low violates when it
  // gets deeper than now (the sweep's level is its distance now), so a bound will not do.
  request_.all_depths = true;
  const std::size_t n = scene_.pair_count();
  names_.resize(n);
  coef_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const geometry::ScenePair& sp = scene_.pair(static_cast<int>(p));
    names_[p] = scene_.pair_name(static_cast<int>(p));
    coef_[p] = pair_motion_coefficients(scene_, sp.body_a, sp.body_b);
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
    if (!trusted(pd.status, pd.distance)) return false;
    out[p] = pd.distance;
  }
  return true;
}

bool SceneOracle::query_pairs(const JointArray& q, std::span<const bool> wanted,
                              std::span<Scalar> out) noexcept {
  scene_.tree().forward(q, poses_);
  const std::size_t n = std::min({out.size(), wanted.size(), scene_.pair_count()});
  geometry::DistanceRequest dreq = request_.distance;
  geometry::DistanceResult r;
  const auto& pairs = scene_.pairs();
  const auto& bodies = scene_.bodies();
  for (std::size_t p = 0; p < n; ++p) {
    if (!wanted[p]) continue;
    // Exact below d_high (as the whole-scene query), a proven lower bound above it: first the
    // bounding spheres (the whole-scene query's cull), then GJK with threshold d_high.
    const geometry::SceneBody& ba = bodies[pairs[p].body_a];
    const geometry::SceneBody& bb = bodies[pairs[p].body_b];
    const Vec3 ca = poses_[static_cast<std::size_t>(ba.link)] * ba.sphere_link.centre;
    const Vec3 cb = poses_[static_cast<std::size_t>(bb.link)] * bb.sphere_link.centre;
    const Scalar lower = (ca - cb).norm() - ba.sphere_link.radius - bb.sphere_link.radius;
    if (std::isfinite(lower) && lower >= d_high_[p]) {
      out[p] = lower;
      continue;
    }
    dreq.threshold = d_high_[p];
    scene_.pair_distance(static_cast<int>(p), poses_, dreq, r);
    if (!trusted(r.status, r.distance)) return false;
    // IterationLimit keeps its lower bound, clamped to a collision as the scene does.
    out[p] = geometry::counts_as_collision(r.status) ? std::min(r.distance, Scalar(0)) : r.distance;
  }
  return true;
}

}  // namespace vigil::watchdog

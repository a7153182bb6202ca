#include "vigil/planner/constraints.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::planner {
namespace {

Scalar powg(Scalar x, Scalar gamma) noexcept {
  if (!(x > 0.0)) return 0.0;
  if (x >= 1.0) return 1.0;
  return gamma == 1.0 ? x : std::pow(x, gamma);
}

}  // namespace

Scalar joint_limit_factor(Scalar q, Scalar q_min, Scalar q_max, Scalar gamma) noexcept {
  if (!std::isfinite(q) || !(q_max > q_min) || q <= q_min || q >= q_max) return 0.0;
  return powg(std::sin((q - q_min) / (q_max - q_min) * kPi), gamma);
}

Scalar clearance_factor(Scalar d, Scalar d_low, Scalar d_high, Scalar gamma) noexcept {
  if (!std::isfinite(d) || d < d_low) return 0.0;
  if (d >= d_high) return 1.0;
  return powg(std::sin((d - d_low) / (d_high - d_low) * kPi / 2.0), gamma);
}

Scalar JointLimitConstraint::evaluate(const JointArray& q) {
  Scalar f = 1.0;
  for (std::size_t j = 0; j < kArmJoints && f > 0.0; ++j) {
    f *= joint_limit_factor(q[j], q_min_[j], q_max_[j], gamma_[j]);
  }
  return f;
}

Scalar CollisionConstraint::evaluate(const JointArray& q) {
  const auto pairs = provider_.pairs();
  if (!provider_.distances(q, d_)) {
    std::fill(d_.begin(), d_.end(), 0.0);
    return 0.0;  // a failed query counts as a collision
  }
  Scalar f = 1.0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Scalar fi = clearance_factor(d_[i], pairs[i].d_low_m, pairs[i].d_high_m, gamma_);
    f = combine_ == PairCombine::Product ? f * fi : std::min(f, fi);
    if (f <= 0.0) return 0.0;
  }
  return f;
}

ArmPosture arm_posture(const kinematics::ArmKinematics& arm, const ArmJoints& q) noexcept {
  ArmPosture out;
  const Iso3 f0 = arm.frame(q, 0);
  const Iso3 f1 = arm.frame(q, 1);
  const Iso3 f2 = arm.frame(q, 2);
  const Iso3 f3 = arm.frame(q, 3);
  const Iso3 f4 = arm.frame(q, 4);
  const Iso3 f5 = arm.frame(q, 5);
  const Iso3 fl = arm.flange_pose(q);
  const Vec3 wc = fl.translation() - arm.dh.d6 * fl.linear().col(2);

  const Vec3 z0 = f0.linear().col(2);
  const Vec3 r = wc - f0.translation();
  out.shoulder_m = (r - r.dot(z0) * z0).norm();
  const bool shoulder_back = r.dot(f1.linear().col(0)) < 0.0;

  const Vec3 u = f2.translation() - f1.translation();
  const Vec3 w = wc - f2.translation();
  const Scalar uw = u.norm() * w.norm();
  const Scalar elbow = uw > 0.0 ? u.cross(w).dot(f2.linear().col(2)) / uw : 0.0;
  out.elbow_sin = std::abs(elbow);

  const Scalar wrist = f3.linear().col(2).cross(f5.linear().col(2)).dot(f4.linear().col(2));
  out.wrist_sin = std::abs(wrist);
  out.branch = (shoulder_back ? 4 : 0) | (elbow < 0.0 ? 2 : 0) | (wrist < 0.0 ? 1 : 0);
  return out;
}

std::string branch_name(int branch) {
  std::string s = (branch & 4) ? "shoulder-back" : "shoulder-front";
  s += (branch & 2) ? "/elbow-b" : "/elbow-a";
  s += (branch & 1) ? "/wrist-flip" : "/wrist-noflip";
  return s;
}

Scalar SingularityConstraint::evaluate(const JointArray& q) {
  ArmJoints a{};
  std::copy_n(q.begin(), kArmJoints, a.begin());
  const ArmPosture s = arm_posture(arm_, a);
  return clearance_factor(s.shoulder_m, p_.shoulder_low_m, p_.shoulder_high_m, p_.gamma) *
         clearance_factor(s.elbow_sin, p_.elbow_low_sin, p_.elbow_high_sin, p_.gamma) *
         clearance_factor(s.wrist_sin, p_.wrist_low_sin, p_.wrist_high_sin, p_.gamma);
}

void ConstraintSet::add(std::unique_ptr<Constraint> c) {
  if (!c) return;
  if (c->expensive()) {
    items_.push_back(std::move(c));
  } else {
    const auto first_expensive =
        std::find_if(items_.begin(), items_.end(), [](const auto& x) { return x->expensive(); });
    items_.insert(first_expensive, std::move(c));
  }
}

ConstraintSet::Value ConstraintSet::evaluate(const JointArray& q, Scalar beat) {
  Value v;
  v.f = 1.0;
  for (auto& c : items_) {
    v.f *= std::clamp(c->evaluate(q), 0.0, 1.0);
    if (v.f <= 0.0) {
      v.f = 0.0;
      return v;
    }
    if (v.f <= beat) {
      v.exact = false;
      return v;
    }
  }
  return v;
}

std::vector<Scalar> ConstraintSet::factors(const JointArray& q) {
  std::vector<Scalar> out;
  out.reserve(items_.size());
  for (auto& c : items_) out.push_back(std::clamp(c->evaluate(q), 0.0, 1.0));
  return out;
}

}  // namespace vigil::planner

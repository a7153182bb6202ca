// Static pose constraints of the paper's section IV: functions of one robot pose in [0, 1]
// (0: forbidden, 1: fully satisfied) whose product is the map value f (eq. 3).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"

namespace vigil::planner {

/// Eq. 4: f*_j = sin((q - q_min) / (q_max - q_min) * pi)^gamma; 0 at and beyond the limits,
/// 1 at mid-range.
[[nodiscard]] Scalar joint_limit_factor(Scalar q, Scalar q_min, Scalar q_max,
                                        Scalar gamma) noexcept;

/// Eq. 5 as a continuous ramp: 0 below d_low, 1 above d_high and
/// sin((d - d_low) / (d_high - d_low) * pi / 2)^gamma between. The paper prints "* pi",
/// which would fall back to 0 at d_high and jump to 1 just above it; pi/2 is the
/// monotone reading (docs/planner.md). d_high <= d_low gives a step at d_low.
[[nodiscard]] Scalar clearance_factor(Scalar d, Scalar d_low, Scalar d_high, Scalar gamma) noexcept;

/// One static constraint. evaluate() may keep caches (warm starts), hence non-const.
class Constraint {
 public:
  virtual ~Constraint() = default;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  /// Value in [0, 1] for the whole-mechanism joint values q (arm J1..J6, table q[6]).
  [[nodiscard]] virtual Scalar evaluate(const JointArray& q) = 0;
  /// Expensive constraints (collision queries) are evaluated last and skipped when the
  /// cheap ones already rule the pose out.
  [[nodiscard]] virtual bool expensive() const noexcept { return false; }
};

/// Product of eq. 4 over the six arm joints.
class JointLimitConstraint final : public Constraint {
 public:
  JointLimitConstraint(const ArmJoints& q_min, const ArmJoints& q_max, const ArmJoints& gamma)
      : q_min_(q_min), q_max_(q_max), gamma_(gamma) {}
  [[nodiscard]] const char* name() const noexcept override { return "joint_limits"; }
  [[nodiscard]] Scalar evaluate(const JointArray& q) override;

 private:
  ArmJoints q_min_, q_max_, gamma_;
};

/// Distances of the cell's collision pairs at given joint values (implemented by the
/// geometry Scene adapter, or by synthetic providers in tests).
class DistanceProvider {
 public:
  struct Pair {
    std::string name;       ///< "link_a/link_b"
    Scalar d_low_m = 0.0;   ///< eq. 5 d_low: below it the pose is forbidden
    Scalar d_high_m = 0.0;  ///< eq. 5 d_high: above it the pair does not matter
  };
  virtual ~DistanceProvider() = default;
  [[nodiscard]] virtual std::span<const Pair> pairs() const noexcept = 0;
  /// Fills out[i] (m, <= 0 when touching) for every pair; false when the query failed,
  /// which the collision constraint treats as a collision (fail safe).
  [[nodiscard]] virtual bool distances(const JointArray& q, std::span<Scalar> out) = 0;
};

/// How per-pair factors combine into f_C.
enum class PairCombine : std::uint8_t {
  Product,  ///< each pair is one constraint of eq. 3 (default)
  Min,      ///< only the worst pair counts
};

/// Eq. 5 over every collision pair of a DistanceProvider.
class CollisionConstraint final : public Constraint {
 public:
  CollisionConstraint(DistanceProvider& provider, Scalar gamma, PairCombine combine)
      : provider_(provider), gamma_(gamma), combine_(combine), d_(provider.pairs().size(), 0.0) {}
  [[nodiscard]] const char* name() const noexcept override { return "collision"; }
  [[nodiscard]] Scalar evaluate(const JointArray& q) override;
  [[nodiscard]] bool expensive() const noexcept override { return true; }
  /// Distances of the last evaluation, indexed like provider.pairs().
  [[nodiscard]] std::span<const Scalar> last_distances() const noexcept { return d_; }

 private:
  DistanceProvider& provider_;
  Scalar gamma_;
  PairCombine combine_;
  std::vector<Scalar> d_;
};

/// Geometric posture of the arm: the IK branch and the distances to its three
/// singularities, all from forward kinematics (independent of joint offsets).
struct ArmPosture {
  int branch = 0;           ///< bit 2: shoulder back, bit 1: elbow down, bit 0: wrist flipped
  Scalar shoulder_m = 0.0;  ///< wrist centre's distance from the J1 axis (0: shoulder singular)
  Scalar elbow_sin = 0.0;   ///< |sin| of the upper-arm/forearm angle (0: stretched or folded)
  Scalar wrist_sin = 0.0;   ///< |sin| of the J4/J6 axis angle (0: wrist singular)
};
[[nodiscard]] ArmPosture arm_posture(const kinematics::ArmKinematics& arm,
                                     const ArmJoints& q) noexcept;
/// Number of IK branches arm_posture distinguishes.
inline constexpr int kArmBranches = 8;
[[nodiscard]] std::string branch_name(int branch);

/// Thresholds of the singularity constraint: each distance enters through the eq. 5 ramp.
struct SingularityParams {
  Scalar shoulder_low_m = 0.03, shoulder_high_m = 0.12;
  Scalar elbow_low_sin = 0.05, elbow_high_sin = 0.30;
  Scalar wrist_low_sin = 0.09, wrist_high_sin = 0.35;
  Scalar gamma = 1.0;
};

/// Keeps the arm away from its shoulder, elbow and wrist singularities (where joint speeds
/// for a smooth tool path blow up): product of three eq. 5 ramps.
class SingularityConstraint final : public Constraint {
 public:
  SingularityConstraint(const kinematics::ArmKinematics& arm, const SingularityParams& p)
      : arm_(arm), p_(p) {}
  [[nodiscard]] const char* name() const noexcept override { return "singularity"; }
  [[nodiscard]] Scalar evaluate(const JointArray& q) override;

 private:
  const kinematics::ArmKinematics& arm_;
  SingularityParams p_;
};

/// The list of constraints (extensible: add any Constraint). evaluate() multiplies them
/// (eq. 3), cheap ones first.
class ConstraintSet {
 public:
  void add(std::unique_ptr<Constraint> c);
  [[nodiscard]] std::size_t size() const noexcept { return items_.size(); }
  [[nodiscard]] Constraint& at(std::size_t i) noexcept { return *items_[i]; }

  struct Value {
    Scalar f = 0.0;
    bool exact = true;  ///< false: stopped early, f is an upper bound <= beat
  };
  /// f of eq. 3. Stops as soon as the running product drops to `beat` or below (a pose
  /// that cannot beat a better one), returning that upper bound with exact = false.
  [[nodiscard]] Value evaluate(const JointArray& q, Scalar beat = -1.0);
  /// Each factor separately (for reports), in the order of at().
  [[nodiscard]] std::vector<Scalar> factors(const JointArray& q);

 private:
  std::vector<std::unique_ptr<Constraint>> items_;  ///< cheap first, then expensive
};

}  // namespace vigil::planner

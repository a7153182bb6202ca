// ClearanceOracle over geometry::Scene: per-pair clearances and swept-bound coefficients
// derived from the kinematic tree and each body's bounding sphere.
#pragma once

#include <string>
#include <vector>

#include "vigil/geometry/scene.hpp"
#include "vigil/watchdog/clearance_oracle.hpp"

namespace vigil::watchdog {

/// Reach of every body from every joint axis: a bound on |p - axis_j| for all points p of the
/// body, valid in every configuration (sum of the link offsets from joint j down to the body,
/// plus the bounding sphere's centre distance and radius; prismatic joints count their range).
/// coef[body][q_index], m per rad (1 per m for prismatic joints).
[[nodiscard]] std::vector<JointArray> body_reach(const geometry::Scene& scene);

/// Swept-bound coefficients of a body pair, m per rad (1 per m for prismatic joints): along a
/// straight joint segment no point of either body moves relative to the other by more than
/// sum_j coef[j] |dq_j|. Only the joints on the kinematic tree path between the two bodies'
/// links count; a joint upstream of both moves them rigidly together (coefficient 0).
[[nodiscard]] JointArray pair_motion_coefficients(const geometry::Scene& scene, std::size_t body_a,
                                                  std::size_t body_b);

class SceneOracle final : public ClearanceOracle {
 public:
  /// Keeps a reference to the scene (which must outlive the oracle). Not real-time.
  explicit SceneOracle(geometry::Scene& scene);

  [[nodiscard]] std::size_t pair_count() const noexcept override { return scene_.pair_count(); }
  [[nodiscard]] Scalar d_low(std::size_t p) const noexcept override { return d_low_[p]; }
  [[nodiscard]] Scalar d_high(std::size_t p) const noexcept override { return d_high_[p]; }
  [[nodiscard]] const char* pair_name(std::size_t p) const noexcept override {
    return names_[p].c_str();
  }
  [[nodiscard]] bool query(const JointArray& q, std::span<Scalar> out_m) noexcept override;
  /// Forward kinematics once, then GJK (warm-started, threshold d_high) on the wanted pairs.
  [[nodiscard]] bool query_pairs(const JointArray& q, std::span<const bool> wanted,
                                 std::span<Scalar> out_m) noexcept override;
  void sweep_coefficients(std::size_t pair, JointArray& coef) const noexcept override {
    coef = coef_[pair];
  }

  [[nodiscard]] geometry::Scene& scene() noexcept { return scene_; }
  /// Re-reads the pair thresholds (call after changing them on the scene).
  void refresh_thresholds();

 private:
  geometry::Scene& scene_;
  geometry::ClearanceRequest request_{};  ///< all_depths (set by the constructor)
  geometry::ClearanceResult result_{};
  kinematics::LinkPoses poses_{};
  std::vector<std::string> names_;
  std::vector<JointArray> coef_;
  std::vector<Scalar> d_low_, d_high_;
};

}  // namespace vigil::watchdog

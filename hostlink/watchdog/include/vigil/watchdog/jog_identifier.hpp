// MANUAL-mode motion identification: fits the paper's eq. 1 (joint) and eq. 2 (Cartesian)
// models to a sliding window of state samples and extrapolates the jog.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"

namespace vigil::watchdog {

/// Which model explains the recent samples.
enum class JogModel : std::uint8_t {
  Unknown = 0,     ///< too few samples
  Standstill = 1,  ///< no significant travel over the window (vibration only)
  Joint = 2,       ///< eq. 1: q(t+1) = q(t) + s * delta_q, constant weights
  Cartesian = 3,   ///< eq. 2: p(t+1) = p(t) + s * delta_p, R(t) = R_r(theta(t)) R(0)
};
const char* to_string(JogModel m) noexcept;

/// One state sample as the identifier sees it (measured joints and tool pose).
struct JogSample {
  std::int64_t time_ns = 0;        ///< controller time of the sample
  JointArray q_rad{};              ///< measured joints (arm J1..J6, table)
  Vec3 tool_p_m = Vec3::Zero();    ///< tool centre point, world
  Quat tool_R = Quat::Identity();  ///< tool orientation, world
};

/// Fit settings. Both models' residuals are expressed in one "TCP metric" (metres): tool
/// translation in m, tool rotation in rad x rotation_length_m, table rotation in rad x
/// table_length_m; joint residuals are mapped into it through the tool Jacobian.
struct JogFitConfig {
  std::size_t dof = 7;              ///< joints used: arm (6) + table
  std::size_t window = 12;          ///< samples in the full window (<= kMaxFitWindow)
  std::size_t min_samples = 5;      ///< fewer: JogModel::Unknown
  Scalar rotation_length_m = 0.10;  ///< 1 rad of tool rotation weighs as this many metres
  Scalar table_length_m = 0.30;     ///< 1 rad of table rotation weighs as this (part radius)
  Scalar joint_floor_m_per_rad =
      0.01;                 ///< metric floor per joint (keeps it definite at singularities)
  Scalar huber_m = 0.4e-3;  ///< Huber threshold on one sample's residual, m
  int irls_iterations = 4;  ///< reweighting passes (bounded)
  Scalar standstill_travel_m = 1.5e-3;  ///< fitted travel over the window below this ...
  Scalar standstill_speed_m_s = 5e-3;   ///< ... and speed below this: standstill
  Scalar change_ratio = 0.5;            ///< half window wins when its loss < ratio x full loss
  Scalar cartesian_bias = 1.15;         ///< Cartesian wins when loss_cart < bias x loss_joint
  std::size_t speed_window = 6;         ///< newest samples used for speed and acceleration
};

/// The controller's jog speed limits (at pendant 100 %): the prediction never extrapolates an
/// acceleration beyond them.
struct JogLimits {
  JointArray joint_speed_rad_s{};    ///< joint jog speed per joint (0: unlimited)
  Scalar tcp_speed_m_s = 0.25;       ///< tool-centre-point speed cap (ISO 10218-1)
  Scalar angular_speed_rad_s = 0.5;  ///< Cartesian rotation jog speed
  Scalar margin = 1.1;               ///< caps are multiplied by this
};

/// The identified motion. The path coordinate sigma is arc length in the TCP metric (m),
/// sigma = 0 at the newest sample, increasing in the direction of motion.
struct JogEstimate {
  JogModel model = JogModel::Unknown;
  std::size_t samples = 0;   ///< samples used by the chosen window
  std::int64_t time_ns = 0;  ///< newest sample time
  Scalar loss_joint_m = std::numeric_limits<Scalar>::infinity();  ///< robust RMS residual, m
  Scalar loss_cart_m = std::numeric_limits<Scalar>::infinity();   ///< robust RMS residual, m
  Scalar travel_m = 0.0;    ///< fitted travel over the window (sigma span)
  Scalar speed_m_s = 0.0;   ///< d sigma / dt at the newest sample
  Scalar accel_m_s2 = 0.0;  ///< d2 sigma / dt2 (quadratic fit over the window)
  // Joint model: q(sigma) = q_now + dq_dsigma * sigma.
  JointArray q_now_rad{};
  JointArray dq_dsigma{};  ///< rad per metre of sigma
  // Cartesian model: p(sigma) = p_now + dp_dsigma * sigma, R(sigma) = R_axis(w * sigma) R_now.
  Vec3 p_now_m = Vec3::Zero();
  Vec3 dp_dsigma = Vec3::Zero();  ///< unit-less (m per m)
  Quat R_now = Quat::Identity();
  Vec3 axis = Vec3::UnitZ();   ///< fixed rotation axis, world
  Scalar dtheta_dsigma = 0.0;  ///< rad per metre of sigma, about `axis`
  Scalar table_rad = 0.0;      ///< table joint, constant in the Cartesian model
};

/// Travel along sigma after h seconds from speed v and acceleration a: speeds up to v_cap
/// (never above), a negative a brakes to a stop (never reverses). m.
[[nodiscard]] Scalar jog_travel(Scalar v_m_s, Scalar a_m_s2, Scalar v_cap_m_s, Scalar h_s) noexcept;
/// Largest sigma speed (m/s of the TCP metric) the identified jog can reach under `limits`.
[[nodiscard]] Scalar jog_speed_cap(const JogEstimate& e, const JogLimits& limits) noexcept;
/// Joint-model configuration at path coordinate sigma (m). Table included.
[[nodiscard]] JointArray jog_joints_at(const JogEstimate& e, Scalar sigma_m) noexcept;
/// Cartesian-model tool pose at path coordinate sigma (m).
[[nodiscard]] Iso3 jog_tool_at(const JogEstimate& e, Scalar sigma_m) noexcept;

/// Sliding-window identifier. Fixed memory, noexcept, bounded work (two window sizes x two
/// models x irls_iterations small eigen-problems).
class JogIdentifier {
 public:
  using Jacobian = Eigen::Matrix<Scalar, 6, 6>;

  explicit JogIdentifier(const JogFitConfig& config = {}) noexcept;

  void reset() noexcept {
    count_ = 0;
    head_ = 0;
  }
  /// Appends a sample (the oldest falls out when the window is full). Samples must come in
  /// increasing time; an older or equal time resets the window.
  void push(const JogSample& sample) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] const JogFitConfig& config() const noexcept { return config_; }

  /// Fits both models and picks the lower robust residual. J_tool: 6x6 tool Jacobian (rows
  /// v_world, omega_world) at the newest sample; it maps joint-space residuals to TCP metres.
  [[nodiscard]] JogEstimate identify(const Jacobian& J_tool) const noexcept;

 private:
  void fit(std::size_t n, const Jacobian& J_tool, JogEstimate& out) const noexcept;
  [[nodiscard]] const JogSample& at(std::size_t i) const noexcept;  ///< 0 = oldest in window

  JogFitConfig config_;
  std::array<JogSample, kMaxFitWindow> ring_{};
  std::size_t head_ = 0;  ///< next write position
  std::size_t count_ = 0;
};

}  // namespace vigil::watchdog

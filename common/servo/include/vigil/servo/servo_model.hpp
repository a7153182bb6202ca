// The model of the robot's servo: the measured joints follow the position command
// (deterministic). vigil-controller's plant and vigil-check program's replay of the controller.
#pragma once

#include "vigil/core/types.hpp"
#include "vigil/firmware/types.hpp"

namespace vigil::servo {

/// bandwidth_hz = 0: q_meas(k+1) = q_cmd(k) exactly (one cycle of lag).
/// bandwidth_hz > 0: per joint, a critically damped second-order servo
///   q'' = w^2 (q_cmd - q) - 2 w q',  w = 2 pi bandwidth_hz,
/// integrated exactly over each cycle with the command held (zero-order hold).
class ServoModel {
 public:
  ServoModel(std::size_t dof, double cycle_s, double bandwidth_hz, const JointArray& q0) noexcept;
  /// Measured state for the coming step.
  [[nodiscard]] const firmware::PlantFeedback& feedback() const noexcept { return fb_; }
  /// Advances one cycle under the command of the step just run.
  void advance(const JointArray& q_cmd) noexcept;

 private:
  std::size_t dof_;
  double dt_;
  double w_;
  firmware::PlantFeedback fb_{};
  // Exact discretisation of the critically damped servo (error e = q - q_cmd).
  double a11_ = 0, a12_ = 0, a21_ = 0, a22_ = 0;
};

}  // namespace vigil::servo

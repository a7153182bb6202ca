// The robot's servo (one-cycle lag or exact critically damped second order).
#include "vigil/servo/servo_model.hpp"

#include <cmath>

namespace vigil::servo {

ServoModel::ServoModel(std::size_t dof, double cycle_s, double bandwidth_hz,
                       const JointArray& q0) noexcept
    : dof_(dof > kMaxJoints ? kMaxJoints : dof), dt_(cycle_s), w_(2.0 * kPi * bandwidth_hz) {
  fb_.q_rad = q0;
  if (w_ > 0.0) {
    const double e = std::exp(-w_ * dt_);
    a11_ = (1.0 + w_ * dt_) * e;
    a12_ = dt_ * e;
    a21_ = -w_ * w_ * dt_ * e;
    a22_ = (1.0 - w_ * dt_) * e;
  }
}

void ServoModel::advance(const JointArray& q_cmd) noexcept {
  for (std::size_t j = 0; j < dof_; ++j) {
    if (w_ <= 0.0) {
      fb_.qd_rad_s[j] = (q_cmd[j] - fb_.q_rad[j]) / dt_;
      fb_.q_rad[j] = q_cmd[j];
    } else {
      const double err = fb_.q_rad[j] - q_cmd[j];
      const double v = fb_.qd_rad_s[j];
      fb_.q_rad[j] = q_cmd[j] + a11_ * err + a12_ * v;
      fb_.qd_rad_s[j] = a21_ * err + a22_ * v;
    }
  }
}

}  // namespace vigil::servo

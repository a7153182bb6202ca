// Scalar and fixed-size Eigen types used across Vigil (coal habit: one scalar alias).
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vigil/core/limits.hpp"

namespace vigil {

using Scalar = double;
using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
using Quat = Eigen::Quaternion<Scalar>;
/// Rigid transform; names follow T_<to>_<from>: p_world = T_world_link * p_link.
using Iso3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

/// Joint values of the whole mechanism, radians (or metres for prismatic).
/// Index order is the cell's joint order: arm J1..J6, then the rotary table.
using JointArray = std::array<Scalar, kMaxJoints>;
/// Joint values of the 6-axis arm, radians.
using ArmJoints = std::array<Scalar, kArmJoints>;

inline constexpr Scalar kPi = 3.14159265358979323846;
constexpr Scalar deg2rad(Scalar d) noexcept { return d * kPi / 180.0; }
constexpr Scalar rad2deg(Scalar r) noexcept { return r * 180.0 / kPi; }

}  // namespace vigil

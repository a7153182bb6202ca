// Closed-form kinematics of the 6R spherical-wrist arm (Viper s650 class), plus tool.
#pragma once

#include <cstdint>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"

namespace vigil::kinematics {

/// Classic DH parameters, metres (docs/reference-data.md). Joint offsets map joint values to DH
/// theta: theta_i = q_i + theta_offset_i. Link i: T = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) with
/// the fixed Viper twists alpha = (-90, 0, -90, -90, +90, 0) deg. The default offsets (0, 0, 180,
/// 180, 0, 0) deg reproduce ViSP's Viper650 joint convention: at q = 0 the upper arm points
/// along base +x, the forearm straight up and the flange frame is parallel to the base frame
/// (docs/cell.md).
struct DhParams {
  Scalar a1 = 0.075, a2 = 0.270, a3 = 0.090;
  Scalar d1 = 0.335, d4 = 0.295, d6 = 0.080;
  std::array<Scalar, kArmJoints> theta_offset{0.0, 0.0, kPi, kPi, 0.0, 0.0};
};

/// DH twist angles of the Viper-class chain, rad (not configurable: the closed-form IK
/// depends on them).
inline constexpr std::array<Scalar, kArmJoints> kDhAlpha{-kPi / 2, 0.0,     -kPi / 2,
                                                         -kPi / 2, kPi / 2, 0.0};

enum class IkStatus : std::uint8_t {
  Ok,           ///< at least one solution within joint limits
  Unreachable,  ///< target outside the workspace (no real solution)
  Singular,     ///< wrist or shoulder singular: solutions returned, one free angle fixed
  OutOfLimits,  ///< real solutions exist but none within the joint limits
};
const char* to_string(IkStatus s) noexcept;

/// Solutions of solve(). One joint vector per geometric branch (shoulder x elbow x wrist);
/// where a 2*pi-shifted copy of a joint value is also within limits (J4 +-190, J6 +-360 deg),
/// the copy with the smallest |q| is reported (solve_nearest picks the copy nearest the seed).
struct IkSolutions {
  IkStatus status = IkStatus::Unreachable;
  FixedVector<ArmJoints, kMaxIkSolutions> q;  ///< only solutions within joint limits
};

/// Tolerances and bounds of the IK (defaults used by solve / solve_nearest).
inline constexpr int kIkMaxNewtonSteps = 5;
inline constexpr Scalar kIkWristSingularSin = 1e-7;   ///< |sin q5| below: wrist singular
inline constexpr Scalar kIkShoulderSingularM = 1e-7;  ///< wrist centre this close to J1 axis
inline constexpr Scalar kIkAcceptPositionM = 1e-9;    ///< residual accepted after refinement
inline constexpr Scalar kIkAcceptRotationRad = 1e-9;

/// The arm mounted in the world, with its tool. All methods are noexcept and heap-free.
class ArmKinematics {
 public:
  DhParams dh;
  Iso3 T_world_base = Iso3::Identity();   ///< arm base frame (DH frame 0) in world
  Iso3 T_flange_tool = Iso3::Identity();  ///< tool centre point in the flange frame
  /// Joint limits, rad; defaults are the Viper s650 software limits (docs/reference-data.md).
  ArmJoints q_min{deg2rad(-170), deg2rad(-190), deg2rad(-29),
                  deg2rad(-190), deg2rad(-120), deg2rad(-360)};
  ArmJoints q_max{deg2rad(170), deg2rad(45),  deg2rad(256),
                  deg2rad(190), deg2rad(120), deg2rad(360)};
  /// Joint speed limits, rad/s; defaults are the Viper s650 datasheet values
  /// (docs/reference-data.md, unverified).
  ArmJoints qd_max{deg2rad(328), deg2rad(300), deg2rad(375),
                   deg2rad(375), deg2rad(375), deg2rad(600)};

  /// Pose of the flange (DH frame 6) in world.
  [[nodiscard]] Iso3 flange_pose(const ArmJoints& q) const noexcept;
  /// Pose of the tool centre point in world.
  [[nodiscard]] Iso3 tool_pose(const ArmJoints& q) const noexcept;
  /// DH frame i (0..6) in world.
  [[nodiscard]] Iso3 frame(const ArmJoints& q, int i) const noexcept;
  /// 6x6 geometric Jacobian of the tool point (rows: v_world, omega_world).
  [[nodiscard]] Eigen::Matrix<Scalar, 6, 6> jacobian(const ArmJoints& q) const noexcept;
  /// All solutions (up to 8) for a world tool pose, each refined by bounded Newton steps.
  [[nodiscard]] IkSolutions solve(const Iso3& T_world_tool) const noexcept;
  /// Solution closest to seed (joint-space distance, wrist angle continuity). False when none.
  [[nodiscard]] bool solve_nearest(const Iso3& T_world_tool, const ArmJoints& seed, ArmJoints& out,
                                   IkStatus* status = nullptr) const noexcept;
  [[nodiscard]] bool within_limits(const ArmJoints& q) const noexcept;

  /// Position (m) and rotation (rad) error between two poses.
  static void pose_error(const Iso3& a, const Iso3& b, Scalar& pos_m, Scalar& rot_rad) noexcept;
  /// Yoshikawa manipulability sqrt(det(J J^T)) of the tool Jacobian (0 at singularities).
  [[nodiscard]] Scalar manipulability(const ArmJoints& q) const noexcept;
  /// Flange pose in the arm base frame (DH frame 6 in frame 0).
  [[nodiscard]] Iso3 base_flange(const ArmJoints& q) const noexcept;
};

}  // namespace vigil::kinematics

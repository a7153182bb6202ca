// Closed-form kinematics of the 6R spherical-wrist arm (Viper s650 class), plus tool.
#pragma once

#include <cstdint>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"

namespace vigil::kinematics {

/// Classic DH parameters, metres (facts.md). Joint offsets map joint values to DH theta:
/// theta_i = q_i + theta_offset_i.
struct DhParams {
  Scalar a1 = 0.075, a2 = 0.270, a3 = 0.090;
  Scalar d1 = 0.335, d4 = 0.295, d6 = 0.080;
  std::array<Scalar, kArmJoints> theta_offset{};
};

enum class IkStatus : std::uint8_t {
  Ok,            ///< at least one solution within joint limits
  Unreachable,   ///< target outside the workspace (no real solution)
  Singular,      ///< wrist or shoulder singular: solutions returned, one free angle fixed
  OutOfLimits,   ///< real solutions exist but none within the joint limits
};
const char* to_string(IkStatus s) noexcept;

struct IkSolutions {
  IkStatus status = IkStatus::Unreachable;
  FixedVector<ArmJoints, kMaxIkSolutions> q;  ///< only solutions within joint limits
};

/// The arm mounted in the world, with its tool. All methods are noexcept and heap-free.
class ArmKinematics {
 public:
  DhParams dh;
  Iso3 T_world_base = Iso3::Identity();    ///< arm base frame (DH frame 0) in world
  Iso3 T_flange_tool = Iso3::Identity();   ///< tool centre point in the flange frame
  ArmJoints q_min{}, q_max{};              ///< joint limits, rad
  ArmJoints qd_max{};                      ///< joint speed limits, rad/s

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
  [[nodiscard]] bool solve_nearest(const Iso3& T_world_tool, const ArmJoints& seed,
                                   ArmJoints& out, IkStatus* status = nullptr) const noexcept;
  [[nodiscard]] bool within_limits(const ArmJoints& q) const noexcept;
};

}  // namespace vigil::kinematics

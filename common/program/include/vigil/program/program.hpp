// V+-like motion program (docs/formats/program.md) parsed at init into firmware::MoveSpec.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/firmware/config.hpp"
#include "vigil/firmware/types.hpp"
#include "vigil/kinematics/arm.hpp"

namespace vigil::program {

enum class ProgramError : std::uint8_t {
  FileNotFound,
  Syntax,       ///< unknown instruction, bad argument list, malformed number
  OutOfRange,   ///< SPEED/ACCEL/DELAY value or a joint outside its limits
  Unreachable,  ///< Cartesian target that the arm cannot reach
  Structure,    ///< .PROGRAM/.END misuse, MOVES to a joint target, too many instructions
};
const char* to_string(ProgramError e) noexcept;

/// What the parser needs to know about the cell.
struct ProgramContext {
  const kinematics::ArmKinematics* arm = nullptr;  ///< base frame and IK; null: no IK check
  std::size_t dof = 7;
  int table_q_index = 6;  ///< -1: no table
  JointArray q_min_rad{}, q_max_rad{};
  JointArray initial_q_rad{};                        ///< table value before the first table move
  std::size_t max_instructions = kMaxProgramLength;  ///< the firmware's program capacity
};

/// The context the controller itself checks a program in: its arm, joint limits and start
/// pose (vigil-controller and vigil-check program call this, so both judge a program alike).
[[nodiscard]] inline ProgramContext program_context(
    const firmware::ControllerConfig& cfg) noexcept {
  ProgramContext ctx;
  ctx.arm = &cfg.arm;
  ctx.dof = cfg.dof;
  ctx.table_q_index = cfg.table_q_index;
  ctx.q_min_rad = cfg.q_min_rad;
  ctx.q_max_rad = cfg.q_max_rad;
  ctx.initial_q_rad = cfg.initial_q_rad;
  ctx.max_instructions = kMaxProgramLength;
  return ctx;
}

struct Program {
  std::string name;                       ///< from .PROGRAM name(), else the file stem
  std::vector<firmware::MoveSpec> moves;  ///< id = source line
};

Result<Program, Error<ProgramError>> parse_program(const std::filesystem::path& file,
                                                   const ProgramContext& ctx);
Result<Program, Error<ProgramError>> parse_program_text(const std::string& text,
                                                        const std::string& origin,
                                                        const ProgramContext& ctx);

/// V+ TRANS(x, y, z, yaw, pitch, roll): mm and degrees, orientation Rz(yaw) Ry(pitch) Rz(roll)
/// (Euler ZYZ, as V+), in the robot base frame.
Iso3 trans_to_pose(Scalar x_mm, Scalar y_mm, Scalar z_mm, Scalar yaw_deg, Scalar pitch_deg,
                   Scalar roll_deg) noexcept;

}  // namespace vigil::program

// The planned scan as a V+-like program for the controller emulator (docs/formats/program.md).
#pragma once

#include <string>
#include <vector>

#include "vigil/core/types.hpp"

namespace vigil::planner {

struct ProgramOptions {
  std::string name = "scan";
  std::size_t arm_joints = kArmJoints;
  int table_index = 6;
  Scalar dt_s = 0.2;            ///< planned time per scan step
  JointArray qd_max_rad_s{};    ///< joint speed limits at SPEED 100 (table included)
  Scalar min_speed_pct = 1.0;
  Scalar transit_speed_pct = 20.0;  ///< SPEED of the approach and return moves
  std::vector<std::string> comments;  ///< written as "; ..." lines after .PROGRAM
};

/// .PROGRAM name() / SPEED s / MOVE #PPOINT(j1..j6, table) in degrees / .END.
/// `approach` moves run first at transit speed (e.g. home -> table angle -> scan start),
/// then one MOVE per scan step with the SPEED that makes its slowest joint take dt at
/// cruise (clamped to [min_speed_pct, 100]), then `retreat`.
[[nodiscard]] std::string make_program(const std::vector<JointArray>& approach,
                                       const std::vector<JointArray>& scan,
                                       const std::vector<JointArray>& retreat,
                                       const ProgramOptions& options);

/// SPEED (%) for a joint move from a to b lasting dt at cruise speed.
[[nodiscard]] Scalar speed_for_step(const JointArray& a, const JointArray& b,
                                    const ProgramOptions& options) noexcept;

}  // namespace vigil::planner

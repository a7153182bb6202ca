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
  JointArray qdd_max_rad_s2{};  ///< joint accel limits at ACCEL 100 (all 0: unknown)
  Scalar accel_pct = 100.0;     ///< ACCEL of the scan moves
  Scalar min_speed_pct = 1.0;
  Scalar transit_speed_pct = 20.0;    ///< SPEED of the approach and return moves
  std::vector<std::string> comments;  ///< written as "; ..." lines after .PROGRAM
};

/// .PROGRAM name() / ACCEL a / SPEED s / MOVE #PPOINT(j1..j6, table) in degrees / .END.
/// `approach` moves run first at transit speed (e.g. home -> table angle -> scan start; it
/// must end at scan[0], which is then not repeated), then one MOVE per further scan step with
/// the SPEED of speed_for_step(), then `retreat`.
/// The emulator's moves run rest to rest (no blending), so a step lasts at least its
/// acceleration and deceleration.
[[nodiscard]] std::string make_program(const std::vector<JointArray>& approach,
                                       const std::vector<JointArray>& scan,
                                       const std::vector<JointArray>& retreat,
                                       const ProgramOptions& options);

/// SPEED (%) for a rest-to-rest joint move from a to b lasting dt: with the acceleration
/// limits known, the trapezoid 1/v + v/a = dt on the synchronised path parameter (a from
/// qdd_max and accel_pct); SPEED 100 when even that is too slow; without them, the cruise
/// speed that takes dt. Clamped to [min_speed_pct, 100].
[[nodiscard]] Scalar speed_for_step(const JointArray& a, const JointArray& b,
                                    const ProgramOptions& options) noexcept;

}  // namespace vigil::planner

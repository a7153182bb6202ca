// Scan patterns around the part on the rotary table: probe (TCP) poses over discrete time,
// in the part frame (which turns with the table).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"

namespace vigil::planner {

enum class PatternKind : std::uint8_t {
  Grid,         ///< raster rows over the part's top face, probe looking down
  Cylindrical,  ///< rings around the part's axis at several heights, probe looking at the axis
  Spherical,    ///< rings of latitude on a sphere around the part's centre, looking at it
};
const char* to_string(PatternKind k) noexcept;
/// Parses "grid", "cylindrical", "spherical"; false when unknown.
[[nodiscard]] bool parse_pattern(const std::string& s, PatternKind& out) noexcept;

/// Cylindrical rings sit at passes evenly spaced heights: from ring_z_low to ring_z_high when
/// both are set, else at part_height * (k + 0.5) / passes.
/// The part frame has its origin at the centre of the part's base on the table top, z up
/// along the table axis. The probe's TCP z axis is its viewing direction (towards the part),
/// its x axis is rotated by tool_roll about z from the pattern's reference direction.
struct ScanParams {
  PatternKind kind = PatternKind::Cylindrical;
  Scalar part_radius_m = 0.05;  ///< cylindrical, spherical
  Scalar part_height_m = 0.10;  ///< all (grid: the top face's height)
  Scalar grid_size_x_m = 0.10;  ///< grid: extent of the raster
  Scalar grid_size_y_m = 0.10;
  int passes = 3;               ///< rings (cylindrical, spherical) or rows (grid)
  Scalar standoff_m = 0.10;     ///< TCP distance from the part's surface along the view
  Scalar speed_m_s = 0.05;      ///< probe speed relative to the part
  Scalar dt_s = 0.2;            ///< time step of the map and the program
  Scalar ring_z_low_m = -1.0;   ///< cylindrical: height of the first ring (< 0: auto)
  Scalar ring_z_high_m = -1.0;  ///< cylindrical: height of the last ring (< 0: auto)
  Scalar elevation_min_rad = deg2rad(10.0);  ///< spherical: lowest ring
  Scalar elevation_max_rad = deg2rad(50.0);  ///< spherical: highest ring
  Scalar tool_roll_rad = 0.0;
};

enum class ScanError : std::uint8_t { InvalidParameter, TooManySteps };
const char* to_string(ScanError e) noexcept;

struct ScanPath {
  std::vector<Iso3> T_part_tool;  ///< one pose per time step
  std::vector<int> pass;          ///< pass index of each step (-1 on transitions between passes)
  Scalar dt_s = 0.0;
  [[nodiscard]] std::size_t size() const noexcept { return T_part_tool.size(); }
};

/// Poses at constant spacing speed * dt along each pass and transition (no step longer).
/// Errors name the offending parameter.
[[nodiscard]] Result<ScanPath, Error<ScanError>> make_scan(const ScanParams& p,
                                                           std::size_t max_steps = 20000);

}  // namespace vigil::planner

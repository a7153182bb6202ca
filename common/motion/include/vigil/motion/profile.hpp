// Online speed profile of a path parameter: accel/decel limited, always able to stop at the end.
#pragma once

#include <cstdint>
#include <limits>

#include "vigil/core/types.hpp"

namespace vigil::motion {

/// Position and speed along a path. For AUTO moves s runs 0..1 (1/s for sd); the jog uses
/// the same profile with s in metres or radians.
struct PathState {
  Scalar s = 0.0;   ///< path parameter
  Scalar sd = 0.0;  ///< ds/dt, >= 0
};

/// No end point: the profile never brakes for the end (jog without a limit ahead).
inline constexpr Scalar kNoEnd = std::numeric_limits<Scalar>::infinity();

/// Largest speed that, applied in the coming cycle, still lets the profile stop exactly
/// `remaining` ahead when it then slows by decel*dt per cycle (semi-implicit Euler:
/// s += sd_new * dt). Closed form; kNoEnd gives +inf. remaining <= 0 gives 0.
[[nodiscard]] Scalar brake_speed(Scalar remaining, Scalar decel, Scalar dt) noexcept;

/// Distance and cycles the profile needs to stop from speed sd at decel (same discrete rule:
/// speeds sd - k*decel*dt, k = 1, 2, ... while positive).
struct StopEstimate {
  Scalar distance = 0.0;  ///< path units
  Scalar time_s = 0.0;
  std::uint32_t cycles = 0;
};
[[nodiscard]] StopEstimate stop_estimate(Scalar sd, Scalar decel, Scalar dt) noexcept;

/// One cycle of the profile towards v_target, with the end at s_end:
///   sd_new = max(sd - decel*dt, min(v_target, sd + accel*dt, brake_speed(s_end - s)))
///   s_new  = min(s + sd_new * dt, s_end)
/// The speed never falls by more than decel*dt per cycle, never rises by more than accel*dt,
/// and the state lands exactly on s_end with sd = 0. Returns true when s_end was reached
/// (then state.s == s_end and state.sd == 0). Non-finite or negative inputs are treated as 0.
[[nodiscard]] bool profile_step(PathState& state, Scalar v_target, Scalar accel, Scalar decel,
                                Scalar dt, Scalar s_end = 1.0) noexcept;

}  // namespace vigil::motion

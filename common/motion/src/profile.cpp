// Online speed profile (see profile.hpp for the discrete rule).
#include "vigil/motion/profile.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::motion {

namespace {
Scalar finite_or_zero(Scalar v) noexcept { return std::isfinite(v) && v > 0.0 ? v : 0.0; }
}  // namespace

Scalar brake_speed(Scalar remaining, Scalar decel, Scalar dt) noexcept {
  if (std::isinf(remaining) && remaining > 0.0) return kNoEnd;
  if (!(remaining > 0.0) || !(decel > 0.0) || !(dt > 0.0)) return 0.0;
  // Speeds v, v - d, v - 2d, ... (d = decel*dt) while positive cover
  //   D(v) = dt * [(n+1) f + d n (n+1) / 2],  v = n d + f, 0 <= f < d.
  // Solve D(v) = remaining for v (monotone, piecewise quadratic).
  const Scalar d = decel * dt;
  const Scalar r = remaining / dt;  // distance in "speed * cycles"
  const Scalar x = r / d;
  Scalar n = std::floor((-1.0 + std::sqrt(1.0 + 8.0 * x)) * 0.5);
  if (!std::isfinite(n) || n < 0.0) n = 0.0;
  // Bounded correction of the floating-point estimate: n (n+1)/2 <= x < (n+1)(n+2)/2.
  for (int i = 0; i < 3 && n > 0.0 && n * (n + 1.0) * 0.5 > x; ++i) n -= 1.0;
  for (int i = 0; i < 3 && (n + 1.0) * (n + 2.0) * 0.5 <= x; ++i) n += 1.0;
  Scalar f = (r - d * n * (n + 1.0) * 0.5) / (n + 1.0);
  f = std::clamp(f, 0.0, d);
  return n * d + f;
}

StopEstimate stop_estimate(Scalar sd, Scalar decel, Scalar dt) noexcept {
  StopEstimate e;
  sd = finite_or_zero(sd);
  if (sd <= 0.0 || !(decel > 0.0) || !(dt > 0.0)) return e;
  const Scalar d = decel * dt;
  // Speeds sd - k d for k = 1..m while positive, then 0.
  const Scalar m = std::ceil(sd / d) - 1.0;  // number of positive speeds after this one
  const Scalar mm = std::max(m, 0.0);
  e.distance = dt * (mm * sd - d * mm * (mm + 1.0) * 0.5);
  e.cycles = static_cast<std::uint32_t>(std::min(mm + 1.0, 4.0e9));
  e.time_s = static_cast<Scalar>(e.cycles) * dt;
  return e;
}

bool profile_step(PathState& state, Scalar v_target, Scalar accel, Scalar decel, Scalar dt,
                  Scalar s_end) noexcept {
  const Scalar sd = finite_or_zero(state.sd);
  v_target = finite_or_zero(v_target);
  accel = finite_or_zero(accel);
  decel = finite_or_zero(decel);
  if (!(dt > 0.0) || !std::isfinite(dt)) return false;
  const Scalar remaining = s_end - state.s;
  if (!(remaining > 0.0)) {
    state.s = std::isfinite(s_end) ? s_end : state.s;
    state.sd = 0.0;
    return true;
  }
  const Scalar v_brake = brake_speed(remaining, decel, dt);
  Scalar v = std::min({v_target, sd + accel * dt, v_brake});
  v = std::max(v, sd - decel * dt);
  v = std::max(v, 0.0);
  const Scalar s_new = state.s + v * dt;
  // Landing: the last positive speed of the brake sequence is <= decel*dt, so stopping
  // here is within the decel limit. A tiny residue (rounding) is closed the same way.
  const Scalar tol = 1e-12 * std::max(1.0, std::fabs(s_end));
  if (s_new >= s_end - tol && v <= decel * dt * (1.0 + 1e-9) + 1e-15) {
    state.s = s_end;
    state.sd = 0.0;
    return true;
  }
  if (s_new >= s_end) {  // only reachable through an inconsistent state (e.g. decel lowered)
    state.s = s_end;
    state.sd = 0.0;
    return true;
  }
  state.s = s_new;
  state.sd = v;
  return false;
}

}  // namespace vigil::motion

// Horizon formula (docs/watchdog.md, "Horizon").
#include "vigil/watchdog/horizon.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

Horizon compute_horizon(const HorizonConfig& c, const LinkTiming& link, Scalar braking_s) noexcept {
  std::int64_t rtt = link.rtt_last_ns >= 0 ? std::max(link.rtt_last_ns, link.rtt_p99_ns) : c.default_rtt_ns;
  rtt = std::clamp<std::int64_t>(rtt, 0, 10'000'000'000);
  const std::int64_t age = std::clamp<std::int64_t>(link.state_age_ns, 0, 10'000'000'000);
  const std::int64_t period = std::clamp<std::int64_t>(
      std::max(c.watchdog_period_ns, link.state_interval_ns), 0, 10'000'000'000);
  const std::int64_t cycle = std::max<std::int64_t>(c.controller_cycle_ns, 0);
  Horizon h;
  const std::int64_t periods = period * (1 + std::clamp(c.retry_periods, 0, 10));
  h.reaction_s = static_cast<Scalar>(rtt + age + periods + cycle) * 1e-9 + std::max(c.margin_s, 0.0);
  const Scalar brake = std::isfinite(braking_s) ? std::clamp(braking_s, 0.0, 60.0) : 60.0;
  h.stop_s = h.reaction_s + brake;
  h.warn_s = h.stop_s + std::max(c.warn_lookahead_s, 0.0);
  return h;
}

}  // namespace vigil::watchdog

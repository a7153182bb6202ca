// Horizon formula (docs/watchdog.md, "Horizon").
#include "vigil/watchdog/horizon.hpp"

#include <algorithm>
#include <cmath>

#include "vigil/watchdog/link_health.hpp"

namespace vigil::watchdog {

Horizon compute_horizon(const HorizonConfig& c, const LinkTiming& link, Scalar braking_s) noexcept {
  std::int64_t rtt =
      link.rtt_last_ns >= 0 ? std::max(link.rtt_last_ns, link.rtt_tail_ns) : c.default_rtt_ns;
  rtt = std::clamp<std::int64_t>(rtt, 0, 10'000'000'000);
  const std::int64_t age = std::clamp<std::int64_t>(link.state_age_ns, 0, 10'000'000'000);
  const std::int64_t period = std::clamp<std::int64_t>(
      std::max(c.watchdog_period_ns, link.state_interval_ns), 0, 10'000'000'000);
  const std::int64_t cycle = std::max<std::int64_t>(c.controller_cycle_ns, 0);
  Horizon h;
  const int cap = std::clamp(c.max_retry_periods, 0, kMaxRetryPeriods);
  const int needed =
      std::max(std::clamp(c.retry_periods, 0, kMaxRetryPeriods), std::max(link.burst_packets, 0));
  h.capped = needed > cap;
  h.retry_periods = std::min(needed, cap);
  const std::int64_t periods = period * (1 + h.retry_periods);
  h.reaction_s =
      static_cast<Scalar>(rtt + age + periods + cycle) * 1e-9 + std::max(c.margin_s, 0.0);
  const Scalar brake = std::isfinite(braking_s) ? std::clamp(braking_s, 0.0, 60.0) : 60.0;
  h.stop_s = h.reaction_s + brake;
  h.warn_s = h.stop_s + std::max(c.warn_lookahead_s, 0.0);
  return h;
}

}  // namespace vigil::watchdog

// The prediction horizon: everything it takes to stop, plus a margin (docs/watchdog.md).
#pragma once

#include <cstdint>

#include "vigil/core/types.hpp"

namespace vigil::watchdog {

struct HorizonConfig {
  std::int64_t default_rtt_ns = 50'000'000;      ///< used until the link has measured a round trip
  std::int64_t watchdog_period_ns = 32'000'000;  ///< nominal interval between state samples
  std::int64_t controller_cycle_ns = 16'000'000;
  Scalar margin_s = 0.030;        ///< extra reaction time (scheduling jitter)
  Scalar warn_lookahead_s = 0.5;  ///< warnings look this much further than the stop
  int retry_periods = 1;          ///< extra periods for a lost request to be re-sent (floor)
  int max_retry_periods = 10;     ///< cap of the measured burst (beyond: fail safe)
  std::int64_t burst_window_ns = 10'000'000'000;  ///< a measured burst counts in full this long
  std::int64_t burst_decay_ns = 1'000'000'000;    ///< then one period less per this much
};

/// Measured link figures for one sample (from link::LinkStats and the LinkHealth estimate).
struct LinkTiming {
  std::int64_t rtt_last_ns = -1;       ///< -1: not measured yet
  std::int64_t rtt_tail_ns = 0;        ///< p99 of the newest round trips (LinkHealth window)
  std::int64_t state_interval_ns = 0;  ///< gap to the previous accepted sample
  std::int64_t state_age_ns = 0;       ///< PC time the sample waited before reaching us
  int burst_packets = 0;               ///< longest loss run held (LinkHealthEstimate::burst)
};

struct Horizon {
  Scalar reaction_s = 0.0;  ///< latency (both ways) + watchdog period + one cycle + margin
  Scalar stop_s = 0.0;      ///< reaction + braking time at the current speed
  Scalar warn_s = 0.0;      ///< stop + warning look-ahead
  int retry_periods = 0;  ///< periods allowed for lost packets: max(floor, burst), at most the cap
  bool capped = false;    ///< the burst needed more periods than max_retry_periods: fail safe
};

/// reaction = max(rtt_last, rtt_tail | default) + state_age + max(period, interval) x (1 +
///            retry) + cycle + margin, retry = min(max(retry_periods, burst_packets),
///            max_retry_periods); stop = reaction + braking_s; warn = stop + lookahead. The state
/// is already one one-way latency old when it arrives and the e-stop needs another one to reach
/// the controller: the round trip covers both. A link that lost n packets in a row lately may
/// lose the next n requests: the stop has to be asked n periods earlier. Never NaN, never negative.
[[nodiscard]] Horizon compute_horizon(const HorizonConfig& config, const LinkTiming& link,
                                      Scalar braking_s) noexcept;

}  // namespace vigil::watchdog

// Counters and round-trip figures of the PC side of the link, as the watchdog sees them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "vigil/core/limits.hpp"

namespace vigil::link {

/// Snapshot handed to the watchdog's Monitor with every state sample (plain values).
struct LinkStats {
  std::uint64_t states_received = 0;      ///< accepted (newer sequence) state samples
  std::uint64_t states_lost = 0;          ///< sequence gaps: samples never seen
  std::uint64_t states_duplicate = 0;     ///< same sequence again: dropped
  std::uint64_t states_stale = 0;         ///< older than the newest accepted: dropped
  std::uint64_t controller_restarts = 0;  ///< sequence restarted at 1 (new controller process)
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t requests_sent = 0;
  std::uint64_t acks_accepted = 0;
  std::uint64_t acks_rejected = 0;
  /// Requests (speed, e-stop, feedback) whose acknowledgement did not come back within two of the
  /// longest round trip + two heartbeat periods (1 s + two periods before the first round trip),
  /// and the current run of them (reset by one that did).
  std::uint64_t acks_missed = 0;
  std::uint64_t ack_miss_run = 0;
  std::uint64_t state_deadline_missed = 0;  ///< DDS requested-deadline-missed on the state
  std::int64_t rtt_last_ns = -1;            ///< newest round trip (-1: none measured yet)
  std::int64_t rtt_p50_ns = 0;
  std::int64_t rtt_p99_ns = 0;
  std::int64_t rtt_max_ns = 0;
  std::uint64_t rtt_count = 0;  ///< round trips measured so far
  /// PC time since the newest accepted state was delivered (0 for the sample being handed over).
  std::int64_t state_age_ns = 0;
  /// Gap between this state and the previous accepted one, PC time (0 for the first).
  std::int64_t state_interval_ns = 0;
};

}  // namespace vigil::link

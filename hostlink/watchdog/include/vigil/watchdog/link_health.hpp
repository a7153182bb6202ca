// The link's current loss bursts and round-trip tail, as the watchdog measures them for the
// adaptive horizon (docs/watchdog.md, "Horizon"). Virtual time: every call takes the PC time.
#pragma once

#include <array>
#include <cstdint>

#include "vigil/core/limits.hpp"

namespace vigil::watchdog {

struct LinkHealthConfig {
  std::int64_t window_ns = 10'000'000'000;  ///< a burst counts in full this long (1 s buckets)
  std::int64_t decay_ns = 1'000'000'000;    ///< then one packet less per decay_ns
};

/// What one accepted state sample tells about the link (from it and from link::LinkStats).
struct LinkSample {
  std::uint64_t states_lost = 0;         ///< cumulative sequence gaps (LinkStats::states_lost)
  std::uint32_t seq = 0;                 ///< the state's sequence number (+1 per published state)
  std::uint32_t echo_heartbeat_seq = 0;  ///< newest heartbeat the controller had (0: none yet)
  std::uint64_t ack_miss_run = 0;        ///< requests in a row without an acknowledgement in time
  std::uint64_t rtt_count = 0;           ///< round trips measured so far (LinkStats::rtt_count)
  std::int64_t rtt_last_ns = -1;         ///< the newest of them (-1: none)
};

/// The estimate the horizon uses. Bursts in packets (state periods) lost in a row.
struct LinkHealthEstimate {
  int rx_burst = 0;   ///< states: longest sequence gap held
  int tx_burst = 0;   ///< heartbeats: longest stall of the echoed heartbeat held, in states
  int ack_burst = 0;  ///< requests: longest run of missed acknowledgements held
  int burst = 0;      ///< max of the three
  std::int64_t rtt_tail_ns = -1;  ///< p99 of the newest kRttTailSamples round trips (-1: none)
};

/// Peak-hold with slow decay over 1 s buckets: a burst of n counts n for window_ns after the
/// bucket it fell in ends, then n - 1 for decay_ns, n - 2 ... Bounded, no heap, noexcept.
class LinkHealth {
 public:
  explicit LinkHealth(const LinkHealthConfig& config = {}) noexcept : config_(config) {}
  /// Feeds one accepted state sample at PC time now_ns (non-decreasing).
  void on_sample(const LinkSample& s, std::int64_t now_ns) noexcept;
  /// The estimate at now_ns (bursts decay with time even without samples).
  [[nodiscard]] LinkHealthEstimate estimate(std::int64_t now_ns) const noexcept;
  /// Largest burst (any kind) seen since the start.
  [[nodiscard]] int max_burst() const noexcept { return max_burst_; }
  void reset() noexcept { *this = LinkHealth(config_); }

 private:
  struct Bucket {
    std::int64_t index = -1;  ///< now_ns / 1 s; -1: empty
    int rx = 0, tx = 0, ack = 0;
  };
  void record(std::int64_t now_ns, int rx, int tx, int ack) noexcept;
  [[nodiscard]] int held(const Bucket& b, int value, std::int64_t now_ns) const noexcept;

  LinkHealthConfig config_;
  std::array<Bucket, kLinkHealthBuckets> buckets_{};
  std::array<std::int64_t, kRttTailSamples> rtts_{};
  std::size_t rtt_n_ = 0, rtt_next_ = 0;
  std::uint64_t rtt_count_seen_ = 0;
  std::int64_t rtt_tail_ns_ = -1;
  bool have_ = false;
  std::uint64_t states_lost_ = 0;
  std::uint32_t echo_seq_ = 0;
  std::uint32_t echo_since_seq_ = 0;  ///< sequence number of the first state showing echo_seq_
  int max_burst_ = 0;
};

}  // namespace vigil::watchdog

// Link-health estimator (link_health.hpp; the rule: docs/watchdog.md, "Horizon").
#include "vigil/watchdog/link_health.hpp"

#include <algorithm>

namespace vigil::watchdog {
namespace {

constexpr std::int64_t kBucketNs = 1'000'000'000;

int clamp_packets(std::int64_t n) noexcept {
  return static_cast<int>(std::clamp<std::int64_t>(n, 0, 1'000'000));
}

}  // namespace

void LinkHealth::record(std::int64_t now_ns, int rx, int tx, int ack) noexcept {
  const std::int64_t index = std::max<std::int64_t>(0, now_ns) / kBucketNs;
  Bucket& b = buckets_[static_cast<std::size_t>(index) % buckets_.size()];
  if (b.index != index) b = Bucket{index, 0, 0, 0};
  b.rx = std::max(b.rx, rx);
  b.tx = std::max(b.tx, tx);
  b.ack = std::max(b.ack, ack);
  max_burst_ = std::max({max_burst_, rx, tx, ack});
}

void LinkHealth::on_sample(const LinkSample& s, std::int64_t now_ns) noexcept {
  // States: the gap just before this one (a restart of the counters is no gap).
  const int rx = have_ && s.states_lost >= states_lost_
                     ? clamp_packets(static_cast<std::int64_t>(s.states_lost - states_lost_))
                     : 0;
  states_lost_ = s.states_lost;
  // Heartbeats: the echo normally advances with every published state; it stalls while
  // heartbeats are lost (or states, which the gap already counts). Counted in states, not in
  // controller time: a controller that did not publish (frozen) lost no heartbeat. A stall of
  // one state is also phase (two heartbeats in one controller cycle): the horizon's
  // retry_periods floor of 1 covers it.
  int tx = 0;
  if (s.echo_heartbeat_seq != 0) {
    const bool restarted = s.seq < echo_since_seq_;
    if (echo_seq_ == 0 || s.echo_heartbeat_seq != echo_seq_ || restarted) {
      if (echo_seq_ != 0 && !restarted)
        tx = clamp_packets(static_cast<std::int64_t>(s.seq - echo_since_seq_) - 1);
      echo_seq_ = s.echo_heartbeat_seq;
      echo_since_seq_ = s.seq;
    } else {
      tx = clamp_packets(static_cast<std::int64_t>(s.seq - echo_since_seq_));  // stall in progress
    }
  }
  const int ack =
      clamp_packets(static_cast<std::int64_t>(std::min<std::uint64_t>(s.ack_miss_run, 1'000'000)));
  have_ = true;
  record(now_ns, rx, tx, ack);
  // Round trips: one new value per echoed heartbeat; the tail is recomputed only then.
  if (s.rtt_count != rtt_count_seen_ && s.rtt_last_ns >= 0) {
    rtt_count_seen_ = s.rtt_count;
    rtts_[rtt_next_] = s.rtt_last_ns;
    rtt_next_ = (rtt_next_ + 1) % rtts_.size();
    rtt_n_ = std::min(rtt_n_ + 1, rtts_.size());
    std::array<std::int64_t, kRttTailSamples> tmp{};
    std::copy_n(rtts_.begin(), rtt_n_, tmp.begin());
    // p99 as the histogram takes it: the value at rank ceil(0.99 n) (1-based).
    const std::size_t rank = std::min(rtt_n_ - 1, (rtt_n_ * 99 + 99) / 100 - 1);
    std::nth_element(tmp.begin(), tmp.begin() + static_cast<std::ptrdiff_t>(rank),
                     tmp.begin() + static_cast<std::ptrdiff_t>(rtt_n_));
    rtt_tail_ns_ = tmp[rank];
  }
}

int LinkHealth::held(const Bucket& b, int value, std::int64_t now_ns) const noexcept {
  if (b.index < 0 || value <= 0) return 0;
  const std::int64_t bucket_end = (b.index + 1) * kBucketNs;
  const std::int64_t past = now_ns - bucket_end - std::max<std::int64_t>(config_.window_ns, 0);
  if (past <= 0) return value;
  const std::int64_t decay = std::max<std::int64_t>(config_.decay_ns, 1);
  return clamp_packets(value - (past + decay - 1) / decay);
}

LinkHealthEstimate LinkHealth::estimate(std::int64_t now_ns) const noexcept {
  LinkHealthEstimate e;
  const std::int64_t now_index = std::max<std::int64_t>(0, now_ns) / kBucketNs;
  for (const Bucket& b : buckets_) {
    if (b.index < 0 || b.index > now_index ||
        now_index - b.index >= static_cast<std::int64_t>(buckets_.size()))
      continue;
    e.rx_burst = std::max(e.rx_burst, held(b, b.rx, now_ns));
    e.tx_burst = std::max(e.tx_burst, held(b, b.tx, now_ns));
    e.ack_burst = std::max(e.ack_burst, held(b, b.ack, now_ns));
  }
  e.burst = std::max({e.rx_burst, e.tx_burst, e.ack_burst});
  e.rtt_tail_ns = rtt_tail_ns_;
  return e;
}

}  // namespace vigil::watchdog

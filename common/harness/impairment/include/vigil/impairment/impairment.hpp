// Link impairment (netem in the link layer): fixed delay, seeded jitter, loss with bursts,
// outage windows, duplication and reordering, through a fixed-memory delay queue per direction.
// Semantics in docs/link.md ("Link impairment"). noexcept and heap-free after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/random.hpp"
#include "vigil/core/result.hpp"

namespace vigil::wire {

/// tx: what this process sends; rx: what it receives.
enum class Direction : std::uint8_t { Tx = 0, Rx = 1 };
const char* to_string(Direction d) noexcept;

/// Settings of one direction at one moment.
struct ImpairmentSettings {
  double delay_ms = 0.0;   ///< fixed one-way delay added
  double jitter_ms = 0.0;  ///< plus a seeded uniform delay in [0, jitter_ms]; FIFO order is kept
  double loss = 0.0;       ///< long-run fraction of packets dropped, 0..1
  double burst = 1.0;      ///< mean loss-burst length in packets (1 = independent losses)
  double duplicate = 0.0;  ///< probability that a packet is delivered twice
  double reorder = 0.0;    ///< probability that a packet is held back by reorder_extra_ms
  double reorder_extra_ms = 40.0;  ///< extra delay of a reordered packet (later ones overtake it)
  [[nodiscard]] bool any() const noexcept {
    return delay_ms > 0 || jitter_ms > 0 || loss > 0 || duplicate > 0 || reorder > 0;
  }
};

/// Nothing crosses the link in [start, start + duration) (times from the link's start).
struct OutageWindow {
  std::int64_t start_ns = 0;
  std::int64_t duration_ns = 0;
};

/// From at_ns on (link time), the fields flagged in `set` take the values in `values`.
struct TimelineEntry {
  enum Field : std::uint16_t {
    kDelay = 1,
    kJitter = 2,
    kLoss = 4,
    kBurst = 8,
    kDuplicate = 16,
    kReorder = 32,
    kReorderExtra = 64,
  };
  std::int64_t at_ns = 0;
  std::uint8_t directions = 3;  ///< bit 0 tx, bit 1 rx
  std::uint16_t set = 0;
  ImpairmentSettings values{};
};

/// Everything one process's link does to its traffic, both directions.
struct ImpairmentPlan {
  std::array<ImpairmentSettings, 2> base{};  ///< [Tx], [Rx]
  std::array<FixedVector<OutageWindow, kMaxLinkOutages>, 2> outages{};
  FixedVector<TimelineEntry, kMaxLinkTimelineEntries> timeline{};  ///< sorted by at_ns
  std::uint64_t seed = 1;
  [[nodiscard]] bool active(Direction d) const noexcept;
};

enum class ImpairmentError : std::uint8_t { BadValue = 0, TooMany = 1, TimelineFile = 2 };
const char* to_string(ImpairmentError e) noexcept;

/// Applies one `--link-*` flag (name without the leading "--link-", e.g. "delay-ms") with its
/// value. A value may start with "tx:" or "rx:" to set one direction only.
[[nodiscard]] Status<Error<ImpairmentError>> apply_link_flag(ImpairmentPlan& plan,
                                                             const std::string& flag,
                                                             const std::string& value);
/// Reads a timeline file (docs/link.md): "TIME_S key=value ..." per line, '#' comments.
/// Errors name file:line and the key.
[[nodiscard]] Status<Error<ImpairmentError>> load_timeline(ImpairmentPlan& plan,
                                                           const std::string& file);
[[nodiscard]] Status<Error<ImpairmentError>> parse_timeline(ImpairmentPlan& plan,
                                                            const std::string& text,
                                                            const std::string& origin);
/// One line describing the plan, for logs.
std::string describe(const ImpairmentPlan& plan);

/// Counters of one direction.
struct ImpairmentStats {
  std::uint64_t offered = 0;
  std::uint64_t delivered = 0;
  std::uint64_t lost = 0;  ///< random loss (including bursts)
  std::uint64_t outage_dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t overflow = 0;  ///< queue full: dropped
};

/// The seedable generator of common/core: same seed, same impairment.
using vigil::SplitMix64;

/// Decides the fate of each packet of one direction; the caller owns the queue.
class ImpairmentModel {
 public:
  ImpairmentModel() = default;
  ImpairmentModel(const ImpairmentPlan& plan, Direction dir, std::int64_t start_ns) noexcept;

  /// What happens to a packet offered at now_ns: how many copies and their release times.
  struct Fate {
    int copies = 0;  ///< 0 (lost), 1 or 2 (duplicated)
    std::int64_t release_ns[2]{};
  };
  [[nodiscard]] Fate offer(std::int64_t now_ns) noexcept;
  /// True when a packet released at t would cross the link during an outage (it is dropped).
  [[nodiscard]] bool in_outage(std::int64_t t_ns) const noexcept;
  /// Settings in force at now_ns (the timeline applied).
  [[nodiscard]] const ImpairmentSettings& settings_at(std::int64_t now_ns) noexcept;
  [[nodiscard]] bool active() const noexcept { return active_; }
  ImpairmentStats stats{};

 private:
  bool lose() noexcept;
  const ImpairmentPlan* plan_ = nullptr;
  Direction dir_ = Direction::Tx;
  std::int64_t start_ns_ = 0;
  ImpairmentSettings current_{};
  std::size_t next_entry_ = 0;
  SplitMix64 rng_{1};
  bool bad_state_ = false;  ///< Gilbert-Elliott: in a loss burst
  std::int64_t last_fifo_release_ns_ = 0;
  bool active_ = false;
};

/// Fixed-capacity min-queue by release time (ties keep insertion order).
template <typename T, std::size_t Capacity = kLinkQueueCapacity>
class DelayQueue {
 public:
  [[nodiscard]] bool push(const T& v, std::int64_t release_ns) noexcept {
    if (size_ >= Capacity) return false;
    std::size_t i = size_++;
    heap_[i] = Slot{release_ns, order_++, v};
    while (i > 0) {
      const std::size_t p = (i - 1) / 2;
      if (!less(heap_[i], heap_[p])) break;
      std::swap(heap_[i], heap_[p]);
      i = p;
    }
    return true;
  }
  /// Earliest release time, or INT64_MAX when empty.
  [[nodiscard]] std::int64_t next_release_ns() const noexcept {
    return size_ ? heap_[0].release_ns : INT64_MAX;
  }
  /// Pops the earliest element if it is due at now_ns.
  [[nodiscard]] bool pop_due(std::int64_t now_ns, T& out,
                             std::int64_t* release_ns = nullptr) noexcept {
    if (size_ == 0 || heap_[0].release_ns > now_ns) return false;
    out = heap_[0].value;
    if (release_ns) *release_ns = heap_[0].release_ns;
    heap_[0] = heap_[--size_];
    std::size_t i = 0;
    for (;;) {
      const std::size_t l = 2 * i + 1, r = l + 1;
      std::size_t m = i;
      if (l < size_ && less(heap_[l], heap_[m])) m = l;
      if (r < size_ && less(heap_[r], heap_[m])) m = r;
      if (m == i) break;
      std::swap(heap_[i], heap_[m]);
      i = m;
    }
    return true;
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }

 private:
  struct Slot {
    std::int64_t release_ns = 0;
    std::uint64_t order = 0;
    T value{};
  };
  static bool less(const Slot& a, const Slot& b) noexcept {
    return a.release_ns < b.release_ns || (a.release_ns == b.release_ns && a.order < b.order);
  }
  std::array<Slot, Capacity> heap_{};
  std::size_t size_ = 0;
  std::uint64_t order_ = 0;
};

/// One direction: the model plus its queue. offer() then pop_due() in the same call for a
/// pass-through when nothing is configured (release = now).
template <typename T, std::size_t Capacity = kLinkQueueCapacity>
class ImpairedChannel {
 public:
  ImpairedChannel() = default;
  void configure(const ImpairmentPlan& plan, Direction dir, std::int64_t start_ns) noexcept {
    model_ = ImpairmentModel(plan, dir, start_ns);
  }
  /// Offers a packet at now_ns (send time for tx, arrival time for rx).
  void offer(const T& v, std::int64_t now_ns) noexcept {
    const auto fate = model_.offer(now_ns);
    for (int c = 0; c < fate.copies; ++c) {
      if (!queue_.push(v, fate.release_ns[c])) ++model_.stats.overflow;
    }
  }
  /// Next packet due at now_ns; packets whose release falls in an outage are dropped here.
  [[nodiscard]] bool pop_due(std::int64_t now_ns, T& out,
                             std::int64_t* release_ns = nullptr) noexcept {
    std::int64_t r = 0;
    while (queue_.pop_due(now_ns, out, &r)) {
      if (model_.in_outage(r)) {
        ++model_.stats.outage_dropped;
        continue;
      }
      ++model_.stats.delivered;
      if (release_ns) *release_ns = r;
      return true;
    }
    return false;
  }
  [[nodiscard]] std::int64_t next_release_ns() const noexcept { return queue_.next_release_ns(); }
  [[nodiscard]] const ImpairmentStats& stats() const noexcept { return model_.stats; }
  [[nodiscard]] std::size_t queued() const noexcept { return queue_.size(); }

 private:
  ImpairmentModel model_{};
  DelayQueue<T, Capacity> queue_{};
};

}  // namespace vigil::wire

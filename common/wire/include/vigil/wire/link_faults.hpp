// The link's fault seam (docs/link.md, "Link impairment"): a channel per direction that releases
// each packet at its due time, and the FaultModel interface that decides those times. The
// product installs no model: its channels are pass-throughs (every packet is due when offered).
// A test harness installs one (common/harness/impairment) to drop, delay, duplicate or reorder.
// noexcept and heap-free after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "vigil/core/limits.hpp"

namespace vigil::wire {

/// tx: what this process sends; rx: what it receives.
enum class Direction : std::uint8_t { Tx = 0, Rx = 1 };
const char* to_string(Direction d) noexcept;

/// Counters of one direction (all but offered and delivered stay 0 without a fault model).
struct FaultStats {
  std::uint64_t offered = 0;
  std::uint64_t delivered = 0;
  std::uint64_t lost = 0;  ///< random loss (including bursts)
  std::uint64_t outage_dropped = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t overflow = 0;  ///< queue full: dropped
};

/// Calls f(name, value) for each counter of s, in report order: the one list of the counters'
/// names in the watchdog's and the controller's reports (docs/reports/).
template <typename F>
void for_each_counter(const FaultStats& s, F&& f) {
  f("offered", s.offered);
  f("delivered", s.delivered);
  f("lost", s.lost);
  f("outage_dropped", s.outage_dropped);
  f("duplicated", s.duplicated);
  f("reordered", s.reordered);
  f("overflow", s.overflow);
}

/// What happens to one packet offered to a channel: how many copies cross, and when.
struct Fate {
  enum class Drop : std::uint8_t { None = 0, Lost = 1, Outage = 2 };
  int copies = 0;  ///< 0 (dropped), 1, or 2 (duplicated)
  std::int64_t release_ns[2]{};
  Drop drop = Drop::None;  ///< why copies == 0
  bool reordered = false;  ///< held back so that later packets overtake it
};

/// Decides the fate of the packets of one direction (a test harness implements it; the product
/// has none). Called from the link's thread only, noexcept, without allocating.
class FaultModel {
 public:
  FaultModel() = default;
  FaultModel(const FaultModel&) = default;
  FaultModel& operator=(const FaultModel&) = default;
  FaultModel(FaultModel&&) = default;
  FaultModel& operator=(FaultModel&&) = default;
  virtual ~FaultModel() = default;
  /// The link starts at start_ns (times in the model count from there); called when installed.
  virtual void start(std::int64_t start_ns) noexcept = 0;
  /// The fate of a packet offered at now_ns.
  [[nodiscard]] virtual Fate offer(std::int64_t now_ns) noexcept = 0;
  /// True when a packet released at t_ns is dropped all the same (it would cross the link
  /// during an outage that began after it was offered).
  [[nodiscard]] virtual bool drops_at_release(std::int64_t t_ns) const noexcept = 0;
};

/// The faults a build injects into one process's link: a model per direction (not owned: they
/// must outlive the link that uses them) and one line describing them for logs and reports.
/// Empty (the product): no model, description "none".
struct LinkFaults {
  std::array<FaultModel*, 2> model{};  ///< [Tx], [Rx]; nullptr: that direction is a pass-through
  std::string description = "none";
  [[nodiscard]] bool any() const noexcept { return model[0] != nullptr || model[1] != nullptr; }
  [[nodiscard]] FaultModel* operator[](Direction d) const noexcept {
    return model[static_cast<std::size_t>(d)];
  }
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

/// One direction of a link: offer() each packet (send time for tx, arrival time for rx), then
/// pop_due() what is due. Without a model a packet is due when offered, so offer() then
/// pop_due() in the same call passes it straight through; with one, the model decides.
template <typename T, std::size_t Capacity = kLinkQueueCapacity>
class FaultChannel {
 public:
  /// Installs `model` (not owned; nullptr: pass-through) and starts it at start_ns.
  void install(FaultModel* model, std::int64_t start_ns) noexcept {
    model_ = model;
    if (model_ != nullptr) model_->start(start_ns);
  }
  void offer(const T& v, std::int64_t now_ns) noexcept {
    ++stats_.offered;
    if (model_ == nullptr) {
      push(v, now_ns);
      return;
    }
    const Fate f = model_->offer(now_ns);
    if (f.drop == Fate::Drop::Lost) ++stats_.lost;
    if (f.drop == Fate::Drop::Outage) ++stats_.outage_dropped;
    if (f.copies > 1) ++stats_.duplicated;
    if (f.reordered) ++stats_.reordered;
    for (int c = 0; c < f.copies && c < 2; ++c) push(v, f.release_ns[c]);
  }
  /// Next packet due at now_ns; those the model drops at their release are counted and skipped.
  [[nodiscard]] bool pop_due(std::int64_t now_ns, T& out,
                             std::int64_t* release_ns = nullptr) noexcept {
    std::int64_t r = 0;
    while (queue_.pop_due(now_ns, out, &r)) {
      if (model_ != nullptr && model_->drops_at_release(r)) {
        ++stats_.outage_dropped;
        continue;
      }
      ++stats_.delivered;
      if (release_ns) *release_ns = r;
      return true;
    }
    return false;
  }
  [[nodiscard]] std::int64_t next_release_ns() const noexcept { return queue_.next_release_ns(); }
  [[nodiscard]] const FaultStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::size_t queued() const noexcept { return queue_.size(); }
  [[nodiscard]] bool faulty() const noexcept { return model_ != nullptr; }

 private:
  void push(const T& v, std::int64_t release_ns) noexcept {
    if (!queue_.push(v, release_ns)) ++stats_.overflow;
  }
  FaultModel* model_ = nullptr;
  FaultStats stats_{};
  DelayQueue<T, Capacity> queue_{};
};

}  // namespace vigil::wire

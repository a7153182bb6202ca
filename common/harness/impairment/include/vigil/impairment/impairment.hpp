// Link impairment (netem in the link layer, harness): fixed delay, seeded jitter, loss with
// bursts, outage windows, duplication and reordering, as a FaultModel per direction behind the
// product's fault seam (vigil/wire/link_faults.hpp), and the --link-* options that configure it.
// Semantics in docs/link.md ("Link impairment"). noexcept and heap-free after construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/random.hpp"
#include "vigil/core/result.hpp"
#include "vigil/wire/link_faults.hpp"

namespace vigil::wire {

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
/// Tries args[i] as a --link-* option ("--link-NAME VALUE" or "--link-NAME=VALUE") into plan.
/// How many arguments it consumed (0: not a --link-* option); the error names the option.
[[nodiscard]] Result<std::size_t, Error<ImpairmentError>> parse_impairment_option(
    std::span<const std::string> args, std::size_t i, ImpairmentPlan& plan);
/// Help lines for the --link-* options.
std::string impairment_options_help();
/// One line describing the plan, for logs.
std::string describe(const ImpairmentPlan& plan);

/// The seedable generator of common/core: same seed, same impairment.
using vigil::SplitMix64;

/// The FaultModel of one direction (vigil/wire/link_faults.hpp): decides the fate of each packet
/// from the plan; the product's FaultChannel owns the queue and the counters.
class ImpairmentModel final : public FaultModel {
 public:
  ImpairmentModel() = default;
  ImpairmentModel(const ImpairmentPlan& plan, Direction dir, std::int64_t start_ns) noexcept;

  /// Restarts the model (timeline, random numbers, loss state) with the link starting at start_ns.
  void start(std::int64_t start_ns) noexcept override;
  /// What happens to a packet offered at now_ns: how many copies and their release times.
  [[nodiscard]] Fate offer(std::int64_t now_ns) noexcept override;
  /// True when a packet released at t would cross the link during an outage (it is dropped).
  [[nodiscard]] bool in_outage(std::int64_t t_ns) const noexcept;
  [[nodiscard]] bool drops_at_release(std::int64_t t_ns) const noexcept override {
    return in_outage(t_ns);
  }
  /// Settings in force at now_ns (the timeline applied).
  [[nodiscard]] const ImpairmentSettings& settings_at(std::int64_t now_ns) noexcept;
  [[nodiscard]] bool active() const noexcept { return active_; }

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

/// One direction with its own model: the product's FaultChannel with an ImpairmentModel
/// installed (the emulator's link and the tests use it; the watchdog installs models through
/// LinkFaults). Not copyable: the channel points at the model.
template <typename T, std::size_t Capacity = kLinkQueueCapacity>
class ImpairedChannel {
 public:
  ImpairedChannel() = default;
  ImpairedChannel(const ImpairedChannel&) = delete;
  ImpairedChannel& operator=(const ImpairedChannel&) = delete;
  void configure(const ImpairmentPlan& plan, Direction dir, std::int64_t start_ns) noexcept {
    model_ = ImpairmentModel(plan, dir, start_ns);
    channel_.install(&model_, start_ns);
  }
  /// Offers a packet at now_ns (send time for tx, arrival time for rx).
  void offer(const T& v, std::int64_t now_ns) noexcept { channel_.offer(v, now_ns); }
  /// Next packet due at now_ns; packets whose release falls in an outage are dropped here.
  [[nodiscard]] bool pop_due(std::int64_t now_ns, T& out,
                             std::int64_t* release_ns = nullptr) noexcept {
    return channel_.pop_due(now_ns, out, release_ns);
  }
  [[nodiscard]] std::int64_t next_release_ns() const noexcept { return channel_.next_release_ns(); }
  [[nodiscard]] const FaultStats& stats() const noexcept { return channel_.stats(); }
  [[nodiscard]] std::size_t queued() const noexcept { return channel_.queued(); }

 private:
  ImpairmentModel model_{};
  FaultChannel<T, Capacity> channel_{};
};

/// A model per direction the plan impairs, as the LinkFaults a link installs (description:
/// describe(plan)); a direction the plan leaves alone gets none (a pass-through). `models` holds
/// them: it and `plan` must outlive the link.
LinkFaults link_faults(const ImpairmentPlan& plan, std::array<ImpairmentModel, 2>& models);

}  // namespace vigil::wire

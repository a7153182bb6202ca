// The PC side of the link: takes the controller's state, sends heartbeats at the state rate,
// requests and motion instructions, measures the round trip, drops duplicate, stale and
// reordered states by sequence number. Both directions pass through the link's fault channels:
// pass-throughs unless a harness build installs fault models (docs/link.md, "Link impairment").
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "vigil/core/histogram.hpp"
#include "vigil/core/result.hpp"
#include "vigil/link/link_stats.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/wire/dds.hpp"
#include "vigil/wire/link_faults.hpp"
#include "vigil/wire/messages.hpp"
#include "vigil/wire/sequence.hpp"

namespace vigil::link {

struct WatchdogLinkConfig {
  wire::LinkOptions link{};
  /// Faults injected into this link (a harness build's; none in the product). The models must
  /// outlive the link.
  wire::LinkFaults faults{};
  std::int64_t heartbeat_period_ns = 32'000'000;  ///< the controller's nominal period
  /// The bound controller is live while its last state is younger than this (another
  /// participant heard then is an intruder, never bound) and lost (another may bind) past
  /// controller_lost_ns.
  std::int64_t controller_live_ns = 100'000'000;
  std::int64_t controller_lost_ns = 1'000'000'000;
};

enum class LinkError : std::uint8_t { Dds = 0, BadConfig = 1, Security = 2 };
const char* to_string(LinkError e) noexcept;

/// Counters of the wire itself (for reports).
struct WireCounters {
  wire::FaultStats tx{}, rx{};
  std::uint64_t write_errors = 0;
  std::uint64_t take_errors = 0;
  /// Other DDS calls that failed at run time (waitset wait, guard condition): counted, and the
  /// loop goes on (a failed wait wakes it early, never late).
  std::uint64_t dds_errors = 0;
  std::uint64_t malformed = 0;               ///< samples that failed decode()
  std::uint64_t heartbeat_echo_unknown = 0;  ///< echoes of heartbeats this process did not send
  // One controller at a time (docs/link.md, "One watchdog at a time"): counted on Cyclone's thread.
  std::uint64_t controller_bindings = 0;  ///< times a controller participant was bound
  std::uint64_t controller_lost = 0;      ///< the bound controller silent for controller_lost_ns
  std::uint64_t controller_ended = 0;     ///< the bound controller's state writer left
  std::uint64_t controller_intruders =
      0;  ///< participants heard while another controller was bound and live
  std::uint64_t foreign_states = 0;       ///< states of a participant not bound: dropped before use
  std::uint64_t unknown_writer = 0;       ///< states whose writer could not be resolved
  std::uint64_t state_ring_overflow = 0;  ///< bound controller's states beyond kStateRxRingCapacity
  std::uint64_t diagnostics_published = 0;     ///< vigil_diagnostics samples written
  std::uint64_t diagnostics_write_errors = 0;  ///< writes DDS refused (counted, never fatal)
  std::array<std::uint64_t, wire::kRejectReasons>
      rejected{};  ///< states/acks per validation reason
  std::array<std::uint8_t, 16>
      bound_guid{};  ///< the bound controller's participant GUID (zero: none)
};

/// The round trip split where each process stamps it (docs/link.md, "Round trip (RTT)"). The
/// three add up to the RTT of the same echo. Each compares the two processes' CLOCK_MONOTONIC, so
/// the figures mean something only with both processes on one machine (the benchmark's set-up).
struct RttHops {
  LatencyHistogram heartbeat_in;   ///< heartbeat send -> controller listener (write, DDS, listener)
  LatencyHistogram state_out;      ///< controller publish -> this listener (writer thread, DDS)
  LatencyHistogram watchdog_wake;  ///< this listener -> the loop's take (guard condition, waitset)
};

class WatchdogLink {
 public:
  /// Set-up (allocates): participant, topics, readers, writers, waitset. now_ns: link start.
  [[nodiscard]] static Result<std::unique_ptr<WatchdogLink>, Error<LinkError>> create(
      const WatchdogLinkConfig& cfg, std::int64_t now_ns);
  ~WatchdogLink();
  WatchdogLink(const WatchdogLink&) = delete;
  WatchdogLink& operator=(const WatchdogLink&) = delete;

  /// Blocks (the PC loop may) until data arrives or until deadline_ns, whichever is first.
  void wait(std::int64_t deadline_ns) noexcept;
  /// The earliest time something is due: the next heartbeat or a delayed packet.
  [[nodiscard]] std::int64_t next_due_ns() const noexcept;
  /// Takes what DDS has (non-blocking) into the rx delay queue, then hands out the next
  /// accepted state due by now_ns. Call until it returns false.
  [[nodiscard]] bool next_state(std::int64_t now_ns, wire::RobotState& out) noexcept;
  /// The same, with the PC time the state was due for processing: its arrival in this process
  /// plus the rx fault model's intended delay (processing start - due = the loop's lateness).
  [[nodiscard]] bool next_state(std::int64_t now_ns, wire::RobotState& out,
                                std::int64_t& due_ns) noexcept;
  /// Next acknowledgement due by now_ns.
  [[nodiscard]] bool next_ack(std::int64_t now_ns, wire::Ack& out) noexcept;
  /// Sends the heartbeat when its period is due (unless held), and every delayed packet that is
  /// due.
  void service(std::int64_t now_ns) noexcept;
  /// Holds or releases the heartbeats (held: none is sent, the controller does not move; the
  /// watchdog holds them until it has seen the controller's cell fingerprint match its own).
  void hold_heartbeats(bool hold) noexcept { heartbeats_held_ = hold; }
  [[nodiscard]] bool heartbeats_held() const noexcept { return heartbeats_held_; }
  /// Requests (sequence numbers are assigned here, per kind). Return the sequence used.
  std::uint32_t send_monitor_speed(std::int64_t now_ns, double pct) noexcept;
  std::uint32_t send_estop(std::int64_t now_ns) noexcept;
  std::uint32_t send_feedback(std::int64_t now_ns, std::uint8_t beep_level,
                              std::uint16_t message_code) noexcept;
  std::uint32_t send_motion(std::int64_t now_ns, const wire::Move& move) noexcept;
  /// The watchdog's current e-stop wish. Every heartbeat carries it with the last e-stop
  /// request's seq, and the last monitor-speed and feedback requests (value and seq), so that
  /// any heartbeat that gets through carries the decision (docs/link.md, "Decision in the
  /// heartbeat").
  void set_estop_wanted(bool wanted) noexcept { estop_wanted_ = wanted; }
  /// Writes one diagnostics sample (best effort, keep last 1: never blocks, never queues). A
  /// refused write is counted in counters().diagnostics_write_errors and otherwise ignored.
  void publish_diagnostics(const wire::Diagnostics& d) noexcept;
  /// Why the diagnostics writer could not be created (e.g. the permissions do not grant the
  /// topic); empty when it was. The watchdog runs on without diagnostics.
  [[nodiscard]] const std::string& diagnostics_error() const noexcept { return diagnostics_error_; }

  /// Stats with the RTT percentiles filled in (cheap: the histogram is fixed size).
  [[nodiscard]] LinkStats stats(std::int64_t now_ns) const noexcept;
  [[nodiscard]] const LatencyHistogram& rtt() const noexcept { return rtt_; }
  [[nodiscard]] const RttHops& rtt_hops() const noexcept { return rtt_hops_; }
  [[nodiscard]] WireCounters counters() const noexcept;
  [[nodiscard]] bool have_state() const noexcept { return state_seq_.have(); }
  [[nodiscard]] const wire::DdsConfig& dds_config() const noexcept { return dds_config_; }
  /// DDS Security in use (role watchdog), or disabled with --insecure.
  [[nodiscard]] const wire::SecurityConfig& security() const noexcept { return security_; }
  /// Controller's state readers/writers matched (discovery complete both ways).
  [[nodiscard]] bool connected() const noexcept;

 private:
  WatchdogLink() = default;
  struct Impl;
  void pump_rx(std::int64_t now_ns) noexcept;
  // Steps of pump_rx.
  void take_arrivals(std::int64_t now_ns) noexcept;
  [[nodiscard]] bool decoded(const wire::DecodeStatus& d) noexcept;  ///< counts a rejection
  void deliver_ack(const wire::Ack& a) noexcept;
  [[nodiscard]] bool in_sequence(std::uint64_t writer, std::uint64_t epoch,
                                 std::uint32_t seq) noexcept;
  /// The round trip of a state echoing one of this process's heartbeats (once per heartbeat).
  void record_echo(const wire::RobotState& s, std::int64_t arrival_ns,
                   std::int64_t now_ns) noexcept;
  void send_heartbeat(std::int64_t now_ns) noexcept;
  void enqueue_tx(int topic, const void* sample, std::int64_t now_ns) noexcept;
  // Acknowledgements in time (LinkStats::acks_missed, ack_miss_run; docs/watchdog.md, "Horizon").
  void track_request(wire::RequestKind kind, std::uint32_t seq, std::int64_t now_ns) noexcept;
  void settle_request(wire::RequestKind kind, std::uint32_t seq) noexcept;
  void expire_requests(std::int64_t now_ns) noexcept;

  std::unique_ptr<Impl> impl_;
  wire::DdsConfig dds_config_;
  wire::SecurityConfig security_;
  std::string diagnostics_error_;
  WatchdogLinkConfig cfg_;
  LinkStats stats_{};
  LatencyHistogram rtt_{};
  RttHops rtt_hops_{};
  wire::SequenceFilter state_seq_{};
  std::int64_t next_heartbeat_ns_ = 0;
  std::int64_t last_state_delivery_ns_ = -1;
  std::int64_t last_state_controller_time_ns_ = 0;
  std::uint32_t last_echo_seq_ = 0;
  std::uint32_t heartbeat_seq_ = 0;
  bool heartbeats_held_ = false;
  std::uint32_t request_seq_[5] = {};
  bool estop_wanted_ = false;
  double last_speed_pct_ = 100.0;
  std::uint8_t last_beep_level_ = 0;
  std::uint16_t last_message_code_ = 0;
};

}  // namespace vigil::link

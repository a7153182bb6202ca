// The controller's DDS endpoint: a HostLink over Cyclone DDS with link impairment.
// poll() and publish() never block, never allocate and never wait for the network: DDS
// listeners (Cyclone's threads) take the samples into lock-free rings with their arrival time;
// the loop drains the rings, runs them through the rx impairment, and writes at cycle end.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "vigil/core/histogram.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/impairment/impairment.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/sim/host_link.hpp"
#include "vigil/wire/dds.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::sim {

struct DdsHostLinkConfig {
  wire::LinkOptions link{};
  wire::ImpairmentPlan plan{};  ///< the --link-* impairment (docs/link.md, "Link impairment")
  std::uint32_t publish_every_cycles = 2;         ///< RobotState every N cycles (1..100)
  std::int64_t heartbeat_period_ns = 32'000'000;  ///< requested deadline on the heartbeat topic
  std::array<std::uint8_t, kCellFingerprintBytes> cell_fingerprint{};  ///< copied into every state
  std::array<char, kCellLabelChars> cell_label{};                      ///< copied into every state
  /// The firmware's heartbeat thresholds: the bound watchdog counts as live while its last
  /// heartbeat is younger than late_ns (another participant heard then is an intruder) and is
  /// lost (a new watchdog may bind) once it is older than lost_ns (docs/link.md, "One watchdog").
  std::int64_t heartbeat_late_ns = 100'000'000;
  std::int64_t heartbeat_lost_ns = 300'000'000;
};

/// Why DdsHostLink::create failed (the message names the detail).
enum class DdsHostLinkError : std::uint8_t {
  BadConfig = 0,  ///< a field of DdsHostLinkConfig, or the DDS configuration it names
  Security = 1,   ///< DDS Security could not be set up
  Dds = 2,        ///< a DDS entity could not be created
  System = 3,     ///< the writer thread's semaphore could not be made
};
[[nodiscard]] const char* to_string(DdsHostLinkError e) noexcept;

/// PC message kinds as the link counts them (firmware::HostMessageKind numbering).
inline constexpr std::size_t kHostKinds = 5;

/// Counters for the controller's report (docs/reports/controller-report.md, "link").
struct DdsLinkCounters {
  std::uint64_t states_published = 0;
  std::uint64_t acks_published = 0;
  std::uint64_t heartbeats_taken = 0;  ///< delivered to the firmware
  std::uint64_t requests_taken = 0;
  std::uint64_t motions_taken = 0;
  std::uint64_t duplicates_dropped = 0;  ///< same sequence again (all PC topics)
  std::uint64_t stale_dropped = 0;       ///< older than the newest seen (reordered or late)
  std::uint64_t gaps = 0;                ///< PC messages never seen (sequence gaps)
  std::uint64_t watchdog_restarts = 0;   ///< a new heartbeat writer appeared after the first
  std::uint64_t ring_overflow = 0;       ///< listener ring full: dropped
  std::uint64_t malformed = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t take_errors = 0;
  std::uint64_t dds_errors = 0;  ///< DDS and writer wake-up calls that failed at run time
  std::uint64_t heartbeat_deadline_missed = 0;  ///< DDS requested-deadline-missed, heartbeat topic
  // One watchdog at a time (docs/link.md, "One watchdog at a time").
  std::uint64_t bindings = 0;       ///< times a watchdog participant was bound
  std::uint64_t binding_lost = 0;   ///< the bound watchdog lost (no heartbeat for lost_ns)
  std::uint64_t binding_ended = 0;  ///< the bound watchdog's heartbeat writer left
  std::uint64_t intruders = 0;      ///< participants heard while another was bound and live
  std::uint64_t unknown_writer =
      0;  ///< samples whose writer could not be resolved to a participant
  std::array<std::uint64_t, kHostKinds> refused{};  ///< per kind: from a participant not bound
  std::array<std::uint64_t, kHostKinds>
      flood_dropped{};  ///< per kind: listener ring or staging full
  std::array<std::uint64_t, wire::kRejectReasons> rejected{};  ///< per validation reason
  std::uint64_t heartbeats_superseded =
      0;                    ///< a newer heartbeat of the same cycle was delivered instead
  std::uint64_t nacks = 0;  ///< requests/motions NACKed by the link (validation)
  std::uint64_t bound_participant = 0;  ///< Cyclone instance handle of the bound watchdog (0: none)
  std::array<std::uint8_t, 16> bound_guid{};  ///< its participant GUID
  wire::FaultStats tx{}, rx{};
};

/// The state's way out through the writer thread (docs/link.md, "Round trip (RTT)").
struct StateWriteTiming {
  LatencyHistogram handoff;  ///< publish() -> the writer thread's dds_write (wake-up, tx delay)
  LatencyHistogram write;    ///< dds_write of one state (serialise, protect, send)
  std::uint64_t prewake_spins = 0;   ///< the thread woke on its timer to wait for a state
  std::uint64_t prewake_misses = 0;  ///< ... and none came within the spin limit
};

class DdsHostLink final : public HostLink {
 public:
  /// Set-up (allocates, may fail with a message naming the cause). now_ns: link start time
  /// (CLOCK_MONOTONIC), the origin of --link-outage and timeline times.
  [[nodiscard]] static Result<std::unique_ptr<DdsHostLink>, Error<DdsHostLinkError>> create(
      const DdsHostLinkConfig& cfg, std::int64_t now_ns);
  ~DdsHostLink() override;
  DdsHostLink(const DdsHostLink&) = delete;
  DdsHostLink& operator=(const DdsHostLink&) = delete;

  void poll(std::int64_t now_ns,
            FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept override;
  std::uint32_t publish(std::int64_t now_ns, const firmware::StepOutput& out) noexcept override;

  [[nodiscard]] DdsLinkCounters counters() const noexcept;
  /// A copy of the writer thread's timing (takes its mutex; not for the loop thread).
  [[nodiscard]] StateWriteTiming state_write_timing() const;
  [[nodiscard]] const wire::DdsConfig& dds_config() const noexcept;
  /// DDS Security in use (role controller), or disabled with --insecure.
  [[nodiscard]] const wire::SecurityConfig& security() const noexcept;
  [[nodiscard]] const DdsHostLinkConfig& config() const noexcept;
  /// Heartbeat and state endpoints matched with a watchdog (discovery done).
  [[nodiscard]] bool connected() const noexcept;

  struct Impl;

 private:
  DdsHostLink() = default;
  std::unique_ptr<Impl> impl_;
};

/// A participant GUID as text (4-byte groups in hex, ':' between).
std::string guid_text(const std::array<std::uint8_t, 16>& guid);

/// The `link` section of the controller's report (JSON object text): domain, configuration,
/// publish rate, the counters above and the impairment per direction.
std::string link_report_json(const DdsHostLink& link);

}  // namespace vigil::sim

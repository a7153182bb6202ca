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

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/sim/host_link.hpp"
#include "vigil/wire/impairment.hpp"
#include "vigil/wire/link_options.hpp"
#include "vigil/wire/dds.hpp"

namespace vigil::sim {

struct DdsHostLinkConfig {
  wire::LinkOptions link{};
  std::uint32_t publish_every_cycles = 2;       ///< RobotState every N cycles (1..100)
  std::int64_t heartbeat_period_ns = 32'000'000;  ///< requested deadline on the heartbeat topic
  std::uint8_t dof = 7;
  std::array<std::uint8_t, kCellFingerprintBytes> cell_fingerprint{};  ///< copied into every state
  std::array<char, kCellLabelChars> cell_label{};                      ///< copied into every state
};

/// Counters for the controller's report (docs/reports/controller-report.md, "link").
struct DdsLinkCounters {
  std::uint64_t states_published = 0;
  std::uint64_t acks_published = 0;
  std::uint64_t heartbeats_taken = 0;     ///< delivered to the firmware
  std::uint64_t requests_taken = 0;
  std::uint64_t motions_taken = 0;
  std::uint64_t duplicates_dropped = 0;   ///< same sequence again (all PC topics)
  std::uint64_t stale_dropped = 0;        ///< older than the newest seen (reordered or late)
  std::uint64_t gaps = 0;                 ///< PC messages never seen (sequence gaps)
  std::uint64_t watchdog_restarts = 0;    ///< a new heartbeat writer appeared after the first
  std::uint64_t ring_overflow = 0;        ///< listener ring full: dropped
  std::uint64_t malformed = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t take_errors = 0;
  std::uint64_t heartbeat_deadline_missed = 0;  ///< DDS requested-deadline-missed, heartbeat topic
  wire::ImpairmentStats tx{}, rx{};
};

class DdsHostLink final : public HostLink {
 public:
  /// Set-up (allocates, may fail with a message naming the cause). now_ns: link start time
  /// (CLOCK_MONOTONIC), the origin of --link-outage and timeline times.
  [[nodiscard]] static Result<std::unique_ptr<DdsHostLink>, std::string> create(const DdsHostLinkConfig& cfg,
                                                                               std::int64_t now_ns);
  ~DdsHostLink() override;
  DdsHostLink(const DdsHostLink&) = delete;
  DdsHostLink& operator=(const DdsHostLink&) = delete;

  void poll(std::int64_t now_ns, FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept override;
  void publish(std::int64_t now_ns, const firmware::StepOutput& out) noexcept override;

  [[nodiscard]] DdsLinkCounters counters() const noexcept;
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

/// The `link` section of the controller's report (JSON object text): domain, configuration,
/// publish rate, the counters above and the impairment per direction.
std::string link_report_json(const DdsHostLink& link);

}  // namespace vigil::sim

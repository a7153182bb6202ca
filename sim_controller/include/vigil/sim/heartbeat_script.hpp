// Scripted heartbeats for --heartbeat-script: a HostLink that emulates the watchdog's beat.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/sim/host_link.hpp"

namespace vigil::sim {

enum class HeartbeatScriptError : std::uint8_t { FileNotFound, Syntax, OutOfRange };
const char* to_string(HeartbeatScriptError e) noexcept;

struct HeartbeatWindow {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;    ///< exclusive
  std::int64_t delay_ns = 0;  ///< delay windows only
};

/// docs/formats/pendant.md ("Heartbeat script").
struct HeartbeatScript {
  std::int64_t period_ns = 32'000'000;
  std::int64_t start_ns = 0;            ///< first heartbeat
  std::int64_t stop_ns = INT64_MAX;     ///< none sent from here on
  std::vector<HeartbeatWindow> gaps;    ///< nothing sent inside
  std::vector<HeartbeatWindow> delays;  ///< sent inside, delivered delay_ns later
};

Result<HeartbeatScript, Error<HeartbeatScriptError>> parse_heartbeat_script(
    const std::filesystem::path& file);
Result<HeartbeatScript, Error<HeartbeatScriptError>> parse_heartbeat_script_text(
    const std::string& text, const std::string& origin);

/// A heartbeat in flight inside ScriptedHeartbeatLink.
struct PendingHeartbeat {
  std::int64_t deliver_ns = 0;
  std::int64_t send_ns = 0;
  std::uint32_t seq = 0;
  std::uint32_t last_state_seq = 0;
};

/// HostLink fed by a script: heartbeats with seq 1, 2, ... and send_time_ns = nominal send
/// time, delivered at cycle start once their (possibly delayed) arrival time has passed.
/// Deterministic; no allocation after construction.
class ScriptedHeartbeatLink final : public HostLink {
 public:
  explicit ScriptedHeartbeatLink(const HeartbeatScript& script,
                                 std::uint32_t publish_every_cycles = 2);
  void poll(std::int64_t now_ns,
            FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept override;
  std::uint32_t publish(std::int64_t now_ns, const firmware::StepOutput& out) noexcept override;

  [[nodiscard]] std::uint32_t sent() const noexcept { return seq_; }
  [[nodiscard]] std::uint32_t dropped() const noexcept { return dropped_; }  ///< queue overflow

 private:
  using Pending = PendingHeartbeat;
  HeartbeatScript script_;  ///< copied at construction
  std::uint32_t publish_every_;
  std::int64_t next_send_ns_;
  std::uint32_t seq_ = 0;
  std::uint32_t dropped_ = 0;
  std::uint32_t cycles_ = 0;
  std::uint32_t state_seq_ = 0;
  FixedVector<Pending, kLinkQueueCapacity> pending_;
};

}  // namespace vigil::sim

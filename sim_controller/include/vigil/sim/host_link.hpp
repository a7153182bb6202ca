// Seam between the controller loop and whatever carries PC messages (DDS, a script, nothing).
#pragma once

#include <cstdint>

#include "vigil/firmware/types.hpp"

namespace vigil::sim {

/// Called from the 16 ms loop: both methods must not block and must not allocate.
class HostLink {
 public:
  virtual ~HostLink() = default;
  /// Appends the PC messages that have arrived by now_ns (non-blocking).
  virtual void poll(
      std::int64_t now_ns,
      FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept = 0;
  /// Called at the end of every cycle; the link decides (publish_every) what to send.
  /// Returns the sequence number of the RobotState written from `out` (0: none this cycle),
  /// which the loop hands to the next step (StepInput::published_state_seq) for the echo age.
  virtual std::uint32_t publish(std::int64_t now_ns, const firmware::StepOutput& out) noexcept = 0;
};

/// No PC at all.
class NullHostLink final : public HostLink {
 public:
  void poll(std::int64_t,
            FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>&) noexcept override {}
  std::uint32_t publish(std::int64_t, const firmware::StepOutput&) noexcept override { return 0; }
};

}  // namespace vigil::sim

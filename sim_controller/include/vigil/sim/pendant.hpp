// Pendant script (docs/formats/pendant.md): timed key presses sampled into PendantInput.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/firmware/types.hpp"

namespace vigil::sim {

enum class PendantError : std::uint8_t {
  FileNotFound,
  Syntax,      ///< unknown command, wrong argument count, malformed number
  OutOfRange,  ///< speed outside 0..100, joint or axis outside the mechanism
  TimeOrder,   ///< a line's time is earlier than the previous line's
};
const char* to_string(PendantError e) noexcept;

enum class PendantAction : std::uint8_t {
  Mode,          ///< mode switch MANUAL/AUTO
  Jog,           ///< hold a jog key (mode, axis, direction, speed) until the next JOG/RELEASE
  Release,       ///< let go of the jog key
  Speed,         ///< pendant speed % without a key press
  EStop,         ///< press the e-stop (one sample; the controller latches it)
  EStopHold,     ///< press and keep the e-stop button in
  EStopRelease,  ///< pull the e-stop button out
  Reset,         ///< operator reset (one sample)
  Start,         ///< program start (one sample): restarts an aborted or completed program
};

struct PendantEvent {
  std::int64_t time_ns = 0;
  PendantAction action = PendantAction::Mode;
  firmware::Mode mode = firmware::Mode::Auto;
  firmware::JogMode jog_mode = firmware::JogMode::None;
  std::uint8_t axis = 0;  ///< 0-based joint, or 0..5 = X Y Z RX RY RZ
  std::int8_t direction = 0;
  double speed_pct = 0.0;
  std::uint32_t line = 0;
};

struct PendantScript {
  std::vector<PendantEvent> events;  ///< non-decreasing time
  [[nodiscard]] std::int64_t end_ns() const noexcept {
    return events.empty() ? 0 : events.back().time_ns;
  }
};

/// dof: joints of the mechanism (JOG JOINT n takes n in 1..dof).
Result<PendantScript, Error<PendantError>> parse_pendant(const std::filesystem::path& file,
                                                         std::size_t dof);
Result<PendantScript, Error<PendantError>> parse_pendant_text(const std::string& text,
                                                              const std::string& origin,
                                                              std::size_t dof);

/// Replays a script: each cycle applies the events due by now. No allocation, bounded.
class PendantSampler {
 public:
  explicit PendantSampler(const PendantScript& script) noexcept : script_(&script) {}
  /// Fills the held pendant state at now_ns (momentary presses last one sample).
  void sample(std::int64_t now_ns, firmware::PendantInput& out) noexcept;
  /// True when every event has been applied.
  [[nodiscard]] bool finished() const noexcept { return next_ >= script_->events.size(); }

 private:
  const PendantScript* script_;
  std::size_t next_ = 0;
  firmware::PendantInput held_{};
  bool estop_held_ = false;
};

}  // namespace vigil::sim

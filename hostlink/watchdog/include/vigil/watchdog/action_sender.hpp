// Which of the Monitor's wishes become requests on the link this sample (docs/watchdog.md).
#pragma once

#include <cstdint>

#include "vigil/watchdog/monitor.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::watchdog {

/// The requests to send for one state sample.
struct Requests {
  bool feedback = false;       ///< pendant feedback: Actions::beep_level, message_code
  bool monitor_speed = false;  ///< Actions::monitor_speed_pct
  bool estop = false;          ///< the e-stop request (re-sent at most every estop_resend_ns)
  bool estop_wanted = false;   ///< the e-stop wish every heartbeat carries (docs/link.md)
};

/// Turns the Monitor's wishes into requests, without repeating what the controller has, and
/// without asking anything of a controller whose e-stop is latched: no feedback, no speed
/// (the operator resets the latch; what is still wanted then is sent on the next sample).
class ActionSender {
 public:
  /// The e-stop is re-sent on every state sample that still wants it until the state shows it
  /// latched (at most every `estop_resend_ns`): a lost request costs one sample period, which
  /// is what the horizon's retry_periods assumes (docs/watchdog.md, "Horizon").
  explicit ActionSender(std::int64_t estop_resend_ns) noexcept
      : estop_resend_ns_(estop_resend_ns) {}

  /// What to send for state `s` and the Monitor's `a` at `now_ns`; counts it as sent.
  [[nodiscard]] Requests plan(const wire::RobotState& s, const Actions& a,
                              std::int64_t now_ns) noexcept;

  std::uint64_t feedback_requests = 0, speed_requests = 0, estop_requests = 0;

 private:
  std::uint8_t sent_beep_ = 0;
  std::uint16_t sent_code_ = 0;
  bool have_speed_ = false;
  double sent_speed_pct_ = 100.0;
  std::int64_t sent_speed_ns_ = 0;
  std::int64_t sent_estop_ns_ = INT64_MIN / 2;
  std::int64_t estop_resend_ns_;
};

}  // namespace vigil::watchdog

// The Monitor's wishes -> requests: repeats suppressed, nothing asked while the e-stop is latched.
#include "vigil/watchdog/action_sender.hpp"

namespace vigil::watchdog {

Requests ActionSender::plan(const wire::RobotState& s, const Actions& a,
                            std::int64_t now) noexcept {
  Requests r;
  // A latched e-stop: the controller acts on nothing but its reset; feedback and speed
  // requests would only be noise in its log (and a beep the operator cannot act on).
  if (s.estop_latched) return r;
  r.estop_wanted = a.estop;
  if (a.beep_level != sent_beep_ || a.message_code != sent_code_) {
    r.feedback = true;
    sent_beep_ = a.beep_level;
    sent_code_ = a.message_code;
    ++feedback_requests;
  }
  if (a.set_monitor_speed && s.mode == wire::Mode::Auto) {
    const bool differs =
        !have_speed_ || a.monitor_speed_pct != sent_speed_pct_ ||
        (s.monitor_speed_cmd_pct != a.monitor_speed_pct && now - sent_speed_ns_ > 200'000'000);
    if (differs) {
      r.monitor_speed = true;
      have_speed_ = true;
      sent_speed_pct_ = a.monitor_speed_pct;
      sent_speed_ns_ = now;
      ++speed_requests;
    }
  }
  if (a.estop && now - sent_estop_ns_ >= estop_resend_ns_) {
    r.estop = true;
    sent_estop_ns_ = now;
    ++estop_requests;
  }
  return r;
}

}  // namespace vigil::watchdog

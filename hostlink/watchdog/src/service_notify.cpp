// sd_notify for vigil-watchdog (service_notify.hpp).
#include "vigil/watchdog/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace vigil::watchdog {

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // > 0: WatchdogSec is set for this process (WATCHDOG_PID, when present, is ours).
  if (active_ && sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    ping_interval_ns_ = static_cast<std::int64_t>(usec) * 1000 / 2;
  }
}

bool ServiceNotifier::send(const std::string& state) {
  if (!active_) return false;
  return sd_notify(0, state.c_str()) > 0;
}

void ServiceNotifier::ready(const std::string& status) {
  if (!active_) return;
  if (ready_sent_) {
    this->status(status);
    return;
  }
  ready_sent_ = send("READY=1\nSTATUS=" + status);
  if (ready_sent_) last_status_ = status;
}

void ServiceNotifier::tick(std::int64_t now_ns, bool healthy) {
  if (!active_ || ping_interval_ns_ <= 0 || !healthy) return;
  if (last_ping_ns_ != INT64_MIN && now_ns - last_ping_ns_ < ping_interval_ns_) return;
  if (send("WATCHDOG=1")) {
    last_ping_ns_ = now_ns;
    ++pings_;
  }
}

void ServiceNotifier::status(const std::string& text) {
  if (!active_ || text == last_status_) return;
  if (send("STATUS=" + text)) last_status_ = text;
}

void ServiceNotifier::stopping() { (void)send("STOPPING=1"); }

}  // namespace vigil::watchdog

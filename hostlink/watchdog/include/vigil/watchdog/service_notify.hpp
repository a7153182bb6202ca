// The systemd service protocol of vigil-watchdog (sd_notify, libsystemd): READY=1 once the link
// is up, WATCHDOG=1 from the main loop while it is healthy, a STATUS= line (docs/install.md).
// Outside systemd (no NOTIFY_SOCKET) every call does nothing. Under it the messages leave from
// a sender thread, so that a manager that reads late never blocks the caller.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace vigil::watchdog {

class ServiceNotifier {
 public:
  /// Reads NOTIFY_SOCKET and the service watchdog's WATCHDOG_USEC / WATCHDOG_PID
  /// (sd_watchdog_enabled); under a manager starts the sender thread.
  ServiceNotifier();
  /// Lets the sender deliver what is pending, waiting a second at most.
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  /// Under a service manager (NOTIFY_SOCKET set).
  [[nodiscard]] bool active() const noexcept { return active_; }
  /// Period of WATCHDOG=1: half of WatchdogSec, as sd_watchdog_enabled(3) advises; 0 when
  /// the unit has no WatchdogSec.
  [[nodiscard]] std::int64_t ping_interval_ns() const noexcept { return ping_interval_ns_; }

  /// READY=1 with a STATUS= line (once; later calls only update the status).
  void ready(const std::string& status);
  /// One main-loop pass at now_ns: WATCHDOG=1 when healthy and a ping is due. An unhealthy
  /// loop sends none, so systemd restarts the service after WatchdogSec. The loop passes at
  /// least once per heartbeat period (at most 1 s), far inside any WatchdogSec of seconds.
  void tick(std::int64_t now_ns, bool healthy);
  /// STATUS=<text> when it differs from the last one (a newer one replaces one not yet sent).
  void status(const std::string& text);
  /// STOPPING=1 before the process ends.
  void stopping();

  /// What the sender thread has still to send (flags coalesce; service_notify.cpp).
  struct Mailbox;

  /// Pings handed to the sender so far (for the tests).
  [[nodiscard]] std::uint64_t pings() const noexcept { return pings_; }

 private:
  void post(const std::function<void(Mailbox&)>& put);

  bool active_ = false;
  bool ready_sent_ = false;
  std::int64_t ping_interval_ns_ = 0;
  std::int64_t last_ping_ns_ = INT64_MIN;
  std::uint64_t pings_ = 0;
  std::string last_status_;
  std::shared_ptr<Mailbox> box_;
  std::thread sender_;
};

}  // namespace vigil::watchdog

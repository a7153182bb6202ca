// sd_notify for vigil-watchdog (service_notify.hpp). sd_notify blocks while the manager's
// socket queue is full (net.unix.max_dgram_qlen datagrams), so it runs on a sender thread:
// the main loop only leaves flags in a mailbox and never waits for the socket.
#include "vigil/watchdog/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdlib>

namespace vigil::watchdog {

struct ServiceNotifier::Mailbox {
  std::mutex m;
  std::condition_variable cv;
  bool ready = false, ping = false, stopping = false, quit = false, done = false;
  std::string ready_status, status;
  bool has_status = false;
};

namespace {

void send_loop(const std::shared_ptr<ServiceNotifier::Mailbox>& box) {
  std::unique_lock lock(box->m);
  for (;;) {
    box->cv.wait(lock, [&] {
      return box->ready || box->ping || box->has_status || box->stopping || box->quit;
    });
    const bool ready = box->ready, ping = box->ping, stopping = box->stopping,
               has_status = box->has_status;
    const std::string ready_status = box->ready_status, status = box->status;
    box->ready = box->ping = box->stopping = box->has_status = false;
    const bool quit = box->quit;
    lock.unlock();
    if (ready) (void)sd_notify(0, ("READY=1\nSTATUS=" + ready_status).c_str());
    if (has_status) (void)sd_notify(0, ("STATUS=" + status).c_str());
    if (ping) (void)sd_notify(0, "WATCHDOG=1");
    if (stopping) (void)sd_notify(0, "STOPPING=1");
    lock.lock();
    if (quit && !box->ready && !box->ping && !box->has_status && !box->stopping) break;
  }
  box->done = true;
  box->cv.notify_all();
}

}  // namespace

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && socket[0] != '\0';
  if (!active_) return;
  std::uint64_t usec = 0;
  // > 0: WatchdogSec is set for this process (WATCHDOG_PID, when present, is ours).
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0)
    ping_interval_ns_ = static_cast<std::int64_t>(usec) * 1000 / 2;
  box_ = std::make_shared<Mailbox>();
  sender_ = std::thread([box = box_] { send_loop(box); });
}

ServiceNotifier::~ServiceNotifier() {
  if (!box_) return;
  std::unique_lock lock(box_->m);
  box_->quit = true;
  box_->cv.notify_all();
  // What is pending goes out if the manager reads within a second; a sender stuck on a full
  // queue must not hold up the exit (it shares only the mailbox, which it owns a share of).
  const bool done = box_->cv.wait_for(lock, std::chrono::seconds(1), [&] { return box_->done; });
  lock.unlock();
  if (done) {
    sender_.join();
  } else {
    sender_.detach();
  }
}

void ServiceNotifier::post(const std::function<void(Mailbox&)>& put) {
  {
    const std::lock_guard lock(box_->m);
    put(*box_);
  }
  box_->cv.notify_all();
}

void ServiceNotifier::ready(const std::string& status) {
  if (!active_) return;
  if (ready_sent_) {
    this->status(status);
    return;
  }
  ready_sent_ = true;
  last_status_ = status;
  post([&](Mailbox& b) {
    b.ready = true;
    b.ready_status = status;
  });
}

void ServiceNotifier::tick(std::int64_t now_ns, bool healthy) {
  if (!active_ || ping_interval_ns_ <= 0 || !healthy) return;
  if (last_ping_ns_ != INT64_MIN && now_ns - last_ping_ns_ < ping_interval_ns_) return;
  last_ping_ns_ = now_ns;
  ++pings_;
  post([](Mailbox& b) { b.ping = true; });
}

void ServiceNotifier::status(const std::string& text) {
  if (!active_ || text == last_status_) return;
  last_status_ = text;
  post([&](Mailbox& b) {
    b.status = text;
    b.has_status = true;
  });
}

void ServiceNotifier::stopping() {
  if (!active_) return;
  post([](Mailbox& b) { b.stopping = true; });
}

}  // namespace vigil::watchdog

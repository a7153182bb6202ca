// ServiceNotifier against a NOTIFY_SOCKET made here (an AF_UNIX datagram socket, as systemd's):
// READY=1 with STATUS, WATCHDOG=1 at half of WATCHDOG_USEC and only while healthy, nothing at
// all outside a service manager.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/watchdog/service_notify.hpp"

namespace {

using vigil::watchdog::ServiceNotifier;

/// A bound datagram socket standing in for systemd's notification socket; sets NOTIFY_SOCKET.
class NotifySocket {
 public:
  explicit NotifySocket(const char* watchdog_usec) {
    dir_ = std::filesystem::temp_directory_path() / ("vigil-notify-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "notify").string();
    std::filesystem::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof addr.sun_path - 1);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    if (watchdog_usec != nullptr) {
      ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
      ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
    } else {
      ::unsetenv("WATCHDOG_USEC");
      ::unsetenv("WATCHDOG_PID");
    }
  }
  ~NotifySocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    if (fd_ >= 0) ::close(fd_);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  [[nodiscard]] bool ok() const { return ok_; }

  /// Every datagram waiting now (none arrive later: sd_notify sends synchronously).
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0) break;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) break;
      out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  std::filesystem::path dir_;
  std::string path_;
  int fd_ = -1;
  bool ok_ = false;
};

constexpr std::int64_t kSecond = 1'000'000'000;

TEST(ServiceNotify, OutsideSystemdDoesNothing) {
  ::unsetenv("NOTIFY_SOCKET");
  ServiceNotifier n;
  EXPECT_FALSE(n.active());
  EXPECT_EQ(n.ping_interval_ns(), 0);
  n.ready("up");
  n.tick(0, true);
  n.status("x");
  n.stopping();
  EXPECT_EQ(n.pings(), 0u);
}

TEST(ServiceNotify, ReadyCarriesStatusAndIsSentOnce) {
  NotifySocket sock(nullptr);
  ASSERT_TRUE(sock.ok());
  ServiceNotifier n;
  ASSERT_TRUE(n.active());
  EXPECT_EQ(n.ping_interval_ns(), 0) << "no WatchdogSec: no pings";
  n.ready("link up on domain 182");
  auto got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "READY=1\nSTATUS=link up on domain 182");
  n.ready("again");  // a second ready only updates the status
  got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "STATUS=again");
  n.status("again");  // unchanged: not sent
  EXPECT_TRUE(sock.drain().empty());
  n.tick(0, true);  // no WatchdogSec
  EXPECT_TRUE(sock.drain().empty());
  n.stopping();
  got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "STOPPING=1");
}

TEST(ServiceNotify, WatchdogPingsAtHalfTheIntervalOnlyWhileHealthy) {
  NotifySocket sock("4000000");  // WatchdogSec=4s
  ASSERT_TRUE(sock.ok());
  ServiceNotifier n;
  ASSERT_TRUE(n.active());
  EXPECT_EQ(n.ping_interval_ns(), 2 * kSecond);
  n.tick(10 * kSecond, true);  // the first pass pings at once
  auto got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");
  n.tick(11 * kSecond, true);  // 1 s later: not due
  EXPECT_TRUE(sock.drain().empty());
  n.tick(12 * kSecond, false);  // due, but unhealthy: nothing
  EXPECT_TRUE(sock.drain().empty());
  n.tick(12 * kSecond + 1, true);  // healthy again: pings
  got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");
  EXPECT_EQ(n.pings(), 2u);
  for (int i = 0; i < 10; ++i) n.tick(20 * kSecond + i * kSecond / 10, false);
  EXPECT_TRUE(sock.drain().empty()) << "a loop that stays unhealthy never pings";
  EXPECT_EQ(n.pings(), 2u);
}

TEST(ServiceNotify, WatchdogOfAnotherProcessIsIgnored) {
  NotifySocket sock("4000000");
  ::setenv("WATCHDOG_PID", std::to_string(::getpid() + 1).c_str(), 1);
  ServiceNotifier n;
  EXPECT_TRUE(n.active());
  EXPECT_EQ(n.ping_interval_ns(), 0) << "WATCHDOG_PID names another process";
}

}  // namespace

// ServiceNotifier against a NOTIFY_SOCKET made here (an AF_UNIX datagram socket, as systemd's):
// READY=1 with STATUS, WATCHDOG=1 at half of WATCHDOG_USEC and only while healthy, nothing at
// all outside a service manager.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "notify_socket.hpp"
#include "vigil/watchdog/service_notify.hpp"

namespace {

using vigil::test::NotifySocket;
using vigil::watchdog::ServiceNotifier;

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

TEST(ServiceNotify, AManagerThatDoesNotReadNeverBlocksTheCaller) {
  NotifySocket sock("4000000");
  ASSERT_TRUE(sock.ok());
  {
    ServiceNotifier n;
    n.ready("r");
    // Far more messages than a socket queue holds (net.unix.max_dgram_qlen, 10 by default),
    // nobody reading: every call returns (a blocking one would hang this test).
    for (int i = 0; i < 200; ++i) {
      n.tick(static_cast<std::int64_t>(i) * 3 * kSecond, true);
      n.status("s" + std::to_string(i));
    }
    EXPECT_EQ(n.pings(), 200u);
  }  // and so does the destructor, with the queue still full
  const auto got = sock.drain();
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.front(), "READY=1\nSTATUS=r");
  // Messages not yet sent coalesce: the newest status is the one that arrives last.
  std::string last_status;
  for (const auto& m : got)
    if (m.rfind("STATUS=", 0) == 0) last_status = m;
  EXPECT_EQ(last_status, "STATUS=s199");
}

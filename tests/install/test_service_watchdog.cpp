// vigil-watchdog under a stand-in service manager: both processes on DDS domain 182, the watchdog
// with NOTIFY_SOCKET (a datagram socket made here) and WATCHDOG_USEC as systemd sets them.
// It must say READY=1 once, then ping WATCHDOG=1 from its loop, report its state in STATUS=
// and end with STOPPING=1 (docs/install.md, "The service watchdog").
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "../hostlink/watchdog/notify_socket.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kDomain = 182;

std::string bin(const std::string& name) {
  const char* dir = std::getenv("VIGIL_BIN_DIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "build/bin") + "/" + name;
}

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

}  // namespace

TEST(ServiceWatchdog, ReadyPingsStatusAndStoppingFromARealRun) {
  const fs::path dir = fs::temp_directory_path() / ("vigil-service-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // NOTIFY_SOCKET and WATCHDOG_USEC for the child, as systemd sets them (WATCHDOG_PID unset:
  // the child's pid is not known here).
  vigil::test::NotifySocket sock("2000000", false);
  ASSERT_TRUE(sock.ok());

  // WatchdogSec=2: a ping every second. The controller outlives the watchdog.
  const std::string d = std::to_string(kDomain);
  const std::string cmd = "env -u CYCLONEDDS_URI -u NOTIFY_SOCKET -u WATCHDOG_USEC " +
                          bin("vigil-controller") + " --domain " + d + " --duration 7 > '" +
                          (dir / "controller.log").string() + "' 2>&1 & env -u CYCLONEDDS_URI " +
                          bin("vigil-watchdog") + " --domain " + d + " --duration 5 --quiet > '" +
                          (dir / "watchdog.log").string() + "' 2>&1; rc=$?; wait; exit $rc";
  // Read while they run, as systemd does: the socket queue holds only net.unix.max_dgram_qlen
  // datagrams (10 by default).
  std::atomic<int> rc{-1};
  std::thread run([&] { rc = sh(cmd); });
  std::vector<std::string> got;
  while (rc.load() < 0) {
    for (auto& m : sock.drain(100)) got.push_back(std::move(m));
  }
  run.join();
  for (auto& m : sock.drain(500)) got.push_back(std::move(m));
  ASSERT_EQ(rc.load(), 0) << "watchdog log in " << dir;
  std::string all;
  for (const auto& m : got) all += "[" + m + "] ";
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.front().rfind("READY=1\nSTATUS=link up on domain " + d, 0), 0u) << all;
  EXPECT_EQ(got.back(), "STOPPING=1") << all;
  int ready = 0, pings = 0, guarding = 0;
  for (const auto& m : got) {
    if (m.find("READY=1") != std::string::npos) ++ready;
    if (m == "WATCHDOG=1") ++pings;
    if (m.rfind("STATUS=guarding: ", 0) == 0) ++guarding;
  }
  EXPECT_EQ(ready, 1) << all;
  // 5 s at one ping per second (the first at once); a loaded machine may lose one to a late sample.
  EXPECT_GE(pings, 4) << all;
  EXPECT_LE(pings, 6) << all;
  EXPECT_GE(guarding, 1) << "the status names what the watchdog guards: " << all;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

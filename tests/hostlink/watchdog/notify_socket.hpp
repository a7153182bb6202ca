// A stand-in for systemd's notification socket: a bound AF_UNIX datagram socket in a temp
// folder, NOTIFY_SOCKET (and WATCHDOG_USEC / WATCHDOG_PID) set for this process and its children.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace vigil::test {

/// A bound datagram socket standing in for systemd's notification socket; sets NOTIFY_SOCKET.
class NotifySocket {
 public:
  /// watchdog_usec: WATCHDOG_USEC, or nullptr for none. for_this_process: WATCHDOG_PID is this
  /// process (a child started later must not see it: for it, false leaves WATCHDOG_PID unset).
  explicit NotifySocket(const char* watchdog_usec, bool for_this_process = true) {
    dir_ = std::filesystem::temp_directory_path() / ("vigil-notify-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "notify").string();
    std::filesystem::remove(path_);
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path_.copy(addr.sun_path, sizeof addr.sun_path - 1);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
    int bytes = 1 << 20;  // room for every message of a run of seconds
    if (ok_) (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &bytes, sizeof bytes);
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    if (watchdog_usec != nullptr) ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
    if (watchdog_usec != nullptr && for_this_process) {
      ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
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

  /// Every datagram that arrives until none has for window_ms (the notifier sends from its own
  /// thread: a message may still be on its way when the call that posted it returns).
  std::vector<std::string> drain(int window_ms = 300) {
    std::vector<std::string> out;
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, window_ms) <= 0) break;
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

}  // namespace vigil::test

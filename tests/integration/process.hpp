// Test helpers for real processes: a guard that always kills its child (also when an assertion
// fails), report and trace readers. Binaries from VIGIL_BIN_DIR, data from VIGIL_SOURCE_DIR.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/test/source_dir.hpp"
#include "vigil/wire/codec.hpp"
#include "vigil/wire/dds.hpp"

namespace vigil::test {

namespace fs = std::filesystem;

inline std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}
inline std::string bin(const std::string& name) {
  return env_or("VIGIL_BIN_DIR", "build/bin") + "/" + name;
}

/// A scratch directory per test process.
inline fs::path scratch(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("vigil_integration_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

/// The files of one controller + watchdog run, in the scratch directory: <tag>_c.json (report),
/// <tag>_c.csv (trace), <tag>_c.log, <tag>_w.json, <tag>_w.log.
struct RunFiles {
  fs::path creport, ctrace, clog, wreport, wlog;
  explicit RunFiles(const std::string& tag)
      : creport(scratch(tag + "_c.json")),
        ctrace(scratch(tag + "_c.csv")),
        clog(scratch(tag + "_c.log")),
        wreport(scratch(tag + "_w.json")),
        wlog(scratch(tag + "_w.log")) {}
};

/// The arguments every test run of an executable starts with: its domain and duration, normal
/// scheduling (--rt-priority 0: SCHED_FIFO processes of parallel tests on a shared 2-core
/// machine end up throttled together, which is worse than plain CFS) and its report; then extra.
inline std::vector<std::string> run_args(int domain, double duration_s, const fs::path& report,
                                         std::vector<std::string> extra) {
  std::vector<std::string> a = {"--domain",      std::to_string(domain),
                                "--duration",    std::to_string(duration_s),
                                "--rt-priority", "0",
                                "--report",      report.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
/// vigil-controller: run_args and extra.
inline std::vector<std::string> controller_args(int domain, double duration_s,
                                                const fs::path& report,
                                                std::vector<std::string> extra = {}) {
  return run_args(domain, duration_s, report, std::move(extra));
}
/// vigil-controller with the run's report and trace.
inline std::vector<std::string> controller_args(int domain, double duration_s, const RunFiles& f,
                                                std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"--trace", f.ctrace.string()});
  return run_args(domain, duration_s, f.creport, std::move(extra));
}
/// vigil-watchdog, --quiet (no live status line in the log), and extra.
inline std::vector<std::string> watchdog_args(int domain, double duration_s, const fs::path& report,
                                              std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), "--quiet");
  return run_args(domain, duration_s, report, std::move(extra));
}

/// One child process; killed (SIGKILL) and reaped on destruction unless it has been waited for.
class Process {
 public:
  Process(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> argv_s{exe};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      ::unsetenv("CYCLONEDDS_URI");  // the shipped loopback configuration, always
      std::vector<char*> argv;
      for (auto& a : argv_s) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      std::_Exit(127);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() { kill_now(); }

  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const {
    if (pid_ > 0 && !done_) ::kill(pid_, sig);
  }
  void kill_now() {
    if (pid_ > 0 && !done_) {
      ::kill(pid_, SIGKILL);
      ::kill(pid_, SIGCONT);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      done_ = true;
      status_ = st;
    }
  }
  /// Waits at most timeout for the exit; kills it past that. Returns the exit code (-1: killed).
  int wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!done_) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        done_ = true;
        status_ = st;
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        kill_now();
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int status_ = 0;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline nlohmann::json read_json(const fs::path& p) {
  const std::string text = slurp(p);
  if (text.empty()) return nlohmann::json::object();
  return nlohmann::json::parse(text, nullptr, false);
}

/// The controller's CSV trace as columns of text.
struct Trace {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  [[nodiscard]] double num(std::size_t row, int c) const {
    return std::stod(rows[row][static_cast<std::size_t>(c)]);
  }
  [[nodiscard]] const std::string& str(std::size_t row, int c) const {
    return rows[row][static_cast<std::size_t>(c)];
  }
};

inline Trace read_trace(const fs::path& p) {
  Trace t;
  std::ifstream in(p);
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> v;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(cell);
    return v;
  };
  if (std::getline(in, line)) t.header = split(line);
  while (std::getline(in, line)) {
    auto r = split(line);
    if (r.size() == t.header.size()) t.rows.push_back(std::move(r));
  }
  return t;
}

inline void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

/// Waits (bounded) until the controller's loop runs: a first RobotState on `domain`, seen by a
/// short-lived reader of our own. The controller's start-up (cell, meshes, ground truth) takes a
/// variable time; fault schedules are timed from here. secure = false for a controller started
/// with --insecure (a secure reader would never match it).
inline bool wait_for_state(std::uint32_t domain, double timeout_s = 30.0, bool secure = true) {
  ::unsetenv("CYCLONEDDS_URI");
  auto conf = vigil::wire::resolve_config("");
  if (!conf) return false;
  // The read-only role: the controller runs with DDS Security by default (docs/security.md).
  auto sec = secure ? vigil::wire::resolve_security({}, vigil::wire::SecurityRole::Viewer)
                    : decltype(vigil::wire::resolve_security(
                          {}, vigil::wire::SecurityRole::Viewer))(vigil::wire::SecurityConfig{});
  if (!sec) return false;
  auto p = vigil::wire::Participant::create(domain, *conf, *sec);
  if (!p) return false;
  auto t = vigil::wire::Topic::create(*p, &vigil_wire_RobotState_desc, vigil::wire::kStateTopic);
  if (!t) return false;
  auto r = vigil::wire::Reader<vigil_wire_RobotState>::create(*p, *t,
                                                              vigil::wire::TopicQos{false, 1, 0});
  if (!r) return false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  vigil_wire_RobotState s{};
  dds_sample_info_t info{};
  while (std::chrono::steady_clock::now() < end) {
    const auto st = r->take(&s, &info, 1);
    if (st.ok() && st.rc > 0 && info.valid_data) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace vigil::test

// Child processes of a scenario run: spawn, signal, wait with a deadline, always reaped.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "vigil/scenario/scenario.hpp"

namespace vigil::scenario {

class Process {
 public:
  Process() = default;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  Process(Process&& o) noexcept;
  Process& operator=(Process&& o) noexcept;
  /// Kills (SIGKILL) and reaps a child that is still running.
  ~Process();

  /// Starts argv[0] with stdout and stderr appended to `log`. The child dies with the
  /// runner (PR_SET_PDEATHSIG), so nothing outlives a crashed or killed runner.
  static Result<Process, ScenarioErr> spawn(const std::vector<std::string>& argv,
                                            const std::filesystem::path& log);
  /// Forks a child that only spins on the CPU (nice 0, no files open, named "vigil-busy")
  /// until it is killed; it too dies with the runner.
  static Result<Process, ScenarioErr> spawn_busy();

  [[nodiscard]] bool running();
  void signal(int sig) noexcept;
  /// Waits up to timeout_s; true once the child has exited (exit_code() is then valid).
  bool wait_for(double timeout_s);
  /// SIGKILL then reap.
  void kill_and_reap() noexcept;
  /// Exit status, or 128 + signal number when killed by a signal; -1 while running.
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }
  [[nodiscard]] bool killed_by_signal() const noexcept { return signaled_; }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }

 private:
  void reap(int status) noexcept;
  pid_t pid_ = -1;
  int exit_code_ = -1;
  bool signaled_ = false;
};

/// N busy processes (a pure CPU spin each, nice 0, named "vigil-busy") that load the machine
/// beside a run. Each dies with the runner (PR_SET_PDEATHSIG); stop() and the destructor kill
/// and reap every one, so none outlives the run.
class BusyLoad {
 public:
  BusyLoad() = default;
  BusyLoad(BusyLoad&&) noexcept = default;
  BusyLoad& operator=(BusyLoad&&) noexcept = default;
  ~BusyLoad() { stop(); }

  /// Starts n spinners (n in 0..kMaxLoadProcesses); on a failed fork none is left running.
  static Result<BusyLoad, ScenarioErr> start(int n);
  /// Kills and reaps all of them.
  void stop() noexcept;
  [[nodiscard]] std::vector<pid_t> pids() const;
  [[nodiscard]] std::size_t size() const noexcept { return procs_.size(); }

 private:
  std::vector<Process> procs_;
};

/// Text of a shell-quoted command line, for logs.
std::string command_line(const std::vector<std::string>& argv);

}  // namespace vigil::scenario

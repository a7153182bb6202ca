// fork/exec child processes with log redirection and guaranteed clean-up.
#include "vigil/scenario/process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <thread>

namespace vigil::scenario {

Process::Process(Process&& o) noexcept
    : pid_(o.pid_), exit_code_(o.exit_code_), signaled_(o.signaled_) {
  o.pid_ = -1;
}

Process& Process::operator=(Process&& o) noexcept {
  if (this != &o) {
    kill_and_reap();
    pid_ = o.pid_;
    exit_code_ = o.exit_code_;
    signaled_ = o.signaled_;
    o.pid_ = -1;
  }
  return *this;
}

Process::~Process() { kill_and_reap(); }

Result<Process, ScenarioErr> Process::spawn(const std::vector<std::string>& argv,
                                            const std::filesystem::path& log) {
  if (argv.empty()) return ScenarioErr{ScenarioError::Io, "empty command"};
  if (::access(argv[0].c_str(), X_OK) != 0)
    return ScenarioErr{ScenarioError::FileNotFound,
                       argv[0] + ": not an executable (build it first: ./vigil build)"};
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return ScenarioErr{ScenarioError::Io, log.string() + ": " + std::strerror(errno)};
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    return ScenarioErr{ScenarioError::Io, std::string("fork: ") + std::strerror(errno)};
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(fd);
  Process p;
  p.pid_ = pid;
  return p;
}

Result<Process, ScenarioErr> Process::spawn_busy() {
  // The child says on this pipe when it is set up (named, niced), so callers see it as such.
  int ready[2];
  if (::pipe2(ready, O_CLOEXEC) != 0)
    return ScenarioErr{ScenarioError::Io,
                       std::string("pipe (busy process): ") + std::strerror(errno)};
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(ready[0]);
    ::close(ready[1]);
    return ScenarioErr{ScenarioError::Io,
                       std::string("fork (busy process): ") + std::strerror(errno)};
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::prctl(PR_SET_NAME, "vigil-busy", 0, 0, 0);
    // Nice 0 whatever the runner's (raising it back needs privilege: then it stays as inherited).
    ::setpriority(PRIO_PROCESS, 0, 0);
    // Hold none of the runner's files open (a pipe held open would keep a reader waiting).
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      ::dup2(devnull, STDIN_FILENO);
      ::dup2(devnull, STDOUT_FILENO);
      ::dup2(devnull, STDERR_FILENO);
    }
    const char ok = 1;
    if (::write(ready[1], &ok, 1) != 1) ::_exit(127);
    ::close_range(3, ~0U, 0);
    volatile std::uint64_t spins = 0;
    for (;;) spins = spins + 1;
  }
  ::close(ready[1]);
  Process p;
  p.pid_ = pid;
  char ok = 0;
  ssize_t n = 0;
  while ((n = ::read(ready[0], &ok, 1)) < 0 && errno == EINTR) {
  }
  ::close(ready[0]);
  if (n != 1)
    return ScenarioErr{ScenarioError::Io,
                       "busy process " + std::to_string(pid) + " died while starting"};
  return p;  // (on the error path p's destructor reaps the child)
}

Result<BusyLoad, ScenarioErr> BusyLoad::start(int n) {
  if (n < 0 || n > kMaxLoadProcesses)
    return ScenarioErr{ScenarioError::Field, "load " + std::to_string(n) + " is out of range [0, " +
                                                 std::to_string(kMaxLoadProcesses) + "]"};
  BusyLoad load;
  for (int i = 0; i < n; ++i) {
    auto p = Process::spawn_busy();
    if (!p) return p.error();  // `load` kills the ones already started
    load.procs_.push_back(std::move(*p));
  }
  return load;
}

void BusyLoad::stop() noexcept {
  for (auto& p : procs_) p.kill_and_reap();
  procs_.clear();
}

std::vector<pid_t> BusyLoad::pids() const {
  std::vector<pid_t> v;
  for (const auto& p : procs_) v.push_back(p.pid());
  return v;
}

void Process::reap(int status) noexcept {
  if (WIFEXITED(status)) {
    exit_code_ = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    exit_code_ = 128 + WTERMSIG(status);
    signaled_ = true;
  } else {
    return;
  }
  pid_ = -1;
}

bool Process::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_)
    reap(status);
  else if (r < 0 && errno == ECHILD)
    pid_ = -1;
  return pid_ > 0;
}

void Process::signal(int sig) noexcept {
  if (pid_ > 0) ::kill(pid_, sig);
}

bool Process::wait_for(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (running()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void Process::kill_and_reap() noexcept {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGCONT);  // a SIGSTOPped child must still die promptly
  ::kill(pid_, SIGKILL);
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  reap(status);
  pid_ = -1;
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    if (!s.empty()) s += ' ';
    const bool plain = !a.empty() && a.find_first_of(" \t'\"$\\;&|<>*?()") == std::string::npos;
    if (plain) {
      s += a;
    } else {
      s += '\'';
      for (char c : a) {
        if (c == '\'')
          s += "'\\''";
        else
          s += c;
      }
      s += '\'';
    }
  }
  return s;
}

}  // namespace vigil::scenario

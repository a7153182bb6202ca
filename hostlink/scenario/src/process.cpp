// fork/exec child processes with log redirection and guaranteed clean-up.
#include "vigil/scenario/process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>

namespace vigil::scenario {

Process::Process(Process&& o) noexcept : pid_(o.pid_), exit_code_(o.exit_code_), signaled_(o.signaled_) { o.pid_ = -1; }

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

Result<Process, ScenarioErr> Process::spawn(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  if (argv.empty()) return ScenarioErr{ScenarioError::Io, "empty command"};
  if (::access(argv[0].c_str(), X_OK) != 0)
    return ScenarioErr{ScenarioError::FileNotFound, argv[0] + ": not an executable (build it first: ./vigil build)"};
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return ScenarioErr{ScenarioError::Io, log.string() + ": " + std::strerror(errno)};
  std::vector<char*> args;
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
  if (r == pid_) reap(status);
  else if (r < 0 && errno == ECHILD) pid_ = -1;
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
        if (c == '\'') s += "'\\''";
        else s += c;
      }
      s += '\'';
    }
  }
  return s;
}

}  // namespace vigil::scenario

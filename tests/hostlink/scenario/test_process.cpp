// Child processes: exit codes, signals, deadlines, nothing left behind.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <fstream>

#include "test_util.hpp"
#include "vigil/scenario/process.hpp"

namespace vs = vigil::scenario;

TEST(Process, ExitCodeAndLog) {
  vs::testing::TempDir d;
  auto p = vs::Process::spawn({"/bin/sh", "-c", "echo hello; exit 3"}, d.path() / "log");
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE(p->wait_for(10.0));
  EXPECT_EQ(p->exit_code(), 3);
  EXPECT_FALSE(p->killed_by_signal());
  EXPECT_EQ(vs::testing::slurp(d.path() / "log"), "hello\n");
}

TEST(Process, DeadlineThenKill) {
  vs::testing::TempDir d;
  auto p = vs::Process::spawn({"/bin/sleep", "30"}, d.path() / "log");
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(p->wait_for(0.05));
  EXPECT_TRUE(p->running());
  const pid_t pid = p->pid();
  p->kill_and_reap();
  EXPECT_FALSE(p->running());
  EXPECT_EQ(p->exit_code(), 128 + SIGKILL);
  EXPECT_NE(::kill(pid, 0), 0);  // reaped: the pid is gone
}

TEST(Process, StoppedChildStillDies) {
  vs::testing::TempDir d;
  pid_t pid = -1;
  {
    auto p = vs::Process::spawn({"/bin/sleep", "30"}, d.path() / "log");
    ASSERT_TRUE(p.ok());
    pid = p->pid();
    p->signal(SIGSTOP);
  }  // destructor kills and reaps
  EXPECT_NE(::kill(pid, 0), 0);
}

TEST(Process, SigintEndsChild) {
  vs::testing::TempDir d;
  auto p = vs::Process::spawn({"/bin/sleep", "30"}, d.path() / "log");
  ASSERT_TRUE(p.ok());
  p->signal(SIGINT);
  ASSERT_TRUE(p->wait_for(10.0));
  EXPECT_EQ(p->exit_code(), 128 + SIGINT);
}

TEST(Process, MissingExecutableIsAClearError) {
  vs::testing::TempDir d;
  auto p = vs::Process::spawn({"/nonexistent/vigil-controller"}, d.path() / "log");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("/nonexistent/vigil-controller"), std::string::npos);
}

TEST(Process, CommandLineQuoting) {
  EXPECT_EQ(vs::command_line({"a", "b c", "it's"}), "a 'b c' 'it'\\''s'");
}

namespace {

/// State letter of /proc/PID/stat ('R', 'S', 'T', 'Z'...), or 0 when the process is gone.
char proc_state(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return 0;
  const auto close = line.rfind(')');
  return close == std::string::npos || close + 2 >= line.size() ? 0 : line[close + 2];
}

std::string proc_comm(pid_t pid) {
  return vs::testing::slurp("/proc/" + std::to_string(pid) + "/comm");
}

}  // namespace

TEST(BusyLoad, SpinnersRunAtNiceZeroAndAreReaped) {
  auto load = vs::BusyLoad::start(2);
  ASSERT_TRUE(load.ok()) << load.error().message;
  const auto pids = load->pids();
  ASSERT_EQ(pids.size(), 2u);
  for (const pid_t p : pids) {
    EXPECT_EQ(proc_comm(p), "vigil-busy\n");
    EXPECT_EQ(proc_state(p), 'R') << p;  // a CPU spin is always running or runnable
    errno = 0;
    EXPECT_EQ(::getpriority(PRIO_PROCESS, static_cast<id_t>(p)), 0);
  }
  load->stop();
  EXPECT_EQ(load->size(), 0u);
  for (const pid_t p : pids) EXPECT_NE(::kill(p, 0), 0) << p << " not reaped";
}

TEST(BusyLoad, DestructorReapsAndZeroStartsNothing) {
  std::vector<pid_t> pids;
  {
    auto load = vs::BusyLoad::start(1);
    ASSERT_TRUE(load.ok());
    pids = load->pids();
  }
  ASSERT_EQ(pids.size(), 1u);
  EXPECT_NE(::kill(pids[0], 0), 0);
  auto none = vs::BusyLoad::start(0);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->size(), 0u);
  EXPECT_FALSE(vs::BusyLoad::start(vigil::kMaxLoadProcesses + 1).ok());
  EXPECT_FALSE(vs::BusyLoad::start(-1).ok());
}

TEST(BusyLoad, SpinnerDiesWithItsParent) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t runner = ::fork();
  ASSERT_GE(runner, 0);
  if (runner == 0) {  // a stand-in runner that dies without cleaning up
    ::close(fds[0]);
    auto load = vs::BusyLoad::start(1);
    const pid_t p = load.ok() ? load->pids()[0] : -1;
    if (::write(fds[1], &p, sizeof p) != sizeof p) ::_exit(2);
    ::_exit(0);
  }
  ::close(fds[1]);
  pid_t spinner = -1;
  ASSERT_EQ(::read(fds[0], &spinner, sizeof spinner), static_cast<ssize_t>(sizeof spinner));
  ::close(fds[0]);
  ASSERT_GT(spinner, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(runner, &status, 0), runner);
  // PR_SET_PDEATHSIG: the orphan is killed (gone, or a zombie until its new parent reaps it).
  char st = 'R';
  for (int i = 0; i < 500 && st != 0 && st != 'Z'; ++i) {
    ::usleep(10000);
    st = proc_state(spinner);
  }
  EXPECT_TRUE(st == 0 || st == 'Z') << "spinner " << spinner << " still in state " << st;
}

// Child processes: exit codes, signals, deadlines, nothing left behind.
#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>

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

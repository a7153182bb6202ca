// The real vigil-controller executable: default program, allocations, determinism, bad input,
// heartbeat script, signals. Binaries come from VIGIL_BIN_DIR, data from VIGIL_SOURCE_DIR.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include "vigil/test/source_dir.hpp"

namespace {

namespace fs = std::filesystem;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}
const std::string kBin = env_or("VIGIL_BIN_DIR", "build/bin") + "/vigil-controller";
const fs::path kSrc = vigil::test::source_dir();
const fs::path kCell = kSrc / "common/cell/reference";
const fs::path kData = kSrc / "tests/data";

struct Run {
  int status = -1;  ///< raw waitpid status
  std::string output;
  [[nodiscard]] bool exited() const { return WIFEXITED(status); }
  [[nodiscard]] int code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

fs::path tmp(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("vigil_sim_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs the controller with args; stdout and stderr together.
Run run(const std::vector<std::string>& args) {
  const fs::path out = tmp("out.txt");
  std::string cmd = "'" + kBin + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >'" + out.string() + "' 2>&1";
  Run r;
  r.status = std::system(cmd.c_str());
  r.output = slurp(out);
  return r;
}

/// Real-time runs must not open the DDS link (no watchdog, no network in tests).
std::vector<std::string> no_network() {
  static const bool has = run({"--help"}).output.find("--no-dds") != std::string::npos;
  return has ? std::vector<std::string>{"--no-dds"} : std::vector<std::string>{};
}

nlohmann::json report(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return nlohmann::json::parse(in);
}

TEST(ControllerExe, HelpExitsZero) {
  const auto r = run({"--help"});
  EXPECT_EQ(r.code(), 0) << r.output;
  EXPECT_NE(r.output.find("--virtual-time"), std::string::npos);
}

TEST(ControllerExe, DefaultProgramCompletesWithoutAllocations) {
  const auto rep = tmp("default.json");
  const auto r = run({"--virtual-time", "--report", rep.string()});
  ASSERT_EQ(r.code(), 0) << r.output;
  const auto j = report(rep);
  EXPECT_TRUE(j["program_completed"].get<bool>()) << j.dump(2);
  EXPECT_EQ(j["heap_allocations_after_init"].get<std::int64_t>(), 0);
  EXPECT_TRUE(j["virtual_time"].get<bool>());
  EXPECT_EQ(j["stop_reason"], "none");
  EXPECT_EQ(j["final_mode"], "AUTO");
  EXPECT_EQ(j["heartbeat_supervision"], "off");
  EXPECT_EQ(j["end_reason"], "done");
  EXPECT_DOUBLE_EQ(j["period_ms"].get<double>(), 16.0);
  EXPECT_EQ(j["overruns"].get<int>(), 0);
  // The obstacles in force are listed: none vanished on the way from params.yaml.
  ASSERT_TRUE(j["native_obstacles"].is_array()) << j.dump(2);
  ASSERT_EQ(j["native_obstacles"].size(), 3u);
  EXPECT_EQ(j["native_obstacles"][0]["name"], "cnc_envelope");
  EXPECT_EQ(j["native_obstacles"][1]["kind"], "cylinder");
  EXPECT_NE(j["params"].get<std::string>().find("params.yaml"), std::string::npos);
  // A realistic tour: between 10 and 20 s of controller time.
  const double s = j["cycles"].get<double>() * 0.016;
  EXPECT_GT(s, 10.0);
  EXPECT_LT(s, 21.0);
  for (const char* k : {"p50", "p99", "p999", "max"}) {
    EXPECT_TRUE(j["wake_latency_us"].contains(k));
    EXPECT_TRUE(j["compute_us"].contains(k));
  }
}

TEST(ControllerExe, BusyProgramAndJogScriptTenThousandCyclesWithoutAllocations) {
  for (const std::vector<std::string>& input :
       {std::vector<std::string>{"--program", (kCell / "programs/scan_loop.prg").string()},
        std::vector<std::string>{"--pendant", (kCell / "pendant/jog_tour.pnd").string()}}) {
    const auto rep = tmp("busy.json");
    auto args = input;
    for (const char* a : {"--virtual-time", "--cycles", "10000", "--report"}) args.emplace_back(a);
    args.push_back(rep.string());
    const auto r = run(args);
    ASSERT_EQ(r.code(), 0) << r.output;
    const auto j = report(rep);
    EXPECT_EQ(j["cycles"].get<int>(), 10000);
    EXPECT_EQ(j["heap_allocations_after_init"].get<std::int64_t>(), 0) << input[1];
  }
}

TEST(ControllerExe, TraceIsBitIdenticalAcrossRuns) {
  const std::vector<std::string> common = {"--virtual-time", "--heartbeat-script",
                                           (kCell / "pendant/heartbeat_gap.hb").string()};
  std::string first;
  for (int i = 0; i < 2; ++i) {
    const auto trace = tmp("trace" + std::to_string(i) + ".csv");
    auto args = common;
    args.push_back("--trace");
    args.push_back(trace.string());
    const auto r = run(args);
    ASSERT_EQ(r.code(), 0) << r.output;
    const std::string t = slurp(trace);
    EXPECT_GT(t.size(), 10000u);
    if (i == 0) {
      first = t;
    } else {
      EXPECT_TRUE(t == first) << "traces differ";
    }
  }
}

TEST(ControllerExe, HeartbeatGapSlowsDownAndRecovers) {
  const auto rep = tmp("hb.json");
  const auto r = run({"--virtual-time", "--heartbeat-script",
                      (kCell / "pendant/heartbeat_gap.hb").string(), "--report", rep.string()});
  ASSERT_EQ(r.code(), 0) << r.output;
  const auto j = report(rep);
  EXPECT_EQ(j["heartbeat_supervision"], "on");
  EXPECT_GE(j["degradations"].get<int>(), 1);
  EXPECT_LT(j["monitor_speed_min"].get<double>(), 100.0);
  EXPECT_GT(j["heartbeats_received"].get<int>(), 100);
  EXPECT_GT(j["heartbeat_age_ms"]["max"].get<double>(), 100.0);
  EXPECT_TRUE(j["program_completed"].get<bool>()) << j.dump(2);
}

TEST(ControllerExe, HeartbeatStopGivesAHeartbeatStop) {
  const auto rep = tmp("hbstop.json");
  const auto r = run({"--virtual-time", "--heartbeat-script",
                      (kCell / "pendant/heartbeat_stop.hb").string(), "--report", rep.string()});
  ASSERT_EQ(r.code(), 0) << r.output;
  const auto j = report(rep);
  EXPECT_NE(j["stop_reason"].get<std::string>().find("heartbeat"), std::string::npos) << j.dump(2);
  EXPECT_FALSE(j["program_completed"].get<bool>());
  EXPECT_DOUBLE_EQ(j["monitor_speed_min"].get<double>(), 0.0);
  EXPECT_FALSE(j["heartbeat_loss_to_standstill_ms"].is_null());
}

TEST(ControllerExe, BadInputExitsNonZeroWithMessage) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::string d = kData.string();
  const std::vector<Case> cases = {
      {{"--params", d + "/params/malformed.yaml"}, "malformed.yaml:"},
      {{"--params", d + "/params/unknown_key.yaml"}, "unknown_key.yaml:3:3: controller.cylce_ms"},
      {{"--params", d + "/params/late_after_lost.yaml"},
       "late_after_lost.yaml:3:3: heartbeat.lost_ms"},
      {{"--params", d + "/params/unknown_section.yaml"}, "unknown_section.yaml:3:1: watchdogg"},
      {{"--params", d + "/params/negative_size.yaml"}, "native_obstacles[0].size_mm"},
      {{"--params", d + "/params/nonexistent.yaml"}, "nonexistent.yaml"},
      // Not a params file: an error, never "every default" without the native obstacles.
      {{"--params", d + "/params"}, "/params: is a directory, expected a regular file"},
      {{"--params", d + "/params/empty.yaml"}, "empty.yaml: the parameter file is empty"},
      {{"--params", "/dev/zero"}, "/dev/zero: is a character device"},
      {{"--params", d + "/params/publish_500.yaml"},
       "publish_500.yaml:2:3: link.publish_every_cycles"},
      {{"--program", "/dev/urandom"}, "/dev/urandom: is a character device"},
      {{"--pendant", d + "/pendant"}, "is a directory"},
      {{"--heartbeat-script", "/dev/zero"}, "/dev/zero: is a character device"},
      {{"--program", d + "/programs/unknown_instruction.prg"}, "unknown_instruction.prg:4:"},
      {{"--program", d + "/programs/joint_out_of_range.prg"}, "joint_out_of_range.prg:2:"},
      {{"--program", d + "/programs/moves_to_joint_target.prg"}, "moves_to_joint_target.prg:1:"},
      {{"--program", d + "/programs/unreachable.prg"}, "unreachable.prg:1:"},
      {{"--program", d + "/programs/unbalanced.prg"}, "unbalanced.prg:1:"},
      {{"--program", d + "/programs/binary.prg"}, "binary.prg:1:"},
      {{"--program", d + "/programs/nonexistent.prg"}, "nonexistent.prg"},
      {{"--pendant", d + "/pendant/bad_joint.pnd"}, "bad_joint.pnd:2:"},
      {{"--pendant", d + "/pendant/time_backwards.pnd"}, "time_backwards.pnd:2:"},
      {{"--pendant", d + "/pendant/bad_axis.pnd"}, "bad_axis.pnd:2:"},
      {{"--cell", d + "/params/bad_cell"}, "cell"},
      {{"--cell", d + "/params/bad_urdf_cell"}, "cell"},
      {{"--cell", d + "/nonexistent_cell"}, "cell"},
      {{"--heartbeat-script", d + "/pendant/bad_joint.pnd"}, "bad_joint.pnd:1:"},
      {{"--bogus"}, "--bogus"},
      {{"--duration", "-3"}, "--duration"},
      {{"--cycles", "many"}, "--cycles"},
      {{"--report"}, "--report"},
      {{"--trace", "/nonexistent/dir/t.csv", "--cycles", "3"}, "t.csv"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"--virtual-time"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const auto r = run(args);
    EXPECT_TRUE(r.exited()) << "crashed: " << c.args[0] << " " << r.output;
    EXPECT_NE(r.code(), 0) << c.args[0] << (c.args.size() > 1 ? " " + c.args[1] : "");
    EXPECT_NE(r.output.find(c.needle), std::string::npos)
        << "expected '" << c.needle << "' in: " << r.output;
    EXPECT_NE(r.output.find("vigil-controller:"), std::string::npos) << r.output;
  }
}

TEST(ControllerExe, CellFolderWithoutParamsIsAnError) {
  // As in vigil-watchdog and vigil-check: no built-in defaults (they have no native obstacles).
  const auto cell = tmp("cell_without_params");
  fs::create_directories(cell);
  const fs::path ref = kSrc / "common/cell/reference";
  fs::copy_file(ref / "cell.urdf", cell / "cell.urdf", fs::copy_options::overwrite_existing);
  fs::copy_file(ref / "cell.srdf", cell / "cell.srdf", fs::copy_options::overwrite_existing);
  std::error_code ec;
  fs::create_directory_symlink(ref / "meshes", cell / "meshes", ec);
  const auto r = run({"--virtual-time", "--cell", cell.string(), "--program",
                      (ref / "programs/default.prg").string()});
  EXPECT_TRUE(r.exited()) << r.output;
  EXPECT_NE(r.code(), 0) << r.output;
  EXPECT_NE(r.output.find((cell / "params.yaml").string() + ": cannot open"), std::string::npos)
      << r.output;
}

TEST(ControllerExe, SigtermShutsDownCleanlyInRealTime) {
  const auto rep = tmp("sigterm.json");
  fs::remove(rep);
  const std::vector<std::string> extra = no_network();  // before fork: it runs the binary
  const fs::path out = tmp("sigterm_out.txt");          // before fork: named after our pid
  fs::remove(out);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(out.c_str(), "w", stdout);
    std::freopen(out.c_str(), "a", stderr);
    ::execl(kBin.c_str(), kBin.c_str(), "--report", rep.string().c_str(), "--rt-priority", "0",
            extra.empty() ? static_cast<char*>(nullptr) : extra[0].c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Wait until the loop runs (its real-time line is printed just before), at most 30 s.
  for (int i = 0; i < 300 && slurp(out).find("real-time") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal instead of shutting down";
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const auto j = report(rep);
  EXPECT_EQ(j["end_reason"], "signal");
  EXPECT_FALSE(j["virtual_time"].get<bool>());
  // (cycles > 0 is likely but not asserted: a loaded machine may not schedule the loop in time)
  EXPECT_EQ(j["wake_latency_us"]["count"].get<std::uint64_t>(), j["cycles"].get<std::uint64_t>());
}

TEST(ControllerExe, DurationBoundsARealTimeRun) {
  const auto rep = tmp("duration.json");
  auto args = no_network();
  for (const char* a : {"--duration", "0.32", "--rt-priority", "0", "--report"})
    args.emplace_back(a);
  args.push_back(rep.string());
  const auto r = run(args);
  ASSERT_EQ(r.code(), 0) << r.output;
  const auto j = report(rep);
  EXPECT_EQ(j["end_reason"], "duration");
  // 20 deadlines in 0.32 s; after an overrun on a loaded machine the skip-ahead may jump past
  // the bound, so executed + skipped deadlines cover at least 20.
  EXPECT_LE(j["cycles"].get<int>(), 20);
  EXPECT_GE(j["cycles"].get<int>() + j["skipped_cycles"].get<int>(), 20);
  if (j["overruns"].get<int>() == 0) {
    EXPECT_EQ(j["cycles"].get<int>(), 20);
  }
}

}  // namespace

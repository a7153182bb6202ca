// docs/cli.md, checked for every executable: --help on stdout with exit 0 and no side effect,
// one line on stderr with exit 2 for a bad option or value, 3 for a bad input file, the strict
// number parser on command lines.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include "vigil/test/source_dir.hpp"

namespace {

namespace fs = std::filesystem;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}
const std::string kBin = env_or("VIGIL_BIN_DIR", "build/bin");
const fs::path kSrc = vigil::test::source_dir();

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("vigil_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

struct Run {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `command` (a shell command line) in the scratch folder, with stdout and stderr apart.
Run run(const std::string& command) {
  const fs::path d = scratch();
  const std::string line =
      "cd '" + d.string() + "' && " + command + " > out.txt 2> err.txt < /dev/null";
  const int st = std::system(line.c_str());
  Run r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(d / "out.txt");
  r.err = slurp(d / "err.txt");
  return r;
}
std::string exe(const std::string& name) { return kBin + "/" + name; }

std::size_t lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void expect_help(const std::string& command) {
  const auto r = run(command);
  EXPECT_EQ(r.code, 0) << command << "\n" << r.err;
  EXPECT_NE(r.out.find("usage"), std::string::npos) << command << ": no usage on stdout\n" << r.out;
  EXPECT_TRUE(r.err.empty()) << command << ": stderr not empty\n" << r.err;
}

void expect_bad_option(const std::string& command, const std::string& names) {
  const auto r = run(command);
  EXPECT_EQ(r.code, 2) << command << "\n" << r.err;
  EXPECT_EQ(lines(r.err), 1U) << command << ": expected one line on stderr\n" << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos)
      << command << ": stderr does not name " << names << "\n"
      << r.err;
  const auto first = r.err.find("see ");
  if (first != std::string::npos) {
    EXPECT_EQ(r.err.find("see ", first + 1), std::string::npos) << "repeated hint: " << r.err;
  }
  EXPECT_TRUE(r.out.empty()) << command << ": stdout not empty\n" << r.out;
}

TEST(Cli, HelpGoesToStdoutAndExitsZeroEverywhere) {
  for (const char* name :
       {"vigil-controller", "vigil-watchdog", "vigil-watchdog-impaired", "vigil-check",
        "vigil-plan", "vigil-scenario", "vigil-cellgen", "vigil-view"}) {
    expect_help(exe(name) + " --help");
    expect_help(exe(name) + " -h");
  }
  expect_help(exe("vigil-check") + " program --help");
  expect_help(exe("vigil-check") + " clearance --help");
  expect_help(exe("vigil-scenario") + " run --help");
  expect_help(exe("vigil-scenario") + " battery --help");
}

TEST(Cli, HelpHasNoSideEffect) {
  const fs::path d = scratch();
  fs::remove_all(d / "--help");
  expect_help(exe("vigil-cellgen") + " --help");
  EXPECT_FALSE(fs::exists(d / "--help")) << "vigil-cellgen --help wrote files";
  EXPECT_FALSE(fs::exists(d / "--help" / "link1.stl"));
  fs::remove(d / "plan.prg");
  expect_help(exe("vigil-plan") + " --help");
  EXPECT_FALSE(fs::exists(d / "plan.prg"));
  // ./vigil demo --help prints the script's usage: no build, no demo.
  const auto demo = run("'" + (kSrc / "vigil").string() + "' demo --help");
  EXPECT_EQ(demo.code, 0) << demo.err;
  EXPECT_NE(demo.out.find("usage: ./vigil"), std::string::npos) << demo.out;
  EXPECT_EQ(demo.out.find("== vigil-controller"), std::string::npos) << "the demo ran:\n"
                                                                     << demo.out;
  EXPECT_TRUE(demo.err.empty()) << demo.err;
}

TEST(Cli, ABadOptionExitsTwoWithOneLineNamingIt) {
  for (const char* name : {"vigil-controller", "vigil-watchdog", "vigil-watchdog-impaired",
                           "vigil-plan", "vigil-scenario", "vigil-view"}) {
    expect_bad_option(exe(name) + " --no-such-option", "--no-such-option");
  }
  expect_bad_option(exe("vigil-view") + " --port 65536", "--port");
  expect_bad_option(exe("vigil-view") + " --link-loss 0.5", "--link-loss");
  expect_bad_option(exe("vigil-check") + " clearance --no-such-option", "--no-such-option");
  expect_bad_option(exe("vigil-check") + " program x.prg --no-such-option", "--no-such-option");
  expect_bad_option(exe("vigil-cellgen") + " --no-such-option", "option");
  expect_bad_option(exe("vigil-check") + " clearance --margin 0.01", "--margin-mm");
  const auto v = run("'" + (kSrc / "vigil").string() + "' no-such-command");
  EXPECT_EQ(v.code, 2);
  EXPECT_EQ(lines(v.err), 1U) << v.err;
}

TEST(Cli, NumbersAreParsedStrictlyAndTheOptionIsNamed) {
  expect_bad_option(exe("vigil-controller") + " --virtual-time --cycles 99999999999999999999999",
                    "--cycles");
  expect_bad_option(exe("vigil-controller") + " --virtual-time --cycles -5", "--cycles");
  expect_bad_option(exe("vigil-controller") + " --virtual-time --duration 1e400", "--duration");
  expect_bad_option(exe("vigil-controller") + " --virtual-time --duration nan", "--duration");
  expect_bad_option(exe("vigil-controller") + " --rt-priority 0x10", "--rt-priority");
  expect_bad_option(exe("vigil-controller") + " --link-seed -5", "--link-seed");
  expect_bad_option(exe("vigil-controller") + " --domain 231", "--domain");
  expect_bad_option(exe("vigil-watchdog-impaired") + " --link-seed -5", "--link-seed");
  expect_bad_option(exe("vigil-watchdog") + " --duration 5s", "--duration");
  expect_bad_option(exe("vigil-watchdog") + " --rt-priority 1.5", "--rt-priority");
  expect_bad_option(exe("vigil-watchdog-impaired") + " --link-loss 2", "--link-loss");
  expect_bad_option(exe("vigil-plan") + " --quiet --passes 3x", "--passes");
  expect_bad_option(exe("vigil-plan") + " --quiet --rows 99999999999999999999", "--rows");
  // Options keep the planner: key's range (a map of a million rows used to be built).
  expect_bad_option(exe("vigil-plan") + " --quiet --rows 1000000",
                    "--rows 1000000: out of range (expected an integer in [8, 7200])");
  expect_bad_option(exe("vigil-plan") + " --quiet --passes 1000000", "--passes");
  expect_bad_option(exe("vigil-plan") + " --quiet --part-radius 1e300", "--part-radius");
  expect_bad_option(exe("vigil-plan") + " --quiet --substeps 100000", "--substeps");
  expect_bad_option(exe("vigil-scenario") + " list --domain -1", "--domain");
  expect_bad_option(exe("vigil-check") + " clearance --margin-mm inf", "--margin-mm");
  expect_bad_option(exe("vigil-check") + " clearance --fail-below-mm 0x1p3", "--fail-below-mm");
  expect_bad_option(exe("vigil-check") + " clearance --joints 0,0,0,0,0,0,abc", "--joints");
  expect_bad_option(exe("vigil-check") + " program x.prg --var speed_pct=1e999", "--var");
}

// vigil-plan's planner options, one of each group (scan, map and planner, constraints): each
// reaches its check; an option that went unchecked would start a plan instead of exiting 2.
TEST(Cli, PlannerOptionsAreCheckedInEachGroup) {
  const std::string plan = exe("vigil-plan") + " --quiet";
  expect_bad_option(plan + " --pattern spiral", "--pattern: 'spiral' is not grid");
  expect_bad_option(plan + " --grid-size 0 0.1", "--grid-size must be > 0");
  expect_bad_option(plan + " --elevation 40 10", "--elevation: min above max");
  expect_bad_option(plan + " --roll 1e9", "--roll");
  expect_bad_option(plan + " --table-speed 0", "--table-speed must be > 0");
  expect_bad_option(plan + " --branch 8", "--branch");
  expect_bad_option(plan + " --start-stride 0", "--start-stride");
  expect_bad_option(plan + " --k-f -1", "--k-f");
  expect_bad_option(plan + " --gamma-joint 101", "--gamma-joint");
  expect_bad_option(plan + " --gamma-collision x", "--gamma-collision");
  expect_bad_option(plan + " --combine max", "--combine: 'max' is not product or min");
}

TEST(Cli, PoseAndJointMagnitudesAreBounded) {
  // Checked before any mesh is read: the mesh files need not exist.
  const std::string meshes = " --mesh-a a.stl --mesh-b b.stl";
  expect_bad_option(exe("vigil-check") + " clearance" + meshes + " --pose-a 1e37,0,0,0,0,0",
                    "--pose-a: x = 1e+37 m is beyond kMaxCoordinateM = 100 m");
  expect_bad_option(exe("vigil-check") + " clearance" + meshes + " --pose-b 0,0,-101,0,0,0",
                    "--pose-b: z = -101 m is beyond kMaxCoordinateM");
  expect_bad_option(exe("vigil-check") + " clearance" + meshes + " --pose-b 0,0,0,0,0,1e300",
                    "--pose-b: yaw = 1e+300 deg is beyond kMaxAngleDeg = 720 deg");
  expect_bad_option(exe("vigil-check") + " clearance --joints 0,0,0,0,0,0,1e12",
                    "--joints: value 7 = 1e+12 deg is beyond kMaxAngleDeg");
}

TEST(Cli, ABadInputFileExitsThreeEverywhere) {
  const fs::path d = scratch() / "badcell";
  fs::create_directories(d);
  {
    std::ofstream f(d / "cell.urdf");
    f << "<robot name='x'><link name='a'></robot>\n";  // not XML
  }
  const std::string cell = " --cell '" + d.string() + "'";
  for (const std::string& cmd :
       {exe("vigil-controller") + " --virtual-time --cycles 1" + cell,
        exe("vigil-watchdog") + " --duration 0.1" + cell, exe("vigil-check") + " clearance" + cell,
        exe("vigil-plan") + " --quiet" + cell}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.code, 3) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find("cell.urdf"), std::string::npos) << cmd << "\n" << r.err;
  }
  const fs::path prg = kSrc / "common/cell/reference/programs/default.prg";
  const auto p = run(exe("vigil-check") + " program '" + prg.string() + "'" + cell);
  EXPECT_EQ(p.code, 3) << p.err;
  {
    std::ofstream f(d / "broken-scenario.yaml");
    f << "name: [unclosed\n";
  }
  const auto s =
      run(exe("vigil-scenario") + " list '" + (d / "broken-scenario.yaml").string() + "'");
  EXPECT_EQ(s.code, 3) << s.err;
  const auto m = run(exe("vigil-controller") + " --virtual-time --program /nonexistent/x.prg");
  EXPECT_EQ(m.code, 3) << m.err;
}

TEST(Cli, AParamsFileIsRefusedTheSameWayEverywhere) {
  // An unknown key in controller: (vigil-plan used to skip it with its own reader).
  const fs::path f = scratch() / "unknown-controller-key.yaml";
  {
    std::ofstream o(f);
    o << "controller:\n  cycle_ms: 16\n  cylce_ms: 16\n";
  }
  const std::string params = " --params '" + f.string() + "'";
  const std::string where = f.string() + ":3:3: controller.cylce_ms: unknown key";
  const fs::path prg = kSrc / "common/cell/reference/programs/default.prg";
  for (const std::string& cmd : {exe("vigil-controller") + " --virtual-time --cycles 1" + params,
                                 exe("vigil-watchdog") + " --duration 0.1" + params,
                                 exe("vigil-check") + " clearance" + params,
                                 exe("vigil-check") + " program '" + prg.string() + "'" + params,
                                 exe("vigil-plan") + " --quiet" + params}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.code, 3) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << cmd << "\n" << r.err;
  }
}

TEST(Cli, AHomePoseInCollisionIsRefusedAtLoad) {
  // A copy of the reference cell with a fixed box where the arm's shoulder is at home.
  const fs::path d = scratch() / "homecollides";
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy(kSrc / "common/cell/reference", d, fs::copy_options::recursive);
  {
    std::string urdf = slurp(d / "cell.urdf");
    urdf.insert(urdf.rfind("</robot>"),
                "  <link name=\"fixture\"><collision><origin xyz=\"0 0 0.45\"/>"
                "<geometry><box size=\"0.3 0.3 0.3\"/></geometry></collision></link>\n"
                "  <joint name=\"world_fixture\" type=\"fixed\"><parent link=\"world\"/>"
                "<child link=\"fixture\"/></joint>\n");
    std::ofstream(d / "cell.urdf", std::ios::trunc) << urdf;
  }
  const std::string cell = " --cell '" + d.string() + "'";
  // The controller: its start pose (no initial_joints_deg in the file: the SRDF home).
  const auto c = run(exe("vigil-controller") + " --virtual-time --no-dds --cycles 1" + cell);
  EXPECT_EQ(c.code, 3) << c.err;
  EXPECT_NE(c.err.find(d.string() +
                       ": the start pose (controller.initial_joints_deg, else the SRDF home) is in "
                       "collision: "),
            std::string::npos)
      << c.err;
  EXPECT_NE(c.err.find("fixture"), std::string::npos) << "the pair is not named:\n" << c.err;
  // The watchdog: the SRDF home, before any link is set up.
  const auto w = run(exe("vigil-watchdog") + " --duration 0.1" + cell);
  EXPECT_EQ(w.code, 3) << w.err;
  EXPECT_NE(w.err.find((d / "cell.srdf").string() + ": the home pose is in collision: "),
            std::string::npos)
      << w.err;
  EXPECT_NE(w.err.find("fixture"), std::string::npos) << "the pair is not named:\n" << w.err;
  // The reference cell itself loads (the box is what makes the difference).
  const auto ok = run(exe("vigil-controller") + " --virtual-time --no-dds --cycles 1");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(Cli, JsonTakesAFileOrDashForStdout) {
  const fs::path f = scratch() / "clearance.json";
  fs::remove(f);
  const auto file = run(exe("vigil-check") + " clearance --json '" + f.string() + "'");
  EXPECT_EQ(file.code, 0) << file.err;
  EXPECT_NE(slurp(f).find("\"min_clearance_m\""), std::string::npos);
  EXPECT_NE(file.out.find("min clearance:"), std::string::npos)
      << "text output expected beside --json FILE";
  const auto dash = run(exe("vigil-check") + " clearance --json -");
  EXPECT_EQ(dash.code, 0) << dash.err;
  EXPECT_EQ(dash.out.rfind("{", 0), 0U) << dash.out;
  EXPECT_NE(dash.out.find("\"cell_fingerprint\""), std::string::npos);
  expect_bad_option(exe("vigil-check") + " clearance --json", "--json");
}

// Link impairment is the harness's (docs/link.md, "Link impairment"): the product watchdog
// refuses the --link-* flags with one line naming the harness build, which takes them. Both run
// briefly alone on DDS domain 186 and report the same link fields ("impairment" "none" and zero
// fault counters without faults).
TEST(Cli, TheProductWatchdogRefusesTheLinkFlagsAndTheHarnessBuildTakesThem) {
  expect_bad_option(exe("vigil-watchdog") + " --link-loss 0.5", "--link-loss");
  const auto refused = run(exe("vigil-watchdog") + " --link-loss 0.5");
  EXPECT_NE(refused.err.find("vigil-watchdog-impaired"), std::string::npos) << refused.err;
  expect_bad_option(exe("vigil-watchdog") + " --link-seed=3", "--link-seed");
  EXPECT_EQ(run(exe("vigil-watchdog") + " --help").out.find("--link-"), std::string::npos);
  const auto help = run(exe("vigil-watchdog-impaired") + " --help");
  EXPECT_NE(help.out.find("usage: vigil-watchdog-impaired"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--link-loss P"), std::string::npos) << help.out;

  const fs::path d = scratch();
  const std::string common = " --domain 186 --duration 0.5 --quiet --rt-priority 0 --report ";
  const auto product = run(exe("vigil-watchdog") + common + "'" + (d / "p.json").string() + "'");
  ASSERT_EQ(product.code, 0) << product.err;
  const std::string pj = slurp(d / "p.json");
  EXPECT_NE(pj.find("\"impairment\": \"none\""), std::string::npos) << pj;
  EXPECT_NE(pj.find("\"outage_dropped\": 0"), std::string::npos) << pj;
  const auto harness = run(exe("vigil-watchdog-impaired") + common + "'" + (d / "h.json").string() +
                           "' --link-loss 0.5 --link-seed 3");
  ASSERT_EQ(harness.code, 0) << harness.err;
  const std::string hj = slurp(d / "h.json");
  EXPECT_NE(hj.find("loss 0.5 (burst 1)"), std::string::npos) << hj;
  EXPECT_NE(hj.find("seed 3"), std::string::npos) << hj;
  EXPECT_NE(hj.find("\"outage_dropped\": 0"), std::string::npos) << hj;
  // Without flags the harness build is the product's link: no model, "none".
  const auto clean =
      run(exe("vigil-watchdog-impaired") + common + "'" + (d / "c.json").string() + "'");
  ASSERT_EQ(clean.code, 0) << clean.err;
  EXPECT_NE(slurp(d / "c.json").find("\"impairment\": \"none\""), std::string::npos);
}

}  // namespace

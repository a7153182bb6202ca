// The hostile inputs of issue 12, run against the built executables (docs/fuzzing.md,
// "Hostile inputs"): each must end with a non-zero exit and an error naming the file or the
// limit, never a crash (134, 139), never a hang (timeout's 124). Prints one table row per case.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../integration/process.hpp"

namespace {

namespace fs = std::filesystem;
using vigil::test::env_or;

const std::string kBin = env_or("VIGIL_BIN_DIR", "build/bin");
const fs::path kSrc = vigil::test::source_dir();
// A hang detector, not a speed assertion: every case fails in well under a second alone.
const std::string kTimeoutS = env_or("VIGIL_HOSTILE_TIMEOUT_S", "5");

const fs::path& scratch() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("vigil_hostile_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

/// Removes the scratch folder (its inputs are about 100 MB) when every test has run.
class RemoveScratch : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveScratch =
    ::testing::AddGlobalTestEnvironment(new RemoveScratch);

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string exe(const std::string& name) { return q(fs::path(kBin) / name); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

/// The first stderr line holding `expect`, else the first line.
std::string error_line(const std::string& err, const std::string& expect) {
  std::istringstream in(err);
  std::string line, first;
  while (std::getline(in, line)) {
    if (first.empty()) first = line;
    if (line.find(expect) != std::string::npos) return line;
  }
  return first;
}

/// CPU seconds (user + system) of the waited-for children so far.
double children_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Runs `command` under `timeout`, stdin from /dev/null, and checks the outcome: a non-zero
/// exit that is no crash and no timeout, and `expect` in what it printed (vigil-scenario run
/// reports a run that could not start on stdout, with its verdict). Prints a table row: the
/// case, the exit code, wall and CPU seconds, the error line.
void expect_refused(const std::string& name, const std::string& command,
                    const std::string& expect) {
  static int n = 0;
  const fs::path out = scratch() / ("case-" + std::to_string(++n) + ".txt");
  const std::string line = "cd " + q(scratch()) + " && timeout -k 2 " + kTimeoutS + " " + command +
                           " > " + q(out) + " 2>&1 < /dev/null";
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = children_cpu_s();
  const int st = std::system(line.c_str());
  const double cpu = children_cpu_s() - cpu0;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  const std::string text = slurp(out);
  std::string shown = error_line(text, expect);
  if (shown.size() > 240) shown = shown.substr(0, 240) + "...";
  std::printf("| %s | %d | %.2f | %.2f | %s |\n", name.c_str(), code, s, cpu, shown.c_str());
  std::fflush(stdout);
  EXPECT_NE(code, 0) << name << ": accepted\n" << command;
  EXPECT_NE(code, 124) << name << ": hang (killed after " << kTimeoutS << " s)\n" << command;
  EXPECT_NE(code, 137) << name << ": hang (killed after " << kTimeoutS << " s)\n" << command;
  EXPECT_NE(code, 134) << name << ": abort\n" << command << "\n" << text;
  EXPECT_NE(code, 139) << name << ": segmentation fault\n" << command << "\n" << text;
  EXPECT_NE(text.find(expect), std::string::npos)
      << name << ": stderr does not name '" << expect << "'\n"
      << text;
}

std::string repeat(const std::string& s, std::size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

/// A scenario in its own folder whose program is `program_file` (a template).
fs::path scenario_for(const std::string& name, const fs::path& program_file) {
  const fs::path d = scratch() / ("scenario-" + name);
  fs::create_directories(d);
  fs::copy_file(program_file, d / "program.prg", fs::copy_options::overwrite_existing);
  write(d / (name + ".yaml"),
        "description: \"hostile template\"\nprogram: program.prg\nduration_s: 1\n"
        "expect: {danger: false}\n");
  return d / (name + ".yaml");
}

/// vigil-scenario run, in virtual time where it could run at all; a private domain (183).
std::string scenario_run(const fs::path& yaml) {
  return exe("vigil-scenario") + " run " + q(yaml) + " --domain 183 --no-watchdog --out " +
         q(scratch() / "runs");
}

// ---- Templates ------------------------------------------------------------------------

TEST(HostileInputs, DeeplyNestedTemplates) {
  const fs::path parens = scratch() / "parens30000.prg";
  write(parens, "SPEED {{" + repeat("(", 30000) + "1" + repeat(")", 30000) + "}}\n");
  const fs::path abs = scratch() / "abs100000.prg";
  write(abs, "SPEED {{" + repeat("abs(", 100000) + "1" + repeat(")", 100000) + "}}\n");
  const fs::path terms = scratch() / "terms1000000.prg";
  write(terms, "SPEED {{1" + repeat("+1", 999999) + "}}\n");
  // Just under the file limit: the expression itself must be refused, not the file.
  const fs::path terms_in_file = scratch() / "terms400000.prg";
  write(terms_in_file, "SPEED {{1" + repeat("+1", 399999) + "}}\n");
  const fs::path parens_short = scratch() / "parens2000.prg";
  write(parens_short, "SPEED {{" + repeat("(", 2000) + "1" + repeat(")", 2000) + "}}\n");

  expect_refused("check program: 30,000 nested (", exe("vigil-check") + " program " + q(parens),
                 "parens30000.prg:1");
  expect_refused("check program: 100,000 nested abs(", exe("vigil-check") + " program " + q(abs),
                 "abs100000.prg:1");
  expect_refused("check program: 2,000 nested ( (4 KB)",
                 exe("vigil-check") + " program " + q(parens_short), "kMaxExpressionDepth");
  expect_refused("check program: 1,000,000-term expression (2 MB)",
                 exe("vigil-check") + " program " + q(terms), "terms1000000.prg");
  expect_refused("check program: 400,000-term expression (800 KB)",
                 exe("vigil-check") + " program " + q(terms_in_file), "kMaxExpressionChars");
  expect_refused("scenario run: 30,000 nested (", scenario_run(scenario_for("parens", parens)),
                 "program.prg:1");
  expect_refused("scenario run: 100,000 nested abs(", scenario_run(scenario_for("abs", abs)),
                 "program.prg:1");
  expect_refused("scenario run: 2,000 nested (",
                 scenario_run(scenario_for("parens-short", parens_short)), "kMaxExpressionDepth");
}

// ---- Parameter files --------------------------------------------------------------------

TEST(HostileInputs, HugeAndMissingParams) {
  const fs::path big = scratch() / "planner-16M.yaml";
  {
    std::ofstream o(big, std::ios::binary | std::ios::trunc);
    o << "controller:\n  cycle_ms: 16\nplanner:\n  rows: [";
    const std::string chunk = repeat("0,0,", 1024);
    for (std::size_t i = 0; i < (16u << 20) / 2048; ++i) o << chunk;  // 16 M items, 32 MB
    o << "0]\n";
  }
  ASSERT_GT(fs::file_size(big), 32u << 20);
  const fs::path nodes = scratch() / "planner-500k.yaml";  // under the file limit: the node limit
  write(nodes, "controller:\n  cycle_ms: 16\nplanner:\n  rows: [" + repeat("0,", 500000) + "0]\n");
  const fs::path empty = scratch() / "empty.yaml";
  write(empty, "");
  const fs::path comments = scratch() / "comments.yaml";
  write(comments, "# nothing but a comment\n");
  const fs::path dir = scratch() / "params-dir";
  fs::create_directories(dir);
  const fs::path publish = kSrc / "tests/data/params/publish_500.yaml";
  const fs::path unknown = scratch() / "unknown-controller-key.yaml";
  write(unknown, "controller:\n  cycle_ms: 16\n  cylce_ms: 16\n");

  const std::string controller =
      exe("vigil-controller") + " --virtual-time --no-dds --cycles 1 --params ";
  const std::string watchdog = exe("vigil-watchdog") + " --domain 183 --duration 0.1 --params ";
  const std::string check = exe("vigil-check") + " clearance --params ";
  expect_refused("controller: 16 M-item planner: list (32 MB)", controller + q(big),
                 "kMaxParamsFileBytes");
  expect_refused("watchdog: 16 M-item planner: list (32 MB)", watchdog + q(big),
                 "kMaxParamsFileBytes");
  expect_refused("plan: 16 M-item planner: list (32 MB)",
                 exe("vigil-plan") + " --quiet --params " + q(big), "kMaxParamsFileBytes");
  expect_refused("controller: 500 k-item planner: list (1 MB)", controller + q(nodes),
                 "kMaxYamlNodes");
  expect_refused("check: 500 k-item planner: list (1 MB)", check + q(nodes), "kMaxYamlNodes");
  expect_refused("controller: --params DIR", controller + q(dir), "params-dir");
  expect_refused("watchdog: --params DIR", watchdog + q(dir), "params-dir");
  expect_refused("check program: --params DIR",
                 exe("vigil-check") + " program " +
                     q(kSrc / "common/cell/reference/programs/into_table.prg") + " --params " +
                     q(dir),
                 "params-dir");
  expect_refused("controller: empty --params", controller + q(empty), "empty.yaml");
  expect_refused("watchdog: empty --params", watchdog + q(empty), "empty.yaml");
  expect_refused("controller: comments-only --params", controller + q(comments), "comments.yaml");
  expect_refused("controller: publish_every_cycles: 500", controller + q(publish),
                 "publish_500.yaml:");
  expect_refused("watchdog: publish_every_cycles: 500", watchdog + q(publish), "publish_500.yaml:");
  expect_refused("watchdog: unknown controller: key", watchdog + q(unknown),
                 "unknown-controller-key.yaml:3:3");
  expect_refused("check: unknown controller: key", check + q(unknown),
                 "unknown-controller-key.yaml:3:3: controller.cylce_ms: unknown key\n");
}

// ---- Devices, FIFOs and directories as input files ---------------------------------------

TEST(HostileInputs, DevicesAndFifosAsInputFiles) {
  const fs::path fifo = scratch() / "fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const fs::path ref_mesh = kSrc / "common/cell/reference/meshes/link4.stl";
  struct Option {
    std::string label, command;
  };
  const std::string controller = exe("vigil-controller") + " --virtual-time --no-dds --cycles 1";
  const std::vector<Option> options = {
      {"controller --params", controller + " --params "},
      {"controller --program", controller + " --program "},
      {"check --mesh-a", exe("vigil-check") + " clearance --mesh-b " + q(ref_mesh) + " --mesh-a "},
      {"controller --dds-config",
       exe("vigil-controller") + " --duration 0.1 --domain 183 --dds-config "},
      {"watchdog --dds-config",
       exe("vigil-watchdog") + " --duration 0.1 --domain 183 --dds-config "},
  };
  for (const auto& o : options) {
    for (const fs::path& f : {fs::path("/dev/zero"), fs::path("/dev/urandom"), fifo}) {
      const std::string label = f == fifo ? "a FIFO" : f.string();
      expect_refused(o.label + " " + label, o.command + q(f), f.string());
    }
  }
}

// ---- Meshes -----------------------------------------------------------------------------

/// A binary STL of `triangles` triangles whose 3 * triangles vertices are distinct points of a
/// sphere of `radius_m` (every one on the hull).
void write_sphere_stl(const fs::path& p, std::uint32_t triangles, double radius_m) {
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  const char header[80] = "vigil hostile input: every vertex on the hull";
  o.write(header, sizeof header);
  o.write(reinterpret_cast<const char*>(&triangles), 4);
  const std::uint64_t n = 3ull * triangles;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<float> rec(12);
  std::uint64_t k = 0;
  for (std::uint32_t t = 0; t < triangles; ++t) {
    std::fill(rec.begin(), rec.end(), 0.0F);
    for (int v = 0; v < 3; ++v, ++k) {  // a Fibonacci sphere: distinct, evenly spread
      const double z = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(n);
      const double r = std::sqrt(1.0 - z * z), a = golden * static_cast<double>(k);
      rec[3 + 3 * v] = static_cast<float>(radius_m * r * std::cos(a));
      rec[4 + 3 * v] = static_cast<float>(radius_m * r * std::sin(a));
      rec[5 + 3 * v] = static_cast<float>(radius_m * z);
    }
    o.write(reinterpret_cast<const char*>(rec.data()), 48);
    const std::uint16_t attr = 0;
    o.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

TEST(HostileInputs, MeshesThatWouldStallQhullOrLie) {
  const fs::path ref_mesh = kSrc / "common/cell/reference/meshes/link4.stl";
  const std::string check =
      exe("vigil-check") + " clearance --mesh-b " + q(ref_mesh) + " --scale-b 0.001 --mesh-a ";
  const fs::path million = scratch() / "hull-1M-triangles.stl";
  write_sphere_stl(million, 1000000, 0.5);  // 50 MB
  const fs::path many_vertices = scratch() / "hull-199999-triangles.stl";
  write_sphere_stl(many_vertices, 199999, 0.5);  // 10 MB, 600 k distinct vertices
  const fs::path qhull_runs = scratch() / "hull-33333-triangles.stl";
  write_sphere_stl(qhull_runs, 33333, 0.5);  // 100 k vertices: qhull runs, the hull is too big
  const fs::path far = scratch() / "far-1e37.stl";
  write(far,
        "solid far\n facet normal 0 0 1\n  outer loop\n   vertex -1e37 -1e37 -1e37\n"
        "   vertex 1e37 -1e37 -1e37\n   vertex 0 1e37 1e37\n  endloop\n endfacet\nendsolid far\n");
  expect_refused("check --mesh-a: 1 M triangles all on the hull (50 MB)", check + q(million),
                 "kMaxMeshFileBytes");
  expect_refused("check --mesh-a: 199,999 triangles, 600 k vertices (10 MB)",
                 check + q(many_vertices), "kMaxMeshVertices");
  expect_refused("check --mesh-a: 33,333 triangles, 100 k vertices on the hull",
                 check + q(qhull_runs), "kMaxHullVertices");
  expect_refused("check --mesh-a: 1e37 m coordinates", check + q(far), "kMaxCoordinateM");
}

// ---- Command-line numbers and URDF structure ---------------------------------------------

TEST(HostileInputs, NumbersAndUrdfStructure) {
  expect_refused(
      "controller --cycles 99999999999999999999999",
      exe("vigil-controller") + " --virtual-time --no-dds --cycles 99999999999999999999999",
      "--cycles");
  expect_refused("controller --link-seed -5",
                 exe("vigil-controller") + " --virtual-time --no-dds --link-seed -5",
                 "--link-seed");
  expect_refused("watchdog-impaired --link-seed -5",
                 exe("vigil-watchdog-impaired") + " --domain 183 --link-seed -5", "--link-seed");
  for (const char* urdf : {"cycle.urdf", "no_links.urdf"}) {
    const fs::path f = kSrc / "tests/data/cell" / urdf;
    expect_refused(std::string("check --urdf ") + urdf,
                   exe("vigil-check") + " clearance --urdf " + q(f), std::string(urdf) + ":");
  }
  // The same URDF as a cell folder's cell.urdf, for the controller and the watchdog.
  const fs::path cell = scratch() / "cycle-cell";
  fs::create_directories(cell);
  fs::copy_file(kSrc / "tests/data/cell/cycle.urdf", cell / "cell.urdf",
                fs::copy_options::overwrite_existing);
  fs::copy_file(kSrc / "common/cell/reference/params.yaml", cell / "params.yaml",
                fs::copy_options::overwrite_existing);
  expect_refused("controller --cell (URDF with a cycle)",
                 exe("vigil-controller") + " --virtual-time --no-dds --cycles 1 --cell " + q(cell),
                 "cell.urdf:9");
  expect_refused("watchdog --cell (URDF with a cycle)",
                 exe("vigil-watchdog") + " --domain 183 --duration 0.1 --cell " + q(cell),
                 "cell.urdf:9");
}

}  // namespace

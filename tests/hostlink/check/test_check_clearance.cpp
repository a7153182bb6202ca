// vigil-check clearance as a user runs it: text, JSON, meshes, and every error path's exit code.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include "vigil/test/source_dir.hpp"

namespace {

namespace fs = std::filesystem;

struct Run {
  int code = -1;
  std::string out, err;
};

fs::path tmp_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("vigil_check_test_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Run run(const std::string& args) {
  const char* bin = std::getenv("VIGIL_BIN_DIR");
  const std::string exe = std::string(bin ? bin : ".") + "/vigil-check";
  const fs::path out = tmp_dir() / "out.txt", err = tmp_dir() / "err.txt";
  const std::string cmd =
      "'" + exe + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Unit cube [0,1]^3 as ASCII STL (12 triangles) or OBJ.
fs::path cube_stl() {
  const fs::path p = tmp_dir() / "cube.stl";
  std::ofstream f(p);
  const int tris[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                           {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  f << "solid cube\n";
  for (const auto& t : tris) {
    f << " facet normal 0 0 0\n  outer loop\n";
    for (int v : t)
      f << "   vertex " << ((v >> 2) & 1) << " " << ((v >> 1) & 1) << " " << (v & 1) << "\n";
    f << "  endloop\n endfacet\n";
  }
  f << "endsolid cube\n";
  return p;
}

fs::path cube_obj() {
  const fs::path p = tmp_dir() / "cube.obj";
  std::ofstream f(p);
  for (int v = 0; v < 8; ++v)
    f << "v " << ((v >> 2) & 1) << " " << ((v >> 1) & 1) << " " << (v & 1) << "\n";
  f << "f 1 2 4\nf 1 4 3\nf 5 7 8\nf 5 8 6\n";
  return p;
}

TEST(CheckClearance, ReferenceCellTextAndJson) {
  const auto t = run("clearance");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("min clearance:"), std::string::npos) << t.out;
  const auto j = run("clearance --json - --all-pairs --joints 0,-90,180,0,90,0,0");
  ASSERT_EQ(j.code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["mode"], "cell");
  EXPECT_GT(doc["pairs"].get<int>(), 10);
  EXPECT_EQ(doc["joints_deg"].size(), 7u);
  const double min = doc["min_clearance_m"].get<double>();
  EXPECT_TRUE(std::isfinite(min));
  double smallest = 1e9;
  for (const auto& p : doc["pair_distances"])
    smallest = std::min(smallest, p["distance_m"].get<double>());
  EXPECT_NEAR(smallest, min, 1e-12);
  // Home is the default: same answer.
  const auto h = run("clearance --json -");
  EXPECT_NEAR(nlohmann::json::parse(h.out)["min_clearance_m"].get<double>(), min, 1e-9);
}

TEST(CheckClearance, FailBelowAndCollisions) {
  // J2 folded down into the pedestal region: a collision (or at least very close).
  const auto far = run("clearance --fail-below-mm 1 --joints 0,-90,180,0,90,0,0");
  EXPECT_EQ(far.code, 0) << far.err;
  const auto near = run("clearance --fail-below-mm 100000 --joints 0,-90,180,0,90,0,0");
  EXPECT_EQ(near.code, 1);
}

TEST(CheckClearance, TwoMeshes) {
  const auto a = cube_stl(), b = cube_obj();
  const auto r = run("clearance --json - --mesh-a '" + a.string() + "' --mesh-b '" + b.string() +
                     "' --pose-b 3,0,0,0,0,0");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_NEAR(doc["distance_m"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(doc["status"], "Separated");
  // Millimetre meshes, b turned 90 deg about z (its x range becomes [-1, 0] mm) then moved
  // 2.5 mm along x: a 0.5 mm gap. At 1.5 mm they overlap by 0.5 mm.
  const auto mm = run("clearance --mesh-a '" + a.string() + "' --scale-a 0.001 --mesh-b '" +
                      b.string() + "' --scale-b 0.001 --pose-b 0.0025,0,0,0,0,90");
  ASSERT_EQ(mm.code, 0) << mm.err;
  EXPECT_NE(mm.out.find("distance: 0.500 mm"), std::string::npos) << mm.out;
  const auto ov =
      run("clearance --fail-below-mm 0 --mesh-a '" + a.string() + "' --scale-a 0.001 --mesh-b '" +
          b.string() + "' --scale-b 0.001 --pose-b 0.0015,0,0,0,0,90");
  EXPECT_EQ(ov.code, 1);
  EXPECT_NE(ov.out.find("COLLISION"), std::string::npos) << ov.out;
}

TEST(CheckClearance, ErrorsAreClearAndNonZero) {
  const auto missing = run("clearance --mesh-a /nonexistent/a.stl --mesh-b /nonexistent/b.stl");
  EXPECT_EQ(missing.code, 3);  // bad input file (docs/cli.md)
  EXPECT_NE(missing.err.find("/nonexistent/a.stl"), std::string::npos) << missing.err;

  const fs::path bad = tmp_dir() / "bad.stl";
  {
    std::ofstream f(bad);
    f << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 zero\n";
  }
  const auto parse =
      run("clearance --mesh-a '" + bad.string() + "' --mesh-b '" + cube_stl().string() + "'");
  EXPECT_EQ(parse.code, 3);
  EXPECT_NE(parse.err.find("bad.stl:line 4"), std::string::npos) << parse.err;

  const auto count = run("clearance --joints 1,2,3");
  EXPECT_EQ(count.code, 2);  // bad option value
  EXPECT_NE(count.err.find("got 3 values"), std::string::npos) << count.err;
  const auto nan = run("clearance --joints 0,0,0,0,0,0,abc");
  EXPECT_EQ(nan.code, 2);
  const auto limits = run("clearance --joints 0,0,0,0,500,0,0");
  EXPECT_EQ(limits.code, 2);
  EXPECT_NE(limits.err.find("outside its limits"), std::string::npos) << limits.err;
  const auto cell = run("clearance --cell /nonexistent/cell");
  EXPECT_EQ(cell.code, 3);
  EXPECT_NE(cell.err.find("/nonexistent/cell"), std::string::npos) << cell.err;
  const auto pose = run("clearance --mesh-a '" + cube_stl().string() + "' --mesh-b '" +
                        cube_stl().string() + "' --pose-b 1,2,3");
  EXPECT_EQ(pose.code, 2);
  EXPECT_NE(pose.err.find("--pose-b"), std::string::npos);

  EXPECT_EQ(run("clearance --bogus").code, 2);
  EXPECT_EQ(run("clearance --margin-mm").code, 2);
  EXPECT_EQ(run("clearance --margin 0.01").code, 2);  // renamed: the unit is in the name
  EXPECT_EQ(run("clearance --mesh-a x.stl --joints 0").code, 2);
  EXPECT_EQ(run("nosuchcommand").code, 2);
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("clearance --help").code, 0);
  EXPECT_EQ(run("--help").code, 0);
}

}  // namespace

namespace {

const fs::path kCellDir = vigil::test::source_dir() / "common/cell/reference";

TEST(CheckClearance, UsesTheWatchdogThresholdsOfTheParamsFile) {
  // Reference params: probe/table_top d_low 20 mm (watchdog: section), not the scene's 10 mm.
  const auto j = nlohmann::json::parse(run("clearance --json - --all-pairs").out);
  bool found = false;
  for (const auto& p : j["pair_distances"]) {
    const std::string a = p["a"], b = p["b"];
    const bool probe_table = (a.rfind("probe/", 0) == 0 && b.rfind("table_top/", 0) == 0) ||
                             (b.rfind("probe/", 0) == 0 && a.rfind("table_top/", 0) == 0);
    if (probe_table) {
      EXPECT_NEAR(p["d_low_m"].get<double>(), 0.020, 1e-12) << p.dump();
      EXPECT_NEAR(p["d_high_m"].get<double>(), 0.050, 1e-12) << p.dump();
      found = true;
    }
  }
  EXPECT_TRUE(found) << "no probe/table_top pair";
  EXPECT_NE(j["thresholds"].get<std::string>().find("watchdog"), std::string::npos);
  EXPECT_EQ(j["cell_fingerprint"].get<std::string>().size(), 64U);
  // Another params file: its thresholds.
  const fs::path params = tmp_dir() / "params.yaml";
  {
    std::ifstream in(kCellDir / "params.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string t = ss.str();
    const std::string from = "{a: probe, b: table_top, d_low_mm: 20, d_high_mm: 50}";
    ASSERT_NE(t.find(from), std::string::npos);
    t.replace(t.find(from), from.size(), "{a: probe, b: table_top, d_low_mm: 33, d_high_mm: 60}");
    std::ofstream(params) << t;
  }
  const auto k = nlohmann::json::parse(
      run("clearance --json - --all-pairs --params '" + params.string() + "'").out);
  for (const auto& p : k["pair_distances"]) {
    const std::string a = p["a"], b = p["b"];
    const bool probe_table = (a.rfind("probe/", 0) == 0 && b.rfind("table_top/", 0) == 0) ||
                             (b.rfind("probe/", 0) == 0 && a.rfind("table_top/", 0) == 0);
    if (probe_table) {
      EXPECT_NEAR(p["d_low_m"].get<double>(), 0.033, 1e-12) << p.dump();
    }
  }
  EXPECT_NE(k["cell_fingerprint"], j["cell_fingerprint"]) << "other thresholds, same fingerprint";
  EXPECT_EQ(run("clearance --params /nonexistent/params.yaml").code, 3);
}

TEST(CheckProgram, RefusesWhatTheControllerWouldAbortOnItsNativeEnvelopes) {
  const fs::path prg = kCellDir / "programs/into_table.prg";
  const auto r = run("program '" + prg.string() + "'");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("native_obstacle"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("REFUSED"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(run("program '" + prg.string() + "' --json -").out);
  EXPECT_TRUE(j["controller"]["aborted"].get<bool>()) << j.dump(2);
  EXPECT_NE(j["controller"]["reason"].get<std::string>().find("native_obstacle"),
            std::string::npos);
  EXPECT_EQ(j["controller"]["line"].get<int>(), 7) << "the MOVES into the table is line 7";
  EXPECT_GE(j["refused"].get<int>(), 1);
}

TEST(CheckProgram, AcceptsAProgramTheControllerCompletes) {
  const auto r = run("program '" + (kCellDir / "programs/default.prg").string() + "'");
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("0 refused"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fingerprint"), std::string::npos) << r.out;
}

TEST(CheckProgram, HelpAndErrorsFollowTheConvention) {
  const auto h = run("program --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("usage"), std::string::npos);
  EXPECT_TRUE(h.err.empty()) << h.err;
  EXPECT_EQ(run("program").code, 2);
  EXPECT_EQ(run("program x.prg --bogus").code, 2);
  EXPECT_EQ(run("program /nonexistent/x.prg").code, 3);
}

}  // namespace

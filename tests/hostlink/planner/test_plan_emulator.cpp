// End to end: vigil-plan plans the default scan of the reference cell, the program parses
// with the emulator's parser, runs in vigil-controller (virtual time) with zero contacts,
// and the executed trace keeps clearance in our own Scene check.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/program/program.hpp"

namespace fs = std::filesystem;

namespace vigil {
namespace {

fs::path bin(const char* name) {
  const char* dir = std::getenv("VIGIL_BIN_DIR");
  return fs::path(dir ? dir : ".") / name;
}

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

nlohmann::json read_json(const fs::path& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}

TEST(PlanEmulator, DefaultScanRunsWithZeroContacts) {
  const fs::path dir = fs::temp_directory_path() / ("vigil_plan_it_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_TRUE(fs::exists(bin("vigil-plan"))) << bin("vigil-plan");
  ASSERT_TRUE(fs::exists(bin("vigil-controller"))) << bin("vigil-controller");

  // 1. Plan (coarser map than the default to keep the test short).
  const std::string plan_cmd = bin("vigil-plan").string() + " --quiet --rows 120 --out " +
                               dir.string() + " --json " + (dir / "s.json").string() + " > " +
                               (dir / "plan.log").string() + " 2>&1";
  ASSERT_EQ(run(plan_cmd), 0) << plan_cmd;
  const auto s = read_json(dir / "s.json");
  EXPECT_TRUE(s["collision_free"].get<bool>());
  EXPECT_GT(s["path_min_f"].get<double>(), 0.0);
  EXPECT_GE(s["cost_gap_to_optimum"].get<double>(), -1e-12);  // DP <= ray shooting
  EXPECT_GT(s["clearance"]["scan"]["min_distance_mm"].get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(dir / "config_map.png"));
  const fs::path prg = dir / "plan.prg";
  ASSERT_TRUE(fs::exists(prg));

  // 2. The emulator's parser reads it, move for move.
  auto cell = cell::load_cell(cell::reference_cell_dir());
  ASSERT_TRUE(cell.ok()) << cell.error().message;
  program::ProgramContext ctx;
  ctx.arm = &cell->arm;
  ctx.dof = 7;
  ctx.table_q_index = cell->table_q_index;
  for (const auto& j : cell->tree.joints) {
    if (j.q_index >= 0) {
      ctx.q_min_rad[static_cast<std::size_t>(j.q_index)] = j.lower;
      ctx.q_max_rad[static_cast<std::size_t>(j.q_index)] = j.upper;
    }
  }
  ctx.initial_q_rad = cell->home;
  ctx.max_instructions = kMaxProgramLength;
  auto program = program::parse_program(prg, ctx);
  ASSERT_TRUE(program.ok()) << program.error().message;
  EXPECT_EQ(program->moves.size(), s["program_moves"].get<std::size_t>());

  // 2b. The watchdog's pre-motion check (swept, its own thresholds) accepts every move.
  const std::string check_cmd = bin("vigil-check").string() + " program " + prg.string() + " > " +
                                (dir / "check.log").string() + " 2>&1";
  EXPECT_EQ(run(check_cmd), 0) << check_cmd << " (see " << (dir / "check.log") << ")";

  // 3. Run in virtual time with the ground-truth contact counter.
  const std::string run_cmd = bin("vigil-controller").string() + " --virtual-time --program " +
                              prg.string() + " --report " + (dir / "r.json").string() +
                              " --trace " + (dir / "trace.csv").string() + " > " +
                              (dir / "run.log").string() + " 2>&1";
  ASSERT_EQ(run(run_cmd), 0) << run_cmd;
  const auto r = read_json(dir / "r.json");
  EXPECT_TRUE(r["program_completed"].get<bool>());
  EXPECT_EQ(r["contacts"].get<int>(), 0);
  EXPECT_EQ(r["ground_truth_failed_queries"].get<int>(), 0);
  EXPECT_GT(r["min_true_clearance_mm"].get<double>(), 0.0);

  // 4. Our own check of the executed trace: every cycle's joints, Scene clearance > 0.
  auto scene = cell::scene_from_cell(*cell);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  std::ifstream trace(dir / "trace.csv");
  std::string line;
  std::getline(trace, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string h; std::getline(ss, h, ',');) header.push_back(h);
  }
  std::array<int, 7> col{};
  for (int j = 0; j < 7; ++j) {
    const std::string name = "q" + std::to_string(j + 1) + "_deg";
    const auto it = std::find(header.begin(), header.end(), name);
    ASSERT_NE(it, header.end()) << name;
    col[static_cast<std::size_t>(j)] = static_cast<int>(it - header.begin());
  }
  geometry::ClearanceRequest req;
  geometry::ClearanceResult res;
  double min_mm = 1e9;
  std::size_t cycles = 0;
  while (std::getline(trace, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    JointArray q = cell->home;
    for (int j = 0; j < 7; ++j) q[static_cast<std::size_t>(j)] = deg2rad(std::stod(f[col[j]]));
    scene->clearance(q, req, res);
    EXPECT_FALSE(res.collision) << "cycle " << cycles;
    min_mm = std::min(min_mm, 1000.0 * res.min_distance);
    ++cycles;
  }
  EXPECT_EQ(cycles, r["trace_records"].get<std::size_t>());
  EXPECT_GT(min_mm, 0.0);
  RecordProperty("min_trace_clearance_mm", std::to_string(min_mm));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vigil

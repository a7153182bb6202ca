// vigil-check program FILE: the pre-motion check of the watchdog (semi-automatic mode) run
// offline over a whole V+-like program: every move's path is swept through the cell from
// where the previous move ends; colliding instructions are listed with the pair and clearance.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vigil/core/text_file.hpp"
#include "vigil/sim/dds_state_encoding.hpp"
#include "vigil/scenario/template.hpp"
#include "vigil/sim/program.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"

namespace {

using namespace vigil;

int usage() {
  std::fprintf(stderr,
               "usage: vigil-check program FILE [--cell DIR] [--params FILE] [--var NAME=VALUE]... [--json]\n"
               "  Sweeps every move of the program through the cell (watchdog: thresholds of\n"
               "  params.yaml); exit 0 when every move keeps d_low, 1 otherwise or on bad input.\n"
               "  A scenario template ({{ expr }}, docs/scenarios.md) is rendered first with the\n"
               "  --var values (speed_pct defaults to 100), e.g. --var part_size_mm=400.\n");
  return 2;
}

int run(int argc, char** argv) {
  std::string file, cell_dir = cell::reference_cell_dir().string(), params;
  std::map<std::string, double> vars;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cell" && i + 1 < argc) cell_dir = argv[++i];
    else if (a == "--params" && i + 1 < argc) params = argv[++i];
    else if (a == "--json") json = true;
    else if (a == "--var" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      char* end = nullptr;
      const double v = eq == std::string::npos ? 0.0 : std::strtod(kv.c_str() + eq + 1, &end);
      if (eq == std::string::npos || eq == 0 || end == kv.c_str() + eq + 1 || *end != '\0' || !std::isfinite(v)) {
        std::fprintf(stderr, "vigil-check program: --var '%s': expected NAME=NUMBER\n", kv.c_str());
        return 1;
      }
      vars[kv.substr(0, eq)] = v;
    }
    else if (a == "-h" || a == "--help") return usage();
    else if (!a.empty() && a[0] != '-' && file.empty()) file = a;
    else {
      std::fprintf(stderr, "vigil-check program: unknown argument '%s'\n", a.c_str());
      return usage();
    }
  }
  if (file.empty()) return usage();
  if (params.empty()) params = (std::filesystem::path(cell_dir) / "params.yaml").string();
  auto setup = watchdog::make_predictive(cell_dir, params);
  if (!setup) {
    std::fprintf(stderr, "vigil-check program: %s\n", setup.error().message.c_str());
    return 1;
  }
  const cell::CellModel& c = *setup->cell;
  sim::ProgramContext ctx;
  ctx.arm = &c.arm;
  ctx.dof = c.tree.dof;
  ctx.table_q_index = c.table_q_index;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    ctx.q_min_rad[j] = c.arm.q_min[j];
    ctx.q_max_rad[j] = c.arm.q_max[j];
  }
  for (const auto& tj : c.tree.joints) {
    if (tj.q_index >= static_cast<int>(kArmJoints) && static_cast<std::size_t>(tj.q_index) < kMaxJoints) {
      ctx.q_min_rad[static_cast<std::size_t>(tj.q_index)] = tj.lower;
      ctx.q_max_rad[static_cast<std::size_t>(tj.q_index)] = tj.upper;
    }
  }
  ctx.initial_q_rad = c.home;
  auto read = read_text_file(file, kMaxProgramFileBytes);
  if (!read) {
    std::fprintf(stderr, "vigil-check program: %s\n", read.error().message.c_str());
    return 1;
  }
  std::string text = std::move(read).value();
  if (text.find("{{") != std::string::npos || !vars.empty()) {
    if (!vars.count("speed_pct")) vars["speed_pct"] = 100.0;
    auto rendered = scenario::render_template(text, vars, file);
    if (!rendered) {
      std::fprintf(stderr, "vigil-check program: %s\n", rendered.error().message.c_str());
      return 1;
    }
    text = std::move(*rendered);
  }
  auto prog = sim::parse_program_text(text, file, ctx);
  if (!prog) {
    std::fprintf(stderr, "vigil-check program: %s\n", prog.error().message.c_str());
    return 1;
  }
  JointArray q = c.home;
  std::size_t refused = 0;
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& m : prog->moves) {
    JointArray q_end = q;
    const watchdog::MotionVerdict v = setup->monitor->check_move(sim::to_wire(m), q, &q_end);
    // Smallest clearance seen along this move's path (queried poses) and its pair.
    const watchdog::SweptResult& sw = setup->monitor->last_sweep();
    double min_mm = 1e9;
    std::string min_pair;
    for (std::size_t p = 0; p < sw.pair_count && m.type != firmware::MoveType::Delay; ++p) {
      if (sw.pairs[p].min_sample_m * 1e3 < min_mm) {
        min_mm = sw.pairs[p].min_sample_m * 1e3;
        min_pair = setup->oracle->pair_name(p);
      }
    }
    rows.push_back({{"line", m.id}, {"allowed", v.allowed}, {"reason", v.reason},
                    {"min_clearance_mm", min_mm < 1e9 ? nlohmann::json(min_mm) : nlohmann::json(nullptr)},
                    {"pair", min_pair}});
    if (v.allowed && !json && min_mm < 1e9)
      std::printf("%s:%u: ok, min clearance %.1f mm (%s)\n", file.c_str(), m.id, min_mm, min_pair.c_str());
    if (!v.allowed) {
      ++refused;
      if (!json) std::printf("%s:%u: REFUSED %s\n", file.c_str(), m.id, v.reason);
      // The robot would not have moved: the next instruction starts from here.
    } else {
      q = q_end;
    }
  }
  if (json) {
    std::printf("%s\n", nlohmann::json({{"program", prog->name},
                                         {"file", file},
                                         {"moves", prog->moves.size()},
                                         {"refused", refused},
                                         {"instructions", rows}})
                            .dump(2)
                            .c_str());
  } else {
    std::printf("%s: %zu moves, %zu refused\n", file.c_str(), prog->moves.size(), refused);
  }
  return refused ? 1 : 0;
}

}  // namespace

VIGIL_CHECK_COMMAND(program, "sweep every move of a program through the cell (pre-motion check)", run);

// vigil-check program FILE: the pre-motion check of the watchdog (semi-automatic mode) run
// offline over a whole V+-like program: every move's path is swept through the cell from
// where the previous move ends; colliding instructions are listed with the pair and clearance.
// Then the controller's own program run is replayed (firmware core, virtual time, the cell's
// `controller:` and `native_obstacles:` parameters): an instruction the controller would abort
// (native_obstacle, joint limit, unreachable) is refused as well.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vigil/cell/fingerprint.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"
#include "vigil/firmware/controller.hpp"
#include "vigil/params/controller_params.hpp"
#include "vigil/program/program.hpp"
#include "vigil/program/template.hpp"
#include "vigil/servo/servo_model.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"

namespace {

using namespace vigil;

constexpr const char* kUsage =
    "usage: vigil-check program FILE [--cell DIR] [--params FILE] [--var NAME=VALUE]... [--json "
    "FILE|-]\n"
    "  Sweeps every move of the program through the cell (watchdog: thresholds of\n"
    "  params.yaml), then replays the controller's own run of it (firmware core, virtual time,\n"
    "  the controller: and native_obstacles: sections): an instruction the controller would\n"
    "  abort (native_obstacle, joint limit, unreachable) is refused too.\n"
    "  A scenario template ({{ expr }}, docs/scenarios.md) is rendered first with the\n"
    "  --var values (speed_pct defaults to 100), e.g. --var part_size_mm=400.\n"
    "  --json FILE   write the JSON result to FILE ('-': stdout, instead of the text)\n"
    "Exit status: 0 every move keeps d_low and the controller completes the program, 1 a move\n"
    "is refused, 2 bad option, 3 bad input file (docs/cli.md).\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-check program: %s (see vigil-check program --help)\n", msg.c_str());
  return 2;
}
int input_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-check program: %s\n", msg.c_str());
  return 3;
}

/// How the controller itself runs the program (virtual time, no watchdog, ideal start).
struct ControllerReplay {
  bool completed = false;
  bool aborted = false;
  std::size_t instruction = 0;  ///< index of the aborted instruction
  std::string reason;           ///< e.g. "native_obstacle work_table_envelope"
  double time_s = 0.0;          ///< controller time of the abort
};

ControllerReplay replay_controller(const params::ControllerParams& params,
                                   const std::vector<firmware::MoveSpec>& moves) {
  ControllerReplay r;
  firmware::ControllerConfig cfg = params.controller;
  cfg.heartbeat.enabled = false;  // no watchdog: the controller's own checks only
  auto ctl = std::make_unique<firmware::Controller>(cfg);
  if (!ctl->load_program(moves.data(), moves.size())) {
    r.aborted = true;
    r.reason =
        "the controller refused the program (" + std::to_string(moves.size()) + " instructions)";
    return r;
  }
  const double dt = static_cast<double>(cfg.cycle_ns) * 1e-9;
  servo::ServoModel plant(cfg.dof, dt, params.servo_bandwidth_hz, cfg.initial_q_rad);
  auto out = std::make_unique<firmware::StepOutput>();
  firmware::StepInput in;
  in.pendant.mode_switch = firmware::Mode::Auto;
  // At most an hour of controller time: a program that has not ended by then is reported.
  const std::uint64_t max_cycles = static_cast<std::uint64_t>(3600.0 / dt);
  for (std::uint64_t k = 0; k < max_cycles; ++k) {
    in.time_ns = static_cast<std::int64_t>(k) * cfg.cycle_ns;
    in.plant = plant.feedback();
    ctl->step(in, *out);
    plant.advance(out->q_cmd_rad);
    if (out->stop_reason != firmware::StopReason::None) {
      r.aborted = true;
      r.instruction = out->instructions_done;
      r.time_s = static_cast<double>(in.time_ns) * 1e-9;
      r.reason = firmware::to_string(out->stop_reason);
      if (out->stop_reason == firmware::StopReason::NativeObstacle &&
          out->fault_code < params.obstacle_names.size()) {
        r.reason += " " + params.obstacle_names[out->fault_code];
      }
      return r;
    }
    if (out->program_state == firmware::ProgramState::Completed) {
      r.completed = true;
      return r;
    }
  }
  r.reason = "not completed within 3600 s of controller time";
  return r;
}

using check::bad_input;
using check::bad_option;
using check::StepError;

/// Prints a step's error and returns its exit code.
int exit_with(const StepError& e) {
  return e.code == check::CheckError::BadOption ? usage_error(e.message) : input_error(e.message);
}

struct Options {
  std::string file, cell_dir = cell::reference_cell_dir().string(), params, json_file;
  std::map<std::string, double> vars;
  bool help = false;  ///< --help: print the usage, nothing else
  [[nodiscard]] bool json() const { return json_file == "-"; }  ///< JSON replaces the text
};

/// --var NAME=NUMBER.
Status<StepError> parse_var(const std::string& v, std::map<std::string, double>& vars) {
  const auto eq = v.find('=');
  if (eq == std::string::npos || eq == 0)
    return bad_option("--var '" + v + "': expected NAME=NUMBER");
  const std::string text = v.substr(eq + 1);
  const auto num = parse_double(text);
  if (!num) {
    return bad_option(
        describe_number_error("--var " + v.substr(0, eq), text, num.error(), "a number"));
  }
  vars[v.substr(0, eq)] = *num;
  return {};
}

Result<Options, StepError> parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "-h" || a == "--help") {
      o.help = true;
      return o;
    } else if (a == "--cell" || a == "--params" || a == "--json" || a == "--var") {
      if (!has_value || argv[i + 1][0] == '\0') return bad_option(a + ": missing value");
      const std::string v = argv[++i];
      if (a == "--cell") o.cell_dir = v;
      if (a == "--params") o.params = v;
      if (a == "--json") o.json_file = v;
      if (a == "--var") {
        if (auto s = parse_var(v, o.vars); !s) return s.error();
      }
    } else if (!a.empty() && a[0] != '-' && o.file.empty()) {
      o.file = a;
    } else {
      return bad_option("unknown argument '" + a + "'");
    }
  }
  if (o.file.empty()) return bad_option("missing the program FILE");
  if (o.params.empty()) o.params = (std::filesystem::path(o.cell_dir) / "params.yaml").string();
  return o;
}

/// The program file's text, rendered as a scenario template when it is one or --var is given.
Result<std::string, StepError> program_text(const Options& o) {
  auto read = read_text_file(o.file, kMaxProgramFileBytes);
  if (!read) return bad_input(read.error().message);
  std::string text = std::move(read).value();
  if (text.find("{{") != std::string::npos || !o.vars.empty()) {
    std::map<std::string, double> vars = o.vars;
    if (!vars.count("speed_pct")) vars["speed_pct"] = 100.0;
    auto rendered = program::render_template(text, vars, o.file);
    if (!rendered) return bad_input(rendered.error().message);
    text = std::move(*rendered);
  }
  return text;
}

/// What the check runs on: the watchdog's monitor of the cell, the controller's parameters,
/// the cell's fingerprint and the parsed program.
struct Inputs {
  watchdog::PredictiveSetup setup;
  params::ControllerParams controller_params;
  cell::CellFingerprint fingerprint;
  program::Program program;
};

Result<Inputs, StepError> load_inputs(const Options& o) {
  auto setup = watchdog::make_predictive(o.cell_dir, o.params);
  if (!setup) return bad_input(setup.error().message);
  const cell::CellModel& c = *setup->cell;
  auto controller_params = params::load_controller_params(o.params, c);
  if (!controller_params) return bad_input("params: " + controller_params.error().message);
  auto fingerprint = cell::cell_fingerprint(c, o.params);
  if (!fingerprint) return bad_input(fingerprint.error().message);
  // The controller's own program context (limits and start pose from its parameters).
  const program::ProgramContext ctx = program::program_context(controller_params->controller);
  auto text = program_text(o);
  if (!text) return text.error();
  auto prog = program::parse_program_text(text.value(), o.file, ctx);
  if (!prog) return bad_input(prog.error().message);
  return Inputs{std::move(setup).value(), std::move(controller_params).value(),
                std::move(fingerprint).value(), std::move(prog).value()};
}

/// Per-instruction rows of the report and the number of refused instructions.
struct Verdicts {
  nlohmann::json rows = nlohmann::json::array();
  std::size_t refused = 0;
};

/// The watchdog's pre-motion check of every move, each from where the previous allowed one
/// ends; prints a line per move unless the JSON goes to stdout.
Verdicts sweep_moves(const Options& o, const Inputs& in) {
  Verdicts out;
  JointArray q = in.controller_params.controller.initial_q_rad;
  for (const auto& m : in.program.moves) {
    JointArray q_end = q;
    const watchdog::MotionVerdict v = in.setup.monitor->check_move(m, q, &q_end);
    // Smallest clearance seen along this move's path (queried poses) and its pair.
    const watchdog::SweptResult& sw = in.setup.monitor->last_sweep();
    double min_mm = 1e9;
    std::string min_pair;
    for (std::size_t p = 0; p < sw.pair_count && m.type != firmware::MoveType::Delay; ++p) {
      if (sw.pairs[p].min_sample_m * 1e3 < min_mm) {
        min_mm = sw.pairs[p].min_sample_m * 1e3;
        min_pair = in.setup.oracle->pair_name(p);
      }
    }
    out.rows.push_back(
        {{"line", m.id},
         {"allowed", v.allowed},
         {"reason", v.reason},
         {"min_clearance_mm", min_mm < 1e9 ? nlohmann::json(min_mm) : nlohmann::json(nullptr)},
         {"pair", min_pair}});
    if (v.allowed && !o.json() && min_mm < 1e9)
      std::printf("%s:%u: ok, min clearance %.1f mm (%s)\n", o.file.c_str(), m.id, min_mm,
                  min_pair.c_str());
    if (!v.allowed) {
      ++out.refused;
      if (!o.json()) std::printf("%s:%u: REFUSED %s\n", o.file.c_str(), m.id, v.reason);
      // The robot would not have moved: the next instruction starts from here.
    } else {
      q = q_end;
    }
  }
  return out;
}

/// The controller's own run: its native envelopes, joint limits and IK on the same program.
/// An abort refuses its instruction's row (and counts once); returns the run's JSON.
nlohmann::json check_controller_run(const Options& o, const Inputs& in, Verdicts& verdicts) {
  const ControllerReplay replay = replay_controller(in.controller_params, in.program.moves);
  nlohmann::json controller_json = {
      {"completed", replay.completed}, {"aborted", replay.aborted}, {"reason", replay.reason}};
  if (replay.aborted) {
    const std::uint32_t line =
        replay.instruction < in.program.moves.size() ? in.program.moves[replay.instruction].id : 0;
    controller_json["line"] = line;
    controller_json["time_s"] = replay.time_s;
    ++verdicts.refused;
    if (!o.json()) {
      std::printf("%s:%u: REFUSED the controller aborts the program here (%s at %.2f s)\n",
                  o.file.c_str(), line, replay.reason.c_str(), replay.time_s);
    }
    for (auto& row : verdicts.rows) {
      if (row["line"] == line) {
        row["allowed"] = false;
        row["controller_abort"] = replay.reason;
      }
    }
  } else if (!replay.completed) {
    ++verdicts.refused;
    if (!o.json()) std::printf("%s: REFUSED %s\n", o.file.c_str(), replay.reason.c_str());
  }
  return controller_json;
}

/// Writes the JSON report to --json ('-': stdout); false when the file cannot be written.
bool write_report(const Options& o, const Inputs& in, const Verdicts& verdicts,
                  const nlohmann::json& controller_json) {
  const std::string text_out = nlohmann::json({{"program", in.program.name},
                                               {"file", o.file},
                                               {"cell_dir", o.cell_dir},
                                               {"params_file", o.params},
                                               {"cell_fingerprint", in.fingerprint.hex()},
                                               {"moves", in.program.moves.size()},
                                               {"refused", verdicts.refused},
                                               {"controller", controller_json},
                                               {"instructions", verdicts.rows}})
                                   .dump(2) +
                               "\n";
  if (o.json_file == "-") {
    std::fputs(text_out.c_str(), stdout);
    return true;
  }
  std::ofstream out(o.json_file);
  out << text_out;
  if (!out) {
    std::fprintf(stderr, "vigil-check program: %s: cannot write\n", o.json_file.c_str());
    return false;
  }
  return true;
}

int run(int argc, char** argv) {
  auto options = parse_options(argc, argv);
  if (!options) return exit_with(options.error());
  const Options& o = options.value();
  if (o.help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  auto inputs = load_inputs(o);
  if (!inputs) return exit_with(inputs.error());
  const Inputs& in = inputs.value();
  if (!o.json()) {
    std::printf("cell %s (fingerprint %s), params %s\n", o.cell_dir.c_str(),
                in.fingerprint.short_hex().c_str(), o.params.c_str());
  }
  Verdicts verdicts = sweep_moves(o, in);
  const nlohmann::json controller_json = check_controller_run(o, in, verdicts);
  if (!o.json()) {
    std::printf("%s: %zu moves, %zu refused\n", o.file.c_str(), in.program.moves.size(),
                verdicts.refused);
  }
  if (!o.json_file.empty() && !write_report(o, in, verdicts, controller_json)) return 1;
  return verdicts.refused ? 1 : 0;
}

}  // namespace

VIGIL_CHECK_COMMAND(program, "sweep every move of a program through the cell (pre-motion check)",
                    run);

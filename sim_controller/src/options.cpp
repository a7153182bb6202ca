// Command-line parsing for vigil-controller, with link extensions (DDS) in one place.
#include "vigil/sim/options.hpp"

#include "vigil/core/parse_number.hpp"
#include "vigil/sim/dds_extension.hpp"

namespace vigil::sim {

// ---------------------------------------------------------------------------------------
// Link extensions: every OptionExtension is registered here (and nowhere else): the DDS link
// (src/dds_extension.cpp).
std::vector<OptionExtension*> link_extensions() { return {&dds_extension()}; }
// ---------------------------------------------------------------------------------------

std::string usage(std::span<OptionExtension* const> extensions) {
  std::string u =
      "usage: vigil-controller [OPTIONS]\n"
      "\n"
      "Emulated robot controller: 16 ms loop around the firmware core.\n"
      "\n"
      "  --virtual-time          run without sleeping and without network (deterministic)\n"
      "  --duration S            stop after S seconds of controller time (in real time: since "
      "start,\n"
      "                          CLOCK_MONOTONIC, as the watchdog's --duration)\n"
      "  --cycles N              stop after N cycles\n"
      "  --cell DIR              cell folder (cell.urdf, cell.srdf, params.yaml); default: "
      "reference cell\n"
      "  --params FILE           parameter file; default: DIR/params.yaml\n"
      "  --program FILE          V+-like motion program (docs/formats/program.md)\n"
      "  --pendant FILE          pendant script (docs/formats/pendant.md)\n"
      "  --heartbeat-script FILE scripted heartbeats (docs/formats/pendant.md)\n"
      "  --report FILE           write the JSON run report at exit\n"
      "  --trace FILE            write a CSV line per cycle\n"
      "  --rt-priority N         SCHED_FIFO priority (default 80; 0: do not ask)\n"
      "  --help                  this text\n"
      "\n"
      "With neither --program nor --pendant the cell's programs/default.prg runs. Without\n"
      "--duration/--cycles it runs until SIGINT/SIGTERM (in virtual time: until the program\n"
      "and the pendant script are done, plus 0.5 s).\n"
      "\n"
      "Exit status (docs/cli.md): 0 ok, 1 run-time failure, 2 bad option or value, 3 bad input\n"
      "file (cell, params, program, pendant, heartbeat script).\n";
  for (auto* e : extensions) u += "\n" + e->help();
  return u;
}

Result<Options, std::string> parse_options(std::span<const std::string> args,
                                           std::span<OptionExtension* const> extensions) {
  Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) -> bool {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--virtual-time") {
      o.virtual_time = true;
    } else if (a == "--duration") {
      if (!value(v)) return std::string("--duration: missing value (seconds)");
      const auto d = parse_double(v, 0.0, 1e7);
      if (!d || *d <= 0.0) {
        return describe_number_error(a, v, d ? ParseNumberError::OutOfRange : d.error(),
                                     "seconds in (0, 1e7]");
      }
      o.duration_s = *d;
    } else if (a == "--cycles") {
      if (!value(v)) return std::string("--cycles: missing value");
      const auto n = parse_int<std::uint64_t>(v, 1, 1'000'000'000'000ULL);
      if (!n) return describe_number_error(a, v, n.error(), "an integer in [1, 1e12]");
      o.cycles = *n;
    } else if (a == "--rt-priority") {
      if (!value(v)) return std::string("--rt-priority: missing value");
      const auto n = parse_int<int>(v, 0, 99);
      if (!n) return describe_number_error(a, v, n.error(), "an integer in [0, 99]");
      o.rt_priority = *n;
    } else if (a == "--cell" || a == "--params" || a == "--program" || a == "--pendant" ||
               a == "--heartbeat-script" || a == "--report" || a == "--trace") {
      if (!value(v) || v.empty() || v.rfind("--", 0) == 0) return a + ": missing path";
      if (a == "--cell") o.cell_dir = v;
      if (a == "--params") o.params_file = v;
      if (a == "--program") o.program_file = v;
      if (a == "--pendant") o.pendant_file = v;
      if (a == "--heartbeat-script") o.heartbeat_script = v;
      if (a == "--report") o.report_file = v;
      if (a == "--trace") o.trace_file = v;
    } else {
      int used = 0;
      for (auto* e : extensions) {
        std::string err;
        used = e->parse(args, i, err);
        if (used < 0) return err;
        if (used > 0) break;
      }
      if (used == 0) return "unknown option '" + a + "'";
      i += static_cast<std::size_t>(used) - 1;
    }
  }
  for (auto* e : extensions) {
    std::string err;
    if (!e->validate(o, err)) return err;
  }
  return o;
}

}  // namespace vigil::sim

// Command-line parsing for vigil-controller, with link extensions (DDS) in one place.
#include "vigil/sim/options.hpp"

#include <iterator>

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

const char* to_string(OptionError e) noexcept {
  static constexpr const char* kNames[] = {"MissingValue", "BadValue", "UnknownOption", "Conflict"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(OptionError::Conflict) + 1);
  const auto i = static_cast<std::size_t>(e);
  return i < std::size(kNames) ? kNames[i] : "Unknown";
}

const char* to_string(LinkError e) noexcept {
  switch (e) {
    case LinkError::CreateFailed:
      return "CreateFailed";
  }
  return "Unknown";
}

namespace {

using OptionFailure = Error<OptionError>;

OptionFailure missing(std::string message) {
  return {OptionError::MissingValue, std::move(message)};
}

OptionFailure bad_number(const std::string& option, const std::string& text, ParseNumberError e,
                         std::string_view expected) {
  return {OptionError::BadValue, describe_number_error(option, text, e, expected)};
}

/// The value of a numeric option (args[i] is the option, args[i + 1] its value).
Status<OptionFailure> parse_number_option(std::span<const std::string> args, std::size_t& i,
                                          Options& o) {
  const std::string& a = args[i];
  if (i + 1 >= args.size()) {
    if (a == "--duration") return missing("--duration: missing value (seconds)");
    return missing(a + ": missing value");
  }
  const std::string& v = args[++i];
  if (a == "--duration") {
    const auto d = parse_double(v, 0.0, 1e7);
    if (!d || *d <= 0.0) {
      return bad_number(a, v, d ? ParseNumberError::OutOfRange : d.error(), "seconds in (0, 1e7]");
    }
    o.duration_s = *d;
  } else if (a == "--cycles") {
    const auto n = parse_int<std::uint64_t>(v, 1, 1'000'000'000'000ULL);
    if (!n) return bad_number(a, v, n.error(), "an integer in [1, 1e12]");
    o.cycles = *n;
  } else {
    const auto n = parse_int<int>(v, 0, 99);
    if (!n) return bad_number(a, v, n.error(), "an integer in [0, 99]");
    o.rt_priority = *n;
  }
  return {};
}

/// The path of a file option (args[i] is the option, args[i + 1] its path).
Status<OptionFailure> parse_path_option(std::span<const std::string> args, std::size_t& i,
                                        Options& o) {
  const std::string& a = args[i];
  if (i + 1 >= args.size() || args[i + 1].empty() || args[i + 1].rfind("--", 0) == 0) {
    return missing(a + ": missing path");
  }
  const std::string& v = args[++i];
  if (a == "--cell") o.cell_dir = v;
  if (a == "--params") o.params_file = v;
  if (a == "--program") o.program_file = v;
  if (a == "--pendant") o.pendant_file = v;
  if (a == "--heartbeat-script") o.heartbeat_script = v;
  if (a == "--report") o.report_file = v;
  if (a == "--trace") o.trace_file = v;
  return {};
}

bool is_path_option(const std::string& a) {
  return a == "--cell" || a == "--params" || a == "--program" || a == "--pendant" ||
         a == "--heartbeat-script" || a == "--report" || a == "--trace";
}

/// args[i] offered to the extensions; i moves past what one of them consumed.
Status<OptionFailure> parse_extension_option(std::span<const std::string> args, std::size_t& i,
                                             std::span<OptionExtension* const> extensions) {
  for (auto* e : extensions) {
    auto used = e->parse(args, i);
    if (!used.ok()) return used.error();
    if (*used > 0) {
      i += *used - 1;
      return {};
    }
  }
  return OptionFailure{OptionError::UnknownOption, "unknown option '" + args[i] + "'"};
}

}  // namespace

Result<Options, Error<OptionError>> parse_options(std::span<const std::string> args,
                                                  std::span<OptionExtension* const> extensions) {
  Options o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    Status<OptionFailure> st;
    if (a == "--help" || a == "-h") {
      o.help = true;
    } else if (a == "--virtual-time") {
      o.virtual_time = true;
    } else if (a == "--duration" || a == "--cycles" || a == "--rt-priority") {
      st = parse_number_option(args, i, o);
    } else if (is_path_option(a)) {
      st = parse_path_option(args, i, o);
    } else {
      st = parse_extension_option(args, i, extensions);
    }
    if (!st.ok()) return st.error();
  }
  for (auto* e : extensions) {
    if (auto st = e->validate(o); !st.ok()) return st.error();
  }
  return o;
}

}  // namespace vigil::sim

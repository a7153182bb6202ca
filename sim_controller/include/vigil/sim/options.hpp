// vigil-controller command line, with an extension hook for link options (DDS).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/sim/host_link.hpp"
#include "vigil/sim/params.hpp"

namespace vigil::sim {

struct Options {
  bool help = false;
  bool virtual_time = false;
  std::optional<double> duration_s;
  std::optional<std::uint64_t> cycles;
  std::filesystem::path cell_dir;     ///< empty: the reference cell
  std::filesystem::path params_file;  ///< empty: <cell>/params.yaml
  std::filesystem::path program_file;
  std::filesystem::path pendant_file;
  std::filesystem::path heartbeat_script;
  std::filesystem::path report_file;
  std::filesystem::path trace_file;
  int rt_priority = 80;  ///< SCHED_FIFO priority; 0: do not ask for RT
};

/// What a link extension gets to build its HostLink.
struct LinkContext {
  const Options& options;
  const SimParams& params;
  /// Published in every state so the watchdog can check it guards the same cell (docs/cell.md).
  std::array<std::uint8_t, kCellFingerprintBytes> cell_fingerprint{};
  std::array<char, kCellLabelChars> cell_label{};
};

/// A group of command-line options that can provide the HostLink (the DDS helper adds one;
/// register it in link_extensions() in src/options.cpp).
class OptionExtension {
 public:
  virtual ~OptionExtension() = default;
  /// Lines appended to --help.
  [[nodiscard]] virtual std::string help() const = 0;
  /// Tries args[i]; returns how many arguments it consumed (0: not this extension's), or -1
  /// with `error` set.
  virtual int parse(std::span<const std::string> args, std::size_t i, std::string& error) = 0;
  /// Checks the combination once all options are parsed (e.g. no DDS in virtual time).
  virtual bool validate(const Options& options, std::string& error) const = 0;
  /// Link `load_params` should pass the `link:` section to (may be empty).
  [[nodiscard]] virtual LinkSectionHook link_section_hook() { return {}; }
  /// The HostLink, or nullptr when this extension is not active for this run. Called once
  /// at init (may allocate); the returned link must follow HostLink's rules.
  virtual Result<std::unique_ptr<HostLink>, std::string> make_link(const LinkContext& ctx) = 0;
  /// True when the link delivers heartbeats (turns heartbeat supervision on).
  [[nodiscard]] virtual bool provides_heartbeats() const = 0;
};

/// The extensions compiled into vigil-controller (src/options.cpp, one place).
std::vector<OptionExtension*> link_extensions();

/// Parses argv[1..]; error text names the option.
Result<Options, std::string> parse_options(std::span<const std::string> args,
                                           std::span<OptionExtension* const> extensions);
std::string usage(std::span<OptionExtension* const> extensions);

}  // namespace vigil::sim

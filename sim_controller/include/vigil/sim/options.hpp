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
#include "vigil/params/controller_params.hpp"
#include "vigil/sim/host_link.hpp"

namespace vigil::sim {

/// What is wrong with a command line (exit status 2, docs/cli.md).
enum class OptionError : std::uint8_t {
  MissingValue,   ///< an option without its value or path
  BadValue,       ///< a value that is not a number or out of range
  UnknownOption,  ///< an argument no parser knows
  Conflict,       ///< options that cannot be combined
};
[[nodiscard]] const char* to_string(OptionError e) noexcept;

/// What is wrong when building the host link (exit status 1).
enum class LinkError : std::uint8_t { CreateFailed };
[[nodiscard]] const char* to_string(LinkError e) noexcept;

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
  const vigil::params::ControllerParams& params;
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
  /// Tries args[i]; how many arguments it consumed (0: not this extension's).
  virtual Result<std::size_t, Error<OptionError>> parse(std::span<const std::string> args,
                                                        std::size_t i) = 0;
  /// Checks the combination once all options are parsed (e.g. no DDS in virtual time).
  [[nodiscard]] virtual Status<Error<OptionError>> validate(const Options& options) const = 0;
  /// The HostLink, or nullptr when this extension is not active for this run. Called once
  /// at init (may allocate); the returned link must follow HostLink's rules.
  virtual Result<std::unique_ptr<HostLink>, Error<LinkError>> make_link(const LinkContext& ctx) = 0;
  /// True when the link delivers heartbeats (turns heartbeat supervision on).
  [[nodiscard]] virtual bool provides_heartbeats() const = 0;
};

/// The extensions compiled into vigil-controller (src/options.cpp, one place).
std::vector<OptionExtension*> link_extensions();

/// Parses argv[1..]; the error message names the option.
Result<Options, Error<OptionError>> parse_options(std::span<const std::string> args,
                                                  std::span<OptionExtension* const> extensions);
std::string usage(std::span<OptionExtension* const> extensions);

}  // namespace vigil::sim

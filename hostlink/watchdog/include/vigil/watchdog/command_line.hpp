// vigil-watchdog's command line and main, with an extension hook (as vigil-controller's
// OptionExtension, sim_controller/include/vigil/sim/options.hpp). The product executable
// vigil-watchdog has no extension; the harness executable vigil-watchdog-impaired is the same
// main with the link-impairment extension (hostlink/watchdog/impaired/, docs/link.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "vigil/core/result.hpp"
#include "vigil/watchdog/runtime.hpp"

namespace vigil::watchdog {

/// What is wrong with an extension's option (exit status 2, docs/cli.md).
enum class OptionError : std::uint8_t { BadValue = 0 };
const char* to_string(OptionError e) noexcept;

/// A group of options a build adds to the watchdog's runtime, and what they put into the run.
class RuntimeExtension {
 public:
  RuntimeExtension() = default;
  RuntimeExtension(const RuntimeExtension&) = delete;
  RuntimeExtension& operator=(const RuntimeExtension&) = delete;
  RuntimeExtension(RuntimeExtension&&) = delete;
  RuntimeExtension& operator=(RuntimeExtension&&) = delete;
  virtual ~RuntimeExtension() = default;
  /// Lines appended to --help (after the link's options).
  [[nodiscard]] virtual std::string help() const = 0;
  /// Tries args[i]; how many arguments it consumed (0: not this extension's). The error's
  /// message names the option.
  virtual Result<std::size_t, Error<OptionError>> parse(std::span<const std::string> args,
                                                        std::size_t i) = 0;
  /// Once every option is parsed: puts what the extension provides into the run (e.g. the
  /// link's fault models, options.link.faults). What it installs must outlive run().
  virtual void configure(RuntimeOptions& options) = 0;
};

/// Parses the runtime's options (the link's, the extensions', the loop's; the rest go to
/// options.monitor_args for make_monitor). An exit code when main must end now: 0 after --help,
/// 2 on a bad option (the message printed). `program` names the executable in the usage line.
std::optional<int> parse_options(std::span<const std::string> args, RuntimeOptions& options,
                                 std::span<RuntimeExtension* const> extensions,
                                 const char* program);

/// The whole of vigil-watchdog's main: options, extensions, the Monitor, signals, run().
int watchdog_main(std::span<const std::string> args, std::span<RuntimeExtension* const> extensions,
                  const char* program);

}  // namespace vigil::watchdog

// Command-line options shared by vigil-controller, vigil-watchdog and vigil-view: --domain,
// --dds-config, --security, --insecure (docs/link.md, docs/security.md). The --link-* impairment
// flags are the harness's (common/harness/impairment).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "vigil/core/result.hpp"
#include "vigil/wire/security.hpp"

namespace vigil::wire {

struct LinkOptions {
  std::uint32_t domain_id = 0;
  bool domain_set = false;
  std::string dds_config;      ///< empty: CYCLONEDDS_URI if set, else the shipped loopback config
  SecurityOptions security{};  ///< --security DIR, --insecure (docs/security.md)
};

/// Why a link option was refused.
enum class LinkOptionError {
  MissingValue,     ///< "--flag" last, without its value
  UnexpectedValue,  ///< "--insecure=..."
  BadValue,         ///< a domain id out of 0..230, an empty file or folder name
};

/// Tries args[i] ("--flag VALUE" or "--flag=VALUE"). How many arguments it consumed (0: not a
/// link option); the error names the option.
[[nodiscard]] Result<std::size_t, Error<LinkOptionError>> parse_link_option(
    std::span<const std::string> args, std::size_t i, LinkOptions& options);
/// Help lines for these options.
std::string link_options_help();

}  // namespace vigil::wire

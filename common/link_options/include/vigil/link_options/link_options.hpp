// Command-line options shared by vigil-controller, vigil-watchdog and vigil-view: --domain,
// --dds-config, --security, --insecure (docs/link.md, docs/security.md). The --link-* impairment
// flags are the harness's (common/harness/impairment).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "vigil/wire/security.hpp"

namespace vigil::wire {

struct LinkOptions {
  std::uint32_t domain_id = 0;
  bool domain_set = false;
  std::string dds_config;      ///< empty: CYCLONEDDS_URI if set, else the shipped loopback config
  SecurityOptions security{};  ///< --security DIR, --insecure (docs/security.md)
};

/// Tries args[i] ("--flag VALUE" or "--flag=VALUE"). Returns how many arguments it consumed
/// (0: not a link option), or -1 with `error` naming the option.
int parse_link_option(std::span<const std::string> args, std::size_t i, LinkOptions& options,
                      std::string& error);
/// Help lines for these options.
std::string link_options_help();

}  // namespace vigil::wire

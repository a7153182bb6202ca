// --domain, --dds-config, --security and --insecure parsing.
#include "vigil/link_options/link_options.hpp"

#include "vigil/core/parse_number.hpp"

namespace vigil::wire {

namespace {
using Err = Error<LinkOptionError>;
}  // namespace

Result<std::size_t, Err> parse_link_option(std::span<const std::string> args, std::size_t i,
                                           LinkOptions& o) {
  const std::string& a = args[i];
  if (a.rfind("--", 0) != 0) return std::size_t{0};
  std::string name = a.substr(2);
  std::string value;
  bool inline_value = false;
  if (const auto eq = name.find('='); eq != std::string::npos) {
    value = name.substr(eq + 1);
    name.resize(eq);
    inline_value = true;
  }
  if (name == "insecure") {
    if (inline_value) {
      return Err{LinkOptionError::UnexpectedValue, "--insecure takes no value"};
    }
    o.security.insecure = true;
    return std::size_t{1};
  }
  if (name != "domain" && name != "dds-config" && name != "security") return std::size_t{0};
  if (!inline_value) {
    if (i + 1 >= args.size()) {
      return Err{LinkOptionError::MissingValue, "--" + name + ": missing value"};
    }
    value = args[i + 1];
  }
  const std::size_t used = inline_value ? 1 : 2;
  if (name == "domain") {
    const auto d = parse_int<std::uint32_t>(value, 0, 230);
    if (!d) {
      return Err{LinkOptionError::BadValue,
                 describe_number_error("--domain", value, d.error(), "a DDS domain id in 0..230")};
    }
    o.domain_id = *d;
    o.domain_set = true;
    return used;
  }
  if (name == "dds-config") {
    if (value.empty()) {
      return Err{LinkOptionError::BadValue, "--dds-config: empty file name"};
    }
    o.dds_config = value;
    return used;
  }
  if (value.empty()) {
    return Err{LinkOptionError::BadValue, "--security: empty folder name"};
  }
  o.security.dir = value;
  return used;
}

std::string link_options_help() {
  return R"(DDS link (docs/link.md):
  --domain N                 DDS domain id, 0..230 (default 0)
  --dds-config FILE          Cyclone DDS XML configuration (default: CYCLONEDDS_URI if set,
                             else the built-in loopback-only configuration)
  --security DIR             DDS Security folder: CA, role identity, signed governance and
                             permissions (default: $VIGIL_SECURITY_DIR if set, else the build's
                             development PKI, docs/security.md)
  --insecure                 no DDS Security (experiments only: warns on every start)
)";
}

}  // namespace vigil::wire

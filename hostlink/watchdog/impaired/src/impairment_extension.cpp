// The watchdog's link-impairment extension (impairment_extension.hpp).
#include "vigil/watchdog/impairment_extension.hpp"

namespace vigil::watchdog {

std::string ImpairmentExtension::help() const { return wire::impairment_options_help(); }

Result<std::size_t, Error<OptionError>> ImpairmentExtension::parse(
    std::span<const std::string> args, std::size_t i) {
  auto n = wire::parse_impairment_option(args, i, plan_);
  if (!n) return Error<OptionError>{OptionError::BadValue, n.error().message};
  return *n;
}

void ImpairmentExtension::configure(RuntimeOptions& options) {
  options.link.faults = wire::link_faults(plan_, models_);
}

}  // namespace vigil::watchdog

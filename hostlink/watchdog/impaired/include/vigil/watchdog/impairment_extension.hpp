// The watchdog's link-impairment extension (harness): the --link-* options (docs/link.md, "Link
// impairment") and an ImpairmentModel per impaired direction installed in the watchdog's link.
// vigil-watchdog-impaired is vigil-watchdog's main with it; the product never links it.
#pragma once

#include <array>
#include <span>
#include <string>

#include "vigil/impairment/impairment.hpp"
#include "vigil/watchdog/command_line.hpp"

namespace vigil::watchdog {

class ImpairmentExtension final : public RuntimeExtension {
 public:
  [[nodiscard]] std::string help() const override;
  Result<std::size_t, Error<OptionError>> parse(std::span<const std::string> args,
                                                std::size_t i) override;
  /// Installs the models of the directions the plan impairs (none: the link stays clean).
  void configure(RuntimeOptions& options) override;
  [[nodiscard]] const wire::ImpairmentPlan& plan() const noexcept { return plan_; }

 private:
  wire::ImpairmentPlan plan_{};
  std::array<wire::ImpairmentModel, 2> models_{};
};

}  // namespace vigil::watchdog

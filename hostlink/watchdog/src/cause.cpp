// Cause names (cause.hpp).
#include "vigil/watchdog/cause.hpp"

namespace vigil::watchdog {

const char* to_string(Cause c) noexcept {
  switch (c) {
    case Cause::None:
      return "none";
    case Cause::PredictedViolation:
      return "predicted_violation";
    case Cause::Unproven:
      return "unproven_within_budget";
    case Cause::QueryFailed:
      return "query_failed";
    case Cause::LinkFault:
      return "link_fault";
    case Cause::FrozenController:
      return "frozen_controller";
  }
  return "?";
}

}  // namespace vigil::watchdog

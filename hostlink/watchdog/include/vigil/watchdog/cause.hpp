// Why the watchdog stopped, slowed or warned: one cause per decision, for event lines, the
// report's counts by cause and the battery summary (docs/reports/watchdog-report.md).
#pragma once

#include <cstddef>
#include <cstdint>

namespace vigil::watchdog {

enum class Cause : std::uint8_t {
  None = 0,
  PredictedViolation = 1,  ///< a pair's predicted clearance enters its d_low
  Unproven = 2,            ///< the query budget ran out before a segment was proven clear
  QueryFailed = 3,         ///< a geometry query failed (counts as a collision)
  LinkFault = 4,         ///< the controller itself stopped or slowed for its heartbeat supervision
  FrozenController = 5,  ///< no new state for longer than the frozen-controller time
};
inline constexpr std::size_t kCauseCount = 6;

/// Report key: "none", "predicted_violation", "unproven_within_budget", "query_failed",
/// "link_fault", "frozen_controller".
[[nodiscard]] const char* to_string(Cause c) noexcept;

}  // namespace vigil::watchdog

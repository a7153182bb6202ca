// What the controller's DDS endpoint publishes, built from a firmware cycle's output: one
// conversion, used by the endpoint (dds_host_link.cpp), the offline program check and the
// watchdog's closed-loop tests, so that those test exactly what is sent.
#pragma once

#include <cstdint>

#include "vigil/firmware/types.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::sim {

/// The state sample of one cycle. Filled: everything the firmware knows. Left to the endpoint:
/// seq, publish_time_ns and the heartbeat echo (echo_*), which belong to the link.
[[nodiscard]] wire::RobotState to_wire_state(const firmware::StepOutput& out,
                                             std::uint8_t dof) noexcept;

}  // namespace vigil::sim

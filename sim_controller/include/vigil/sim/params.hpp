// Controller parameters: the reference cell's params.yaml parsed into firmware::ControllerConfig.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/reader.hpp"
#include "vigil/firmware/config.hpp"
#include "vigil/params/controller_sections.hpp"

namespace vigil::sim {

/// The `link:` section (what the controller publishes and how often).
struct LinkParams {
  std::uint32_t publish_every_cycles = 2;  ///< state every N cycles (2 = 32 ms, as in the paper)
};

struct SimParams {
  firmware::ControllerConfig controller;
  LinkParams link;
  /// Emulated servo: 0 = the measured joints follow the command with exactly one cycle of lag;
  /// > 0 = critically damped second-order servo with this bandwidth (Hz). docs/controller.md.
  double servo_bandwidth_hz = 0.0;
  std::vector<std::string> obstacle_names;  ///< native_obstacles[i].name, for messages
};

/// Extra keys of the `link:` section read by a link extension (e.g. DDS); called with the
/// section's reader before finish(), so keys it does not consume are still errors.
using LinkSectionHook = params::LinkSectionHook;

/// Reads `controller`, `heartbeat`, `noise`, `native_obstacles` and `link` and skips the other
/// known sections. Arm kinematics and joint limits come from the cell; YAML values override
/// speeds and accelerations. Every error names file:line:column and the key path.
config::ConfigResult<SimParams> load_params(const std::filesystem::path& file,
                                            const cell::CellModel& cell,
                                            const LinkSectionHook& link_hook = {});
config::ConfigResult<SimParams> load_params_text(const std::string& text, const std::string& origin,
                                                 const cell::CellModel& cell,
                                                 const LinkSectionHook& link_hook = {});

/// Parameter file of a cell folder (`params.yaml`).
std::filesystem::path default_params_file(const std::filesystem::path& cell_dir);

}  // namespace vigil::sim

// The controller's parameters: a cell's params.yaml parsed into firmware::ControllerConfig, with
// the servo bandwidth, the native obstacles' names and the link's publish rate (docs/params.md).
// vigil-controller runs with them; vigil-check program replays the controller with them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/reader.hpp"
#include "vigil/firmware/config.hpp"

namespace vigil::params {

/// The `link:` section (what the controller publishes and how often).
struct LinkParams {
  std::uint32_t publish_every_cycles = 2;  ///< state every N cycles (2 = 32 ms, as in the paper)
};

struct ControllerParams {
  firmware::ControllerConfig controller;
  LinkParams link;
  /// The robot's servo: 0 = the measured joints follow the command with exactly one cycle of
  /// lag; > 0 = critically damped second-order servo with this bandwidth (Hz), docs/controller.md
  /// (servo::ServoModel).
  double servo_bandwidth_hz = 0.0;
  std::vector<std::string> obstacle_names;  ///< native_obstacles[i].name, for messages
};

/// Reads `controller`, `heartbeat`, `noise`, `native_obstacles` and `link`
/// (read_controller_sections) and skips the other known sections. Arm kinematics and joint limits
/// come from the cell; YAML values override speeds and accelerations; firmware::check_config must
/// accept the result. Every error names file:line:column and the key path.
config::ConfigResult<ControllerParams> load_controller_params(const std::filesystem::path& file,
                                                              const cell::CellModel& cell);
config::ConfigResult<ControllerParams> load_controller_params_text(const std::string& text,
                                                                   const std::string& origin,
                                                                   const cell::CellModel& cell);

/// Parameter file of a cell folder (`params.yaml`).
std::filesystem::path default_params_file(const std::filesystem::path& cell_dir);

}  // namespace vigil::params

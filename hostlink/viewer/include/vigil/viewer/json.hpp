// The JSON vigil-view serves: a state sample, a diagnostics sample, the cell for drawing, and
// the closest pair's witness points (docs/tools/vigil-view.md lists every field).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/types.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::viewer {

[[nodiscard]] nlohmann::json state_json(const wire::RobotState& s);
[[nodiscard]] nlohmann::json diag_json(const wire::Diagnostics& d);

/// The cell for the page: links with their collision shapes (in the link frame), the joints of
/// the kinematic tree (origin, axis, q index) and the arm's tool offset. Meshes are named by
/// URL (`url_prefix`<n>.<ext>); `mesh_files` receives URL -> file for the server.
[[nodiscard]] nlohmann::json cell_json(const cell::CellModel& cell,
                                       std::map<std::string, std::filesystem::path>& mesh_files,
                                       const std::string& url_prefix = "/cell/mesh/");

/// The closest pair of the whole cell at given joints, with its witness points (world, m), from
/// the viewer's own Scene of the cell: nothing on the watchdog's decision path.
class Witness {
 public:
  explicit Witness(const cell::CellModel& cell);
  /// {"pair", "clearance_mm", "a": [x,y,z], "b": [x,y,z]} or null when the scene has no pair.
  [[nodiscard]] nlohmann::json at(const JointArray& q);
  [[nodiscard]] bool ok() const noexcept { return scene_ != nullptr; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

 private:
  std::unique_ptr<geometry::Scene> scene_;
  std::vector<std::string> names_;
  geometry::ClearanceResult result_{};
  std::string error_;
};

/// Milliseconds from metres, null when not finite.
[[nodiscard]] nlohmann::json mm_or_null(double m);

}  // namespace vigil::viewer

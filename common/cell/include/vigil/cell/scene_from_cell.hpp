// The collision scene of a cell: the bridge from the URDF/SRDF model (cell) to the geometry
// engine, so that geometry itself knows nothing of cell files.
#pragma once

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/result.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::cell {

/// All collision elements of the cell (meshes become hulls), pairs without same-link,
/// adjacent-link, SRDF-disabled and rigidly-connected pairs. Heap: call at init.
[[nodiscard]] Result<geometry::Scene, geometry::GeometryResultError> scene_from_cell(
    const CellModel& cell, const geometry::SceneOptions& options = {});

}  // namespace vigil::cell

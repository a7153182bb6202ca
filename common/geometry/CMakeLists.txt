# Collision geometry: shapes, hulls (qhull), bounding volumes, GJK, EPA, scene clearance.
# The scene poses bodies through the kinematics tree; a cell's scene is built by
# cell::scene_from_cell (common/cell), so geometry knows nothing of cell files.
add_library(vigil_geometry STATIC
  src/bounds.cpp
  src/distance.cpp
  src/hull.cpp
  src/mesh_io.cpp
  src/scene.cpp
  src/shape.cpp
)
add_library(vigil::geometry ALIAS vigil_geometry)
target_include_directories(vigil_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_geometry PUBLIC vigil::core vigil::kinematics PRIVATE Qhull::qhull_r)
vigil_target_defaults(vigil_geometry)

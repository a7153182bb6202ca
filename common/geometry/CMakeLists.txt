# Collision geometry: shapes, hulls (qhull), bounding volumes, GJK, EPA, scene clearance.
add_library(vigil_geometry STATIC
  src/bounds.cpp src/distance.cpp src/hull.cpp src/mesh_io.cpp src/scene.cpp src/shape.cpp)
add_library(vigil::geometry ALIAS vigil_geometry)
target_include_directories(vigil_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_geometry PUBLIC vigil::core PRIVATE Qhull::qhull_r)
# The scene poses bodies through the kinematics tree and reads CellModel data (header only).
if(TARGET vigil::kinematics)
  target_link_libraries(vigil_geometry PUBLIC vigil::kinematics)
else()
  target_include_directories(vigil_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../kinematics/include)
endif()
if(TARGET vigil::cell)
  target_link_libraries(vigil_geometry PUBLIC vigil::cell)
else()
  target_include_directories(vigil_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../cell/include)
endif()
vigil_target_defaults(vigil_geometry)

# Geometry tests: analytic and FCL oracles over seeded random pairs, pinned failure cases.
if(NOT TARGET vigil::geometry OR NOT TARGET vigil::kinematics)
  return()
endif()
vigil_add_test(NAME test_geometry_distance LABEL unit
  SOURCES test_distance.cpp
  LIBS vigil::geometry fcl)
if(TARGET vigil::cell)
  vigil_add_test(NAME test_geometry_penetration LABEL unit
    SOURCES test_penetration.cpp
    LIBS vigil::geometry vigil::cell fcl)
  vigil_add_test(NAME test_geometry_scene LABEL unit
    SOURCES test_scene.cpp
    LIBS vigil::geometry vigil::cell fcl)
  # Generated cells of many bodies (scale benchmarks, tests/bench/bench_scale.cpp).
  add_library(vigil_scale_cell STATIC scale_cell.cpp)
  vigil_target_defaults(vigil_scale_cell)
  target_include_directories(vigil_scale_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(vigil_scale_cell PUBLIC vigil::geometry vigil::cell)
  vigil_add_test(NAME test_geometry_scale LABEL unit
    SOURCES test_scale.cpp
    LIBS vigil_scale_cell vigil::geometry vigil::cell)
endif()
vigil_add_test(NAME test_geometry_shapes LABEL unit
  SOURCES test_shapes.cpp
  LIBS vigil::geometry)

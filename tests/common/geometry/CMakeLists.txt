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
endif()
vigil_add_test(NAME test_geometry_shapes LABEL unit
  SOURCES test_shapes.cpp
  LIBS vigil::geometry)

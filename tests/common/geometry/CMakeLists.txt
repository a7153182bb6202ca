# Geometry tests: analytic and FCL oracles over seeded random pairs, pinned failure cases.
vigil_add_test(NAME test_geometry_distance LABEL unit
  SOURCES test_distance.cpp
  LIBS vigil::geometry fcl)
vigil_add_test(NAME test_geometry_penetration LABEL unit
  SOURCES test_penetration.cpp
  LIBS vigil::geometry vigil::cell fcl)
# Own binary for the no-heap query test: the allocation hook replaces the global allocators.
vigil_add_test(NAME test_geometry_scene LABEL unit
  SOURCES test_scene.cpp
  LIBS vigil::geometry vigil::cell vigil::alloc_hook fcl)
vigil_add_test(NAME test_geometry_scale LABEL unit
  SOURCES test_scale.cpp
  LIBS vigil::scale_cell vigil::geometry vigil::cell)
vigil_add_test(NAME test_geometry_shapes LABEL unit
  SOURCES test_shapes.cpp
  LIBS vigil::geometry)

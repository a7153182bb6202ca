vigil_add_test(NAME test_planner LABEL unit
  SOURCES test_table_planner.cpp test_constraints.cpp test_scan_pattern.cpp test_map_image.cpp
          test_cell_planner.cpp
  LIBS vigil::planner)

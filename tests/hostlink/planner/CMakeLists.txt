vigil_add_test(NAME test_planner LABEL unit
  SOURCES test_table_planner.cpp test_constraints.cpp test_scan_pattern.cpp test_map_image.cpp
          test_bitmap_font.cpp test_cell_planner.cpp test_plan_run.cpp
  LIBS vigil::planner)
# The font table is private to the planner's map pictures (hostlink/planner/src).
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/hostlink/planner/src)

# End to end with the emulator (vigil-plan, vigil-controller, vigil-check; the program parser).
vigil_add_test(NAME test_planner_emulator LABEL integration TIMEOUT 600
  SOURCES test_plan_emulator.cpp
  LIBS vigil::program vigil::geometry vigil::cell nlohmann_json::nlohmann_json)
add_dependencies(test_planner_emulator vigil-check vigil-controller vigil-plan)

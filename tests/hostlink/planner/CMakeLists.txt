vigil_add_test(NAME test_planner LABEL unit
  SOURCES test_table_planner.cpp test_constraints.cpp test_scan_pattern.cpp test_map_image.cpp
          test_cell_planner.cpp test_plan_run.cpp
  LIBS vigil::planner)

# End to end with the emulator (needs vigil-controller and its program parser).
if(TARGET vigil-controller AND TARGET vigil::sim AND TARGET vigil-plan)
  vigil_add_test(NAME test_planner_emulator LABEL integration TIMEOUT 600
    SOURCES test_plan_emulator.cpp
    LIBS vigil::sim vigil::geometry vigil::cell nlohmann_json::nlohmann_json)
  add_dependencies(test_planner_emulator vigil-plan vigil-controller)
  if(TARGET vigil-check)
    add_dependencies(test_planner_emulator vigil-check)
    target_compile_definitions(test_planner_emulator PRIVATE VIGIL_HAVE_CHECK=1)
  endif()
endif()

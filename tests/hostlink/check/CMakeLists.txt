# Runs the vigil-check executable (VIGIL_BIN_DIR is set by vigil_add_test).
vigil_add_test(NAME test_check_clearance LABEL integration
  SOURCES test_check_clearance.cpp
  LIBS vigil::core nlohmann_json::nlohmann_json)
add_dependencies(test_check_clearance vigil-check)

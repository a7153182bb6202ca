vigil_add_test(NAME test_sim_parsers LABEL unit
  SOURCES test_pendant.cpp test_heartbeat_script.cpp
  LIBS vigil::sim)
vigil_add_test(NAME test_sim_loop LABEL unit
  SOURCES test_loop.cpp
  LIBS vigil::sim nlohmann_json::nlohmann_json)
vigil_add_test(NAME test_sim_controller LABEL integration TIMEOUT 300
  SOURCES test_controller_exe.cpp
  LIBS vigil::sim nlohmann_json::nlohmann_json)
add_dependencies(test_sim_controller vigil-controller)

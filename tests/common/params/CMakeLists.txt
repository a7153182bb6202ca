if(NOT TARGET vigil::params OR NOT TARGET vigil::sim OR NOT TARGET vigil::watchdog OR NOT TARGET vigil::planner)
  return()
endif()
vigil_add_test(NAME test_params_shared LABEL unit
  SOURCES test_controller_sections.cpp
  LIBS vigil::params vigil::sim vigil::watchdog vigil::planner vigil::cell)

vigil_add_test(NAME test_params_shared LABEL unit
  SOURCES test_controller_sections.cpp test_controller_params.cpp
  LIBS vigil::params vigil::controller_params vigil::watchdog vigil::planner vigil::cell)

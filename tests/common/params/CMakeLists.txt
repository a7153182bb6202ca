vigil_add_test(NAME test_params_shared LABEL unit
  SOURCES test_controller_sections.cpp
  LIBS vigil::params vigil::sim vigil::watchdog vigil::planner vigil::cell)

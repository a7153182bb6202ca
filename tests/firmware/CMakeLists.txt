# Controller core tests (virtual time, ideal plant).
vigil_add_test(NAME test_firmware LABEL unit
  SOURCES test_auto.cpp test_stops.cpp test_heartbeat.cpp test_jog.cpp test_core.cpp test_next_motion.cpp test_echo.cpp
  LIBS vigil::firmware)
# Own binary: the allocation hook replaces the global allocation functions.
vigil_add_test(NAME test_firmware_alloc LABEL unit SOURCES test_alloc.cpp
  LIBS vigil::firmware vigil::alloc_hook)

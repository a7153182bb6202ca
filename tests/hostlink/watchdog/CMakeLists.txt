# Watchdog prediction and decision: fast unit tests (virtual time, in-process firmware).
vigil_add_test(NAME test_watchdog_prediction LABEL unit
  SOURCES test_jog_identifier.cpp test_swept_check.cpp test_decision.cpp test_action_sender.cpp test_link_health.cpp
  LIBS vigil::watchdog vigil::kinematics)
vigil_add_test(NAME test_watchdog_loop LABEL unit
  SOURCES test_closed_loop.cpp test_motion_bound.cpp
  LIBS vigil::watchdog vigil::firmware vigil::controller_params vigil::geometry vigil::cell)
# jog_eval: prints the identification tables of docs/reports/jog-identification.md.
add_executable(jog_eval jog_eval.cpp)
target_link_libraries(jog_eval PRIVATE vigil::watchdog vigil::firmware vigil::geometry vigil::cell)
vigil_target_defaults(jog_eval)
set_target_properties(jog_eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
# sd_notify of the systemd service against a test NOTIFY_SOCKET (docs/install.md).
vigil_add_test(NAME test_service_notify LABEL unit SOURCES test_service_notify.cpp LIBS vigil::watchdog)
# The command line and its extension hook, with the harness's impairment extension.
vigil_add_test(NAME test_watchdog_command_line LABEL unit SOURCES test_command_line.cpp
  LIBS vigil::watchdog vigil::watchdog_impairment)

# Watchdog prediction and decision: fast unit tests (virtual time, in-process firmware).
if(NOT TARGET vigil::watchdog OR NOT TARGET vigil::kinematics)
  return()
endif()
vigil_add_test(NAME test_watchdog_prediction LABEL unit
  SOURCES test_jog_identifier.cpp test_swept_check.cpp test_decision.cpp
  LIBS vigil::watchdog vigil::kinematics)
add_executable(jog_eval jog_eval.cpp)
target_link_libraries(jog_eval PRIVATE vigil::watchdog vigil::kinematics)
vigil_target_defaults(jog_eval)
set_target_properties(jog_eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Own binary: the allocation hook replaces the global allocators (no-heap real-time calls).
vigil_add_test(NAME test_kinematics LABEL unit SOURCES test_kinematics.cpp
  LIBS vigil::kinematics vigil::alloc_hook)
# Timing helper for the report (built, not registered with ctest).
add_executable(ik_timing ik_timing.cpp)
vigil_target_defaults(ik_timing)
target_link_libraries(ik_timing PRIVATE vigil::kinematics)
set_target_properties(ik_timing PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

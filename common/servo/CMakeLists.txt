# The model of the robot's servo (one-cycle lag or critically damped second order): the plant
# vigil-controller drives and vigil-check program replays the controller against. Pure,
# noexcept, heap-free.
add_library(vigil_servo STATIC
  src/servo_model.cpp
)
add_library(vigil::servo ALIAS vigil_servo)
target_include_directories(vigil_servo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_servo PUBLIC vigil::core vigil::firmware)
vigil_target_defaults(vigil_servo)
target_compile_options(vigil_servo PRIVATE -fno-exceptions)

# Controller core: deterministic step(), fixed memory (docs/firmware.md).
add_library(vigil_firmware STATIC
  src/controller.cpp
  src/to_string.cpp
)
add_library(vigil::firmware ALIAS vigil_firmware)
target_include_directories(vigil_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_firmware PUBLIC vigil::core vigil::protocol vigil::kinematics vigil::motion)
vigil_target_defaults(vigil_firmware)
target_compile_options(vigil_firmware PRIVATE -fno-exceptions)

# vigil-check: offline checks. One source file per subcommand (src/<name>.cpp registers itself
# through commands.hpp); main.cpp only dispatches.
add_executable(vigil-check
  src/clearance.cpp
  src/main.cpp
  src/program_check.cpp
)
target_include_directories(vigil-check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil-check PRIVATE
  vigil::cell
  vigil::config
  vigil::controller_params
  vigil::firmware
  vigil::geometry
  vigil::motion
  vigil::program
  vigil::servo
  vigil::watchdog
  nlohmann_json::nlohmann_json
)
vigil_target_defaults(vigil-check)

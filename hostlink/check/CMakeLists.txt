# vigil-check: offline checks. One source file per subcommand (src/<name>.cpp registers itself
# through commands.hpp); main.cpp only dispatches.
add_executable(vigil-check
  src/clearance.cpp
  src/main.cpp
  src/program_check.cpp
)
target_include_directories(vigil-check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# vigil::sim (the emulator's plant and params reader, for the program replay) and
# vigil::scenario (program templates) are harness: the two known exceptions of
# tests/tree/known_harness_links.txt.
target_link_libraries(vigil-check PRIVATE
  vigil::cell
  vigil::config
  vigil::firmware
  vigil::geometry
  vigil::motion
  vigil::program
  vigil::scenario
  vigil::sim
  vigil::watchdog
  nlohmann_json::nlohmann_json
)
vigil_target_defaults(vigil-check)

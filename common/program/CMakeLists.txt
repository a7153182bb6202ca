# The controller's program language (V+-like .prg, docs/formats/program.md): the one parser,
# used by vigil-controller and vigil-check program, so that both judge a program alike; and the
# program templates ({{ expr }}, docs/scenarios.md) vigil-check program and the battery render.
add_library(vigil_program STATIC
  src/program.cpp
  src/template.cpp
)
add_library(vigil::program ALIAS vigil_program)
target_include_directories(vigil_program PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_program PUBLIC vigil::core vigil::firmware vigil::kinematics)
vigil_target_defaults(vigil_program)

# vigil-check: offline checks. One source file per subcommand (src/<name>.cpp registers itself
# through commands.hpp); main.cpp only dispatches.
if(NOT TARGET vigil::geometry OR NOT TARGET vigil::cell)
  return()
endif()
file(GLOB VIGIL_CHECK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(vigil-check ${VIGIL_CHECK_SOURCES})
target_include_directories(vigil-check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil-check PRIVATE vigil::geometry vigil::cell nlohmann_json::nlohmann_json)
foreach(dep vigil::config vigil::motion vigil::firmware vigil::sim vigil::watchdog)
  if(TARGET ${dep})
    target_link_libraries(vigil-check PRIVATE ${dep})
  endif()
endforeach()
# Scenario templates ({{ expr }}): vigil-check program renders them (vigil::scenario is
# defined after this folder, so test for its folder, not its target).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../scenario/CMakeLists.txt)
  target_link_libraries(vigil-check PRIVATE vigil::scenario)
endif()
vigil_target_defaults(vigil-check)

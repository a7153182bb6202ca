# Scenario runner: scenario files, matrix expansion, process orchestration, verdicts,
# summary (markdown + JSON) and per-run SVG plots. Library + the vigil-scenario executable.
add_library(vigil_scenario STATIC
  src/scenario.cpp
  src/template.cpp
  src/reports.cpp
  src/verdict.cpp
  src/summary.cpp
  src/summary_html.cpp
  src/csv.cpp
  src/plot.cpp
  src/pair_series.cpp
  src/process.cpp
  src/runner.cpp)
add_library(vigil::scenario ALIAS vigil_scenario)
target_include_directories(vigil_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_scenario PUBLIC vigil::core nlohmann_json::nlohmann_json
                                     PRIVATE vigil::config yaml-cpp Threads::Threads vigil::watchdog vigil::geometry vigil::cell)
vigil_target_defaults(vigil_scenario)

add_executable(vigil-scenario app/main.cpp)
target_link_libraries(vigil-scenario PRIVATE vigil::scenario)
vigil_target_defaults(vigil-scenario)

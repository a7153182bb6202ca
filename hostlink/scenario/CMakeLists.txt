# Scenario runner: scenario files, matrix expansion, process orchestration, verdicts,
# summary (markdown + JSON) and per-run SVG plots. Library + the vigil-scenario executable.
# Harness: it exists to test the product (docs/architecture.md, "Product and harness").
add_library(vigil_harness_scenario STATIC
  src/pair_series.cpp
  src/plot.cpp
  src/process.cpp
  src/reports.cpp
  src/runner.cpp
  src/scenario.cpp
  src/summary.cpp
  src/summary_html.cpp
  src/verdict.cpp
)
add_library(vigil::scenario ALIAS vigil_harness_scenario)
target_include_directories(vigil_harness_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_harness_scenario PUBLIC vigil::core vigil::program vigil::text nlohmann_json::nlohmann_json
                                     PRIVATE vigil::config yaml-cpp Threads::Threads vigil::watchdog vigil::geometry vigil::cell)
vigil_target_defaults(vigil_harness_scenario)
vigil_harness(vigil_harness_scenario)

add_executable(vigil-scenario
  app/main.cpp
)
target_link_libraries(vigil-scenario PRIVATE vigil::scenario)
vigil_target_defaults(vigil-scenario)
vigil_harness(vigil-scenario)

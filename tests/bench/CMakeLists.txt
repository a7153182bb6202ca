# Benchmarks (Google Benchmark): every binary is named bench_* and lands in ${CMAKE_BINARY_DIR}/bin;
# tests/bench/run.sh runs them all and merges their JSON into bench-results.json.
# Add yours with vigil_add_bench(NAME bench_<area> SOURCES ... LIBS ...).
function(vigil_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  vigil_target_defaults(${B_NAME})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} benchmark::benchmark Threads::Threads)
  set_target_properties(${B_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endfunction()

# Merges the benchmark JSON files (not a benchmark itself: no bench_ prefix).
add_executable(vigil-bench-merge merge_bench.cpp)
vigil_target_defaults(vigil-bench-merge)
target_link_libraries(vigil-bench-merge PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(vigil-bench-merge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

vigil_add_bench(NAME bench_geometry SOURCES bench_geometry.cpp
  LIBS vigil::scale_cell vigil::geometry vigil::cell fcl ccd)
target_include_directories(bench_geometry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common/geometry)

# Cost against cell size: generated cells (vigil::scale_cell), FCL beside, the watchdog's
# per-sample work in virtual time (docs/geometry.md, "Scale").
vigil_add_bench(NAME bench_scale SOURCES bench_scale.cpp
  LIBS vigil::scale_cell vigil::watchdog vigil::firmware vigil::sim vigil::geometry vigil::cell fcl ccd)
target_include_directories(bench_scale PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common/geometry
                                               ${CMAKE_CURRENT_SOURCE_DIR}/../hostlink/watchdog)

# Real-time wake-up of the controller process against the raw clock_nanosleep loop, alone and
# with vigil-watchdog beside it (runs both executables; docs/link.md, "Benchmark").
vigil_add_bench(NAME bench_jitter SOURCES bench_jitter.cpp
  LIBS vigil::core vigil::rt nlohmann_json::nlohmann_json)
add_dependencies(bench_jitter vigil-controller vigil-watchdog)

# Controller core step cost (ns per cycle, p50/p99): busy AUTO straight lines and jogging.
vigil_add_bench(NAME bench_firmware SOURCES bench_firmware.cpp LIBS vigil::firmware)

# The watchdog's per-sample work over the battery's scenarios, recorded in the in-process closed
# loop (virtual time, no DDS) and replayed (docs/watchdog.md, "Costs").
vigil_add_bench(NAME bench_watchdog SOURCES bench_watchdog.cpp
  LIBS vigil::watchdog vigil::scenario vigil::sim vigil::controller_params vigil::program vigil::firmware vigil::geometry
       vigil::cell vigil::wire)
target_include_directories(bench_watchdog PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../hostlink/watchdog)

# The emulator process vigil-controller (harness: it stands in for the real controller and the
# robot; docs/architecture.md, "Product and harness"): loop, ground truth, pendant and heartbeat
# scripts, the controller's DDS endpoint, report. The product code it runs (firmware, program
# language, protocol, wire, the controller's parameters, the servo model) lives in product
# libraries.
add_library(vigil_harness_sim STATIC
  src/dds_extension.cpp
  src/dds_host_link.cpp
  src/ground_truth.cpp
  src/heartbeat_script.cpp
  src/loop.cpp
  src/options.cpp
  src/pendant.cpp
  src/report.cpp
  src/trace.cpp
)
add_library(vigil::sim ALIAS vigil_harness_sim)
target_include_directories(vigil_harness_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_harness_sim
  PUBLIC vigil::cell vigil::config vigil::controller_params vigil::firmware vigil::geometry
         vigil::impairment vigil::kinematics vigil::link_options vigil::params vigil::program
         vigil::rt vigil::servo vigil::wire
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
vigil_target_defaults(vigil_harness_sim)
vigil_harness(vigil_harness_sim)

add_executable(vigil-controller
  app/main.cpp
)
# The allocation hook counts the loop's allocations for the report (heap_allocations_after_init).
target_link_libraries(vigil-controller PRIVATE vigil::alloc_hook vigil::sim nlohmann_json::nlohmann_json)
vigil_target_defaults(vigil-controller)
vigil_harness(vigil-controller)

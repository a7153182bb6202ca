# The watchdog: library (prediction, decision, link glue, command line) and the vigil-watchdog
# executable (the product: no link impairment; the harness build is in impaired/).
add_library(vigil_watchdog STATIC
  src/action_sender.cpp
  src/auto_predictor.cpp
  src/cause.cpp
  src/command_line.cpp
  src/decision.cpp
  src/horizon.cpp
  src/jog_identifier.cpp
  src/link_health.cpp
  src/monitor_factory.cpp
  src/predictive_monitor.cpp
  src/runtime.cpp
  src/scene_oracle.cpp
  src/service_notify.cpp
  src/swept_check.cpp
  src/watchdog_params.cpp
)
add_library(vigil::watchdog ALIAS vigil_watchdog)
target_include_directories(vigil_watchdog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_watchdog
  PUBLIC vigil::cell vigil::config vigil::core vigil::geometry vigil::kinematics vigil::link
         vigil::link_options vigil::motion vigil::params vigil::rt vigil::wire
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads PkgConfig::SYSTEMD)
vigil_target_defaults(vigil_watchdog)

add_executable(vigil-watchdog
  app/main.cpp
)
target_link_libraries(vigil-watchdog PRIVATE vigil::watchdog nlohmann_json::nlohmann_json)
vigil_target_defaults(vigil-watchdog)

add_subdirectory(impaired)

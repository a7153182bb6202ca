# Real processes / real DDS on loopback (label integration). Each test uses its own DDS domain
# (110..119, 210..229) so parallel ctest runs never cross.
vigil_add_test(NAME test_link_endpoints LABEL integration TIMEOUT 60
  SOURCES test_link_endpoints.cpp
  LIBS vigil::sim vigil::link vigil::alloc_hook)
vigil_add_test(NAME test_watchdog_events LABEL integration TIMEOUT 180
  SOURCES test_watchdog_events.cpp
  LIBS vigil::wire nlohmann_json::nlohmann_json)
add_dependencies(test_watchdog_events vigil-controller vigil-scenario vigil-watchdog)
vigil_add_test(NAME test_two_processes LABEL integration TIMEOUT 120
  SOURCES test_two_processes.cpp
  LIBS vigil::wire nlohmann_json::nlohmann_json)
add_dependencies(test_two_processes vigil-controller vigil-watchdog)
# docs/cli.md for every executable (no DDS traffic: every case exits before the link opens).
vigil_add_test(NAME test_cli LABEL integration TIMEOUT 120 SOURCES test_cli.cpp)
add_dependencies(test_cli vigil-cellgen vigil-check vigil-controller vigil-plan vigil-scenario vigil-view
                 vigil-watchdog)
vigil_add_test(NAME test_cell_fingerprint LABEL integration TIMEOUT 120
  SOURCES test_cell_fingerprint.cpp
  LIBS vigil::wire nlohmann_json::nlohmann_json)
add_dependencies(test_cell_fingerprint vigil-controller vigil-watchdog)
# DDS Security (docs/security.md): domains 100..109.
vigil_add_test(NAME test_security LABEL integration TIMEOUT 240
  SOURCES test_security.cpp
  LIBS vigil::link_options vigil::wire vigil::scenario nlohmann_json::nlohmann_json OpenSSL::Crypto)
add_dependencies(test_security vigil-controller vigil-watchdog)
# The attacker participant (docs/link.md, "Attacks the tests make") and the tests that use it.
add_executable(vigil-attacker attacker.cpp)
vigil_target_defaults(vigil-attacker)
vigil_harness(vigil-attacker)
target_link_libraries(vigil-attacker PRIVATE vigil::wire vigil::core nlohmann_json::nlohmann_json)
vigil_add_test(NAME test_attacks LABEL integration TIMEOUT 180
  SOURCES test_attacks.cpp
  LIBS vigil::wire nlohmann_json::nlohmann_json)
add_dependencies(test_attacks vigil-attacker vigil-controller vigil-watchdog)
# Echo-age supervision and the decision in every heartbeat, with the watchdog's link impaired
# (docs/firmware.md, "Echo age"): domains 122..123. Labelled scenario: it judges real-time
# safety end to end, so it runs alone (RUN_SERIAL), not beside other tests on a 2-core runner.
vigil_add_test(NAME test_echo_link LABEL scenario TIMEOUT 120
  SOURCES test_echo_link.cpp
  LIBS vigil::scenario vigil::wire nlohmann_json::nlohmann_json)
add_dependencies(test_echo_link vigil-controller vigil-watchdog)
# vigil-view in headless Chromium (docs/tools/vigil-view.md): domains 168..175. Labelled
# scenario so it runs alone (RUN_SERIAL): it reads what the page drew, and beside other tests on
# 2 cores the software-rendered page redraws late (the replay pause check saw a frame drawn 1 s
# after the pause settled).
find_package(Boost 1.74 REQUIRED)
vigil_add_test(NAME test_viewer LABEL scenario TIMEOUT 300
  SOURCES test_viewer.cpp
  LIBS vigil::wire nlohmann_json::nlohmann_json Boost::boost PNG::PNG)
add_dependencies(test_viewer vigil-controller vigil-view vigil-watchdog)

# The installed tree, the systemd units, the Debian package and the service protocol of
# vigil-watchdog (docs/install.md).
vigil_add_test(NAME test_install LABEL integration TIMEOUT 900
  SOURCES test_install.cpp test_service_watchdog.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_install PRIVATE VIGIL_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(test_install vigil-check vigil-controller vigil-plan vigil-scenario vigil-view vigil-watchdog)

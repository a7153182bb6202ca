# Tests mirror the source folders; benchmarks live in tests/bench (built, not run by ctest);
# tests/harness holds what the tests share (allocation hook, scale cells, source folder).
add_subdirectory(harness)
add_subdirectory(common)
add_subdirectory(firmware)
add_subdirectory(sim_controller)
add_subdirectory(hostlink)
add_subdirectory(scenario)
add_subdirectory(integration)
add_subdirectory(install)
add_subdirectory(fuzz)
add_subdirectory(tree)
if(VIGIL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Enforced habits (docs/style.md): every C/C++ file formatted, the product and harness clean
# under .clang-tidy. The tidy run uses both cores (xargs -P), so ctest gives it both.
add_test(NAME lint.clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh format)
add_test(NAME lint.clang_tidy
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh tidy ${CMAKE_BINARY_DIR})
set_tests_properties(lint.clang_format lint.clang_tidy PROPERTIES LABELS lint)
set_tests_properties(lint.clang_tidy PROPERTIES PROCESSORS 2 TIMEOUT 1800)

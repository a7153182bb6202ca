# Tests mirror the source folders; benchmarks live in tests/bench (built, not run by ctest).
vigil_add_subdirectories(common firmware sim_controller hostlink scenario integration install fuzz)
if(VIGIL_BUILD_BENCH)
  vigil_add_subdirectories(bench)
endif()

# Enforced habits (docs/style.md): every C/C++ file formatted, the product and harness clean
# under .clang-tidy. The tidy run uses both cores (xargs -P), so ctest gives it both.
add_test(NAME lint.clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh format)
add_test(NAME lint.clang_tidy
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/lint.sh tidy ${CMAKE_BINARY_DIR})
set_tests_properties(lint.clang_format lint.clang_tidy PROPERTIES LABELS lint)
set_tests_properties(lint.clang_tidy PROPERTIES PROCESSORS 2 TIMEOUT 1800)

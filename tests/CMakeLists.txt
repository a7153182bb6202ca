# Tests mirror the source folders; benchmarks live in tests/bench (built, not run by ctest).
vigil_add_subdirectories(common firmware sim_controller hostlink scenario integration install fuzz)
if(VIGIL_BUILD_BENCH)
  vigil_add_subdirectories(bench)
endif()

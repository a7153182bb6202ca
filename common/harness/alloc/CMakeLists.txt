# The allocation-counting hook (harness): an OBJECT library, so that the replaced global
# allocation functions are linked into every executable that links it, never into a library.
add_library(vigil_harness_alloc OBJECT
  src/alloc_counter.cpp
  src/alloc_hook.cpp
)
add_library(vigil::alloc_hook ALIAS vigil_harness_alloc)
target_include_directories(vigil_harness_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
vigil_target_defaults(vigil_harness_alloc)
vigil_harness(vigil_harness_alloc)

# Link impairment (harness): delay, jitter, loss, outages, duplication, reordering and timelines
# applied to the DDS link in both directions, for tests and scenarios (docs/link.md): the
# FaultModel behind the product's seam (vigil/wire/link_faults.hpp) and the --link-* options.
add_library(vigil_harness_impairment STATIC
  src/impairment.cpp
)
add_library(vigil::impairment ALIAS vigil_harness_impairment)
target_include_directories(vigil_harness_impairment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_harness_impairment PUBLIC vigil::core vigil::wire)
vigil_target_defaults(vigil_harness_impairment)
vigil_harness(vigil_harness_impairment)

# What the tests share (harness, docs/architecture.md "Product and harness"): the source folder
# from the environment (vigil::test_support, linked by every vigil_add_test) and generated
# cells of many bodies (scale tests and benchmarks). The allocation hook is common/harness/alloc.
add_library(vigil_harness_test_support INTERFACE)
add_library(vigil::test_support ALIAS vigil_harness_test_support)
target_include_directories(vigil_harness_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
vigil_harness(vigil_harness_test_support)

add_library(vigil_harness_scale_cell STATIC
  scale_cell/scale_cell.cpp
)
add_library(vigil::scale_cell ALIAS vigil_harness_scale_cell)
target_include_directories(vigil_harness_scale_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/scale_cell)
target_link_libraries(vigil_harness_scale_cell PUBLIC vigil::cell vigil::geometry)
vigil_target_defaults(vigil_harness_scale_cell)
vigil_harness(vigil_harness_scale_cell)

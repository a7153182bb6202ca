# The watchdog's harness build (docs/link.md, "Link impairment"): the link-impairment extension
# of the watchdog's runtime, and vigil-watchdog-impaired = vigil-watchdog's main with it (the
# --link-* flags). Tests and the scenario runner use it; the package does not ship it.
add_library(vigil_harness_watchdog_impairment STATIC
  src/impairment_extension.cpp
)
add_library(vigil::watchdog_impairment ALIAS vigil_harness_watchdog_impairment)
target_include_directories(vigil_harness_watchdog_impairment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_harness_watchdog_impairment
  PUBLIC vigil::impairment vigil::watchdog nlohmann_json::nlohmann_json)
vigil_target_defaults(vigil_harness_watchdog_impairment)
vigil_harness(vigil_harness_watchdog_impairment)

add_executable(vigil-watchdog-impaired
  app/main.cpp
)
target_link_libraries(vigil-watchdog-impaired PRIVATE vigil::watchdog_impairment)
vigil_target_defaults(vigil-watchdog-impaired)
vigil_harness(vigil-watchdog-impaired)

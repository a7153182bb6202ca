# The link's command line (--domain, --dds-config, --security, --insecure), shared by
# vigil-controller, vigil-watchdog and vigil-view (docs/link.md; the --link-* impairment flags
# are the harness's, common/harness/impairment).
add_library(vigil_link_options STATIC
  src/link_options.cpp
)
add_library(vigil::link_options ALIAS vigil_link_options)
target_include_directories(vigil_link_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_link_options PUBLIC vigil::core vigil::wire)
vigil_target_defaults(vigil_link_options)

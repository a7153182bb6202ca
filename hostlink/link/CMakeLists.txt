# PC side of the link: state subscription, heartbeats, requests, RTT, sequence filtering.
add_library(vigil_link STATIC
  src/watchdog_link.cpp
)
add_library(vigil::link ALIAS vigil_link)
target_include_directories(vigil_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_link PUBLIC vigil::core vigil::link_options vigil::wire)
vigil_target_defaults(vigil_link)

# PC side of the link: state subscription, heartbeats, requests, RTT, sequence filtering.
file(GLOB VIGIL_LINK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(VIGIL_LINK_SOURCES)
  add_library(vigil_link STATIC ${VIGIL_LINK_SOURCES})
  target_include_directories(vigil_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(vigil_link PUBLIC vigil::core vigil::wire)
  vigil_target_defaults(vigil_link)
else()
  add_library(vigil_link INTERFACE)
  target_include_directories(vigil_link INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(vigil_link INTERFACE vigil::core vigil::wire)
endif()
add_library(vigil::link ALIAS vigil_link)

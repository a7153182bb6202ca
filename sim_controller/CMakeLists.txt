# The emulator process vigil-controller: loop, plant, program/pendant/heartbeat inputs, report.
foreach(dep vigil::firmware vigil::kinematics vigil::cell vigil::config)
  if(NOT TARGET ${dep})
    message(STATUS "sim_controller: skipped until ${dep} exists")
    return()
  endif()
endforeach()
get_target_property(_vigil_fw_type vigil_firmware TYPE)
if(_vigil_fw_type STREQUAL "INTERFACE_LIBRARY")
  message(STATUS "sim_controller: skipped until firmware has sources")
  return()
endif()

file(GLOB VIGIL_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM VIGIL_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/alloc_counter.cpp)
# Parts added by other modules build only when their dependency exists.
if(NOT TARGET vigil::wire)
  list(FILTER VIGIL_SIM_SOURCES EXCLUDE REGEX "/dds_[^/]*\\.cpp$")
endif()
# Ground truth (src/ground_truth.cpp, scenario work) needs the geometry engine.
if(NOT TARGET vigil::geometry)
  list(REMOVE_ITEM VIGIL_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/ground_truth.cpp)
endif()
add_library(vigil_sim STATIC ${VIGIL_SIM_SOURCES})
add_library(vigil::sim ALIAS vigil_sim)
target_include_directories(vigil_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_sim PUBLIC vigil::firmware vigil::cell vigil::kinematics vigil::config vigil::params vigil::rt
                                PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
foreach(dep vigil::geometry vigil::wire)
  if(TARGET ${dep})
    target_link_libraries(vigil_sim PUBLIC ${dep})
  endif()
endforeach()
if(TARGET vigil::wire AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/dds_extension.cpp)
  target_compile_definitions(vigil_sim PRIVATE VIGIL_SIM_HAVE_DDS=1)
endif()
vigil_target_defaults(vigil_sim)

# The allocation hook: only in executables (replaces global operator new / malloc).
add_library(vigil_sim_alloc_hook OBJECT src/alloc_counter.cpp)
target_link_libraries(vigil_sim_alloc_hook PRIVATE vigil::sim)
vigil_target_defaults(vigil_sim_alloc_hook)

file(GLOB VIGIL_SIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(vigil-controller ${VIGIL_SIM_APP_SOURCES} $<TARGET_OBJECTS:vigil_sim_alloc_hook>)
target_link_libraries(vigil-controller PRIVATE vigil::sim nlohmann_json::nlohmann_json)
vigil_target_defaults(vigil-controller)

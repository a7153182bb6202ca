# Scan planning for the arm and rotary table: constraint maps, Ray Shooting, DP optimum.
file(GLOB VIGIL_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(vigil_planner STATIC ${VIGIL_PLANNER_SOURCES})
add_library(vigil::planner ALIAS vigil_planner)
target_include_directories(vigil_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(vigil_planner PUBLIC vigil::core vigil::kinematics vigil::cell vigil::geometry vigil::config
                                           nlohmann_json::nlohmann_json
                                    PRIVATE vigil::params PNG::PNG)
vigil_target_defaults(vigil_planner)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
  add_executable(vigil-plan app/main.cpp)
  target_link_libraries(vigil-plan PRIVATE vigil::planner vigil::config nlohmann_json::nlohmann_json)
  vigil_target_defaults(vigil-plan)
endif()

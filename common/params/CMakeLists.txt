# The one reader of the controller's sections of params.yaml (controller, heartbeat, noise,
# native_obstacles, link), shared by vigil-controller, vigil-watchdog, vigil-check and vigil-plan so that
# a file is accepted or refused the same way by each (docs/params.md).
add_library(vigil_params STATIC
  src/controller_sections.cpp
)
add_library(vigil::params ALIAS vigil_params)
target_include_directories(vigil_params PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_params PUBLIC vigil::core vigil::config vigil::cell)
vigil_target_defaults(vigil_params)

# The controller's parameters: params.yaml -> firmware::ControllerConfig (+ servo bandwidth,
# obstacle names, link publish rate), for vigil-controller and vigil-check program.
add_library(vigil_controller_params STATIC
  src/controller_params.cpp
)
add_library(vigil::controller_params ALIAS vigil_controller_params)
target_include_directories(vigil_controller_params PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_controller_params PUBLIC vigil::params vigil::firmware vigil::cell
                                                     vigil::config)
vigil_target_defaults(vigil_controller_params)

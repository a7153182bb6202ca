add_library(vigil_core INTERFACE)
add_library(vigil::core ALIAS vigil_core)
target_include_directories(vigil_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_core INTERFACE Eigen3::Eigen)

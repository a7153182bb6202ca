# Forward kinematics of URDF trees and closed-form IK of the Viper-class arm (no heap, noexcept).
add_library(vigil_kinematics STATIC
  src/arm.cpp
  src/tree.cpp
)
add_library(vigil::kinematics ALIAS vigil_kinematics)
target_include_directories(vigil_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_kinematics PUBLIC vigil::core)
vigil_target_defaults(vigil_kinematics)

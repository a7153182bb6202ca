# Move interpolation (eq. 1 / eq. 2) and the online path speed profile, shared by the
# firmware and the watchdog's AUTO prediction, and how a move becomes a motion request
# (move_planning.hpp), also for both. Pure, noexcept, heap-free.
add_library(vigil_motion STATIC
  src/move.cpp
  src/move_planning.cpp
  src/prediction_memo.cpp
  src/profile.cpp
)
add_library(vigil::motion ALIAS vigil_motion)
target_include_directories(vigil_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_motion PUBLIC vigil::core vigil::protocol vigil::kinematics)
vigil_target_defaults(vigil_motion)
target_compile_options(vigil_motion PRIVATE -fno-exceptions)

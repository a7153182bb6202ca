# Real-time set-up shared by vigil-controller and vigil-watchdog (mlockall, SCHED_FIFO).
add_library(vigil_rt STATIC
  src/realtime.cpp
)
add_library(vigil::rt ALIAS vigil_rt)
target_include_directories(vigil_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
vigil_target_defaults(vigil_rt)

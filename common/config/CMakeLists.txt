# Strict YAML reading: unknown keys and out-of-range values are errors with file:line:column.
add_library(vigil_config STATIC
  src/reader.cpp
  src/yaml_limits.cpp
)
add_library(vigil::config ALIAS vigil_config)
target_include_directories(vigil_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_config PUBLIC vigil::core PRIVATE yaml-cpp)
vigil_target_defaults(vigil_config)

# The controller protocol's vocabulary (enums and their name tables), shared by the firmware,
# the motion library, the wire messages and the watchdog. Header-only, real-time safe:
# include/vigil/protocol/{enum_names,vocabulary,parse_enum}.hpp.
add_library(vigil_protocol INTERFACE)
add_library(vigil::protocol ALIAS vigil_protocol)
target_include_directories(vigil_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vigil_protocol INTERFACE vigil::core)

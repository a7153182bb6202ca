# Wire: IDL topics (idlc), decoded C++ messages, RAII over the Cyclone C API, the loopback
# configuration and the link-impairment layer. Used by both processes.
idlc_generate(TARGET vigil_wire_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/vigil.idl
              DEFAULT_EXTENSIBILITY final)

# The shipped loopback configuration is compiled in, so no executable ever falls back to
# Cyclone's default (multicast on every interface) when the source tree is not around.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml VIGIL_LOOPBACK_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/loopback_config.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vigil_loopback_config.hpp @ONLY)

file(GLOB VIGIL_WIRE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The generated C file is compiled once, here (linking the INTERFACE target would compile it
# again into every consumer).
get_target_property(VIGIL_WIRE_IDL_SOURCES vigil_wire_idl INTERFACE_SOURCES)
add_library(vigil_wire STATIC ${VIGIL_WIRE_SOURCES} ${VIGIL_WIRE_IDL_SOURCES})
add_dependencies(vigil_wire vigil_wire_idl_generate)
add_library(vigil::wire ALIAS vigil_wire)
target_include_directories(vigil_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(vigil_wire PUBLIC vigil::core CycloneDDS::ddsc)
target_compile_definitions(vigil_wire PUBLIC
  VIGIL_LOOPBACK_CONFIG_FILE="${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml")
vigil_target_defaults(vigil_wire)

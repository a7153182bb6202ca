# Wire: IDL topics (idlc), decoded C++ messages, RAII over the Cyclone C API, the loopback
# configuration, DDS Security and the link's fault seam (link_faults.hpp: the release-at-due-time
# channel; the fault models are harness, common/harness/impairment). Used by both processes (the
# link's command line: common/link_options).
idlc_generate(TARGET vigil_wire_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/vigil.idl
              DEFAULT_EXTENSIBILITY final)

# The shipped loopback configuration is compiled in, so no executable ever falls back to
# Cyclone's default (multicast on every interface) when the source tree is not around.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml VIGIL_LOOPBACK_XML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/loopback_config.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vigil_loopback_config.hpp @ONLY)

# The generated C file is compiled once, here (linking the INTERFACE target would compile it
# again into every consumer).
get_target_property(VIGIL_WIRE_IDL_SOURCES vigil_wire_idl INTERFACE_SOURCES)
add_library(vigil_wire STATIC
  src/codec.cpp
  src/dds.cpp
  src/link_faults.cpp
  src/messages.cpp
  src/security.cpp
  ${VIGIL_WIRE_IDL_SOURCES}
)
add_dependencies(vigil_wire vigil_wire_idl_generate)
add_library(vigil::wire ALIAS vigil_wire)
target_include_directories(vigil_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(vigil_wire PUBLIC vigil::core vigil::protocol CycloneDDS::ddsc)
vigil_target_defaults(vigil_wire)

# DDS Security (docs/security.md): Cyclone's own plugins, certificates checked with libcrypto
# before Cyclone sees them, and the development PKI in <build>/security by default.
find_library(VIGIL_DDS_SECURITY_AUTH_LIB NAMES dds_security_auth PATH_SUFFIXES libddsc0debian
             DOC "Cyclone DDS authentication plugin (Debian: libddsc0debian)")
if(NOT VIGIL_DDS_SECURITY_AUTH_LIB)
  message(FATAL_ERROR "Cyclone DDS security plugins (libdds_security_auth.so) not found: install libddsc0debian")
endif()
get_filename_component(VIGIL_DDS_SECURITY_PLUGIN_DIR ${VIGIL_DDS_SECURITY_AUTH_LIB} DIRECTORY)
set(VIGIL_DEFAULT_SECURITY_DIR ${CMAKE_BINARY_DIR}/security)
target_link_libraries(vigil_wire PRIVATE OpenSSL::Crypto)
target_compile_definitions(vigil_wire PRIVATE
  VIGIL_DDS_SECURITY_PLUGIN_DIR="${VIGIL_DDS_SECURITY_PLUGIN_DIR}")
# Executables look for <prefix>/etc/vigil/security beside themselves (wire::default_security_dir,
# no path compiled in); in the build tree that is a link to the development PKI.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/etc/vigil)
file(CREATE_LINK ../../security ${CMAKE_BINARY_DIR}/etc/vigil/security SYMBOLIC)
# The development PKI: (re)made when the script or its templates change; ./vigil also runs the
# script before every build and test run, which renews certificates close to expiry.
set(VIGIL_DEV_PKI_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/security/make_dev_pki.sh)
add_custom_command(
  OUTPUT ${VIGIL_DEFAULT_SECURITY_DIR}/.templates
  COMMAND ${VIGIL_DEV_PKI_SCRIPT} ${VIGIL_DEFAULT_SECURITY_DIR}
  DEPENDS ${VIGIL_DEV_PKI_SCRIPT} ${CMAKE_CURRENT_SOURCE_DIR}/security/governance.xml.in
          ${CMAKE_CURRENT_SOURCE_DIR}/security/permissions.xml.in
  COMMENT "Development PKI for DDS Security in ${VIGIL_DEFAULT_SECURITY_DIR}"
  VERBATIM)
add_custom_target(vigil_dev_pki ALL DEPENDS ${VIGIL_DEFAULT_SECURITY_DIR}/.templates)
add_dependencies(vigil_wire vigil_dev_pki)

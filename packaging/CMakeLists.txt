# Install layout, systemd units, the /etc/vigil templates and the Debian package (docs/install.md).
#   P/bin                      the executables
#   P/share/vigil/cell/reference, P/share/vigil/web, P/share/vigil/security, P/share/vigil/etc
#   P/share/doc/vigil          docs/ and the README
#   P/lib/systemd/system       vigil-watchdog.service, vigil-controller.service

# The executables of the package: the product's, and the emulator and the scenario runner for
# test benches (tools of the test suite, the benchmarks and vigil-cellgen stay out).
install(TARGETS vigil-check vigil-controller vigil-plan vigil-scenario vigil-view vigil-watchdog
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The viewer's page, when built (bundled into build/share/vigil/web).
install(DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/vigil/web/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/vigil/web OPTIONAL)
# The development PKI maker and its document templates (docs/security.md).
install(PROGRAMS ${PROJECT_SOURCE_DIR}/common/wire/security/make_dev_pki.sh
        DESTINATION ${CMAKE_INSTALL_DATADIR}/vigil/security)
install(FILES ${PROJECT_SOURCE_DIR}/common/wire/security/governance.xml.in
              ${PROJECT_SOURCE_DIR}/common/wire/security/permissions.xml.in
        DESTINATION ${CMAKE_INSTALL_DATADIR}/vigil/security)
# Templates of /etc/vigil (the package's postinst copies them, never over an existing file).
install(FILES etc/watchdog.conf etc/controller.conf DESTINATION ${CMAKE_INSTALL_DATADIR}/vigil/etc)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# systemd units: ExecStart names the installed binary, so they are written at install time for
# the prefix of that install (/usr in the package, P for cmake --install --prefix P).
install(CODE "
  set(_bindir \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(_datadir \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}\")
  foreach(_unit vigil-watchdog vigil-controller)
    set(VIGIL_BINDIR \"\${_bindir}\")
    set(VIGIL_DATADIR \"\${_datadir}\")
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/\${_unit}.service.in\"
                   \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/\${_unit}.service\" @ONLY)
    message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/\${_unit}.service\")
  endforeach()
")

# Debian package: ./vigil package, or cpack --config build/CPackConfig.cmake.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vigil)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "predictive collision watchdog for an industrial robot cell")
set(CPACK_PACKAGE_DESCRIPTION
    "vigil-watchdog predicts the robot's motion over its stopping horizon and slows or stops it before a collision; vigil-controller emulates the controller for test benches. systemd units, the reference cell and the documentation included.")
set(CPACK_PACKAGE_CONTACT "Vigil maintainers <vigil@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES TRUE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Library dependencies from dpkg-shlibdeps; the rest by name: adduser for the postinst, the DDS
# Security plugins (loaded at run time, not linked), openssl for make_dev_pki.sh.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, libddsc0debian, openssl")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
                                       ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
                                       ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)

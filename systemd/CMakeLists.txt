# Installs the systemd unit, sysusers/tmpfiles/udev snippets, example configuration and the
# operations guide; the CPack .deb package; CTest checks of the unit's sandboxing and the package.

# The unit names /usr/bin/vcalibd; the installed copy points at the install-time bindir.
set(_unit_src ${CMAKE_CURRENT_SOURCE_DIR}/vcalibd@.service)
set(_unit_out ${CMAKE_CURRENT_BINARY_DIR}/vcalibd@.service)
install(CODE "
  file(READ \"${_unit_src}\" _unit)
  string(REPLACE \"/usr/bin/vcalibd \" \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/vcalibd \"
         _unit \"\${_unit}\")
  file(WRITE \"${_unit_out}\" \"\${_unit}\")")
install(FILES ${_unit_out} DESTINATION lib/systemd/system)
install(FILES vcalib.sysusers.conf DESTINATION lib/sysusers.d RENAME vcalib.conf)
install(FILES vcalib.tmpfiles.conf DESTINATION lib/tmpfiles.d RENAME vcalib.conf)
install(FILES 60-vcalib-gpio.rules DESTINATION lib/udev/rules.d)
file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/*.yaml)
install(FILES ${_examples} DESTINATION ${CMAKE_INSTALL_DATADIR}/vcalib/examples)
install(FILES ${PROJECT_SOURCE_DIR}/docs/operations.md DESTINATION ${CMAKE_INSTALL_DOCDIR} OPTIONAL)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vcalib)
set(CPACK_PACKAGE_VENDOR "vcalib")
set(CPACK_PACKAGE_CONTACT "vcalib maintainers <vcalib@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Stripped binaries, as Debian policy wants (10.1): with the RelWithDebInfo build's debug info the
# .deb was 61 MB (vcalibd 113 MB, vcalib 133 MB) instead of 1.5 MB; the build tree keeps it.
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, can-utils")
# The Python types and example need python3; the jar needs lcm.jar and a JRE (lcm-spy).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3, liblcm-java, default-jre")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/deb/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/deb/prerm ${CMAKE_CURRENT_SOURCE_DIR}/deb/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)

if(VCALIB_BUILD_TESTS)
  add_test(NAME systemd.unit_security
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-unit-security.sh ${_unit_src} 2.0)
  set_tests_properties(systemd.unit_security PROPERTIES LABELS systemd)
  add_test(NAME systemd.package
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-package.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(systemd.package PROPERTIES LABELS systemd RUN_SERIAL ON TIMEOUT 300)
endif()

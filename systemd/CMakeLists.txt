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
# The Maintainer field: set VCALIB_PACKAGE_CONTACT to the address of whoever ships the package.
set(VCALIB_PACKAGE_CONTACT "vcalib maintainers <maintainers@vcalib.invalid>" CACHE STRING
    "Maintainer of the .deb packages (name <address>)")
set(CPACK_PACKAGE_CONTACT "${VCALIB_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Stripped binaries, as Debian policy wants (10.1): with the RelWithDebInfo build's debug info the
# .deb was 61 MB (vcalibd 113 MB, vcalib 133 MB) instead of 1.5 MB; the build tree keeps it.
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# One package per install component (CMAKE_INSTALL_DEFAULT_COMPONENT_NAME in the top level).
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL daemon libs dev)
# vcalib: the daemon and the tool (linked statically with vcalib's own libraries).
set(CPACK_DEBIAN_DAEMON_PACKAGE_NAME vcalib)
set(CPACK_DEBIAN_DAEMON_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_DAEMON_PACKAGE_RECOMMENDS "systemd, can-utils")
# The Python types and example need python3; the jar needs lcm.jar and a JRE (lcm-spy).
set(CPACK_DEBIAN_DAEMON_PACKAGE_SUGGESTS "python3, liblcm-java, default-jre")
# The preinst carries vcalib.sysusers.conf: the users and groups exist before the udev rule lands.
file(READ vcalib.sysusers.conf VCALIB_SYSUSERS)
string(STRIP "${VCALIB_SYSUSERS}" VCALIB_SYSUSERS)
set(VCALIB_SYSUSERS_PATH /usr/lib/sysusers.d/vcalib.conf)
configure_file(deb/preinst.in ${CMAKE_CURRENT_BINARY_DIR}/deb/preinst @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_DAEMON_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/deb/preinst
    ${CMAKE_CURRENT_SOURCE_DIR}/deb/postinst ${CMAKE_CURRENT_SOURCE_DIR}/deb/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/deb/postrm)
set(CPACK_COMPONENT_DAEMON_DESCRIPTION "vcalibd, the vcalib tool and the systemd unit")
# libvcalib0: the SDK's shared libraries (docs/embedding.md); shlibs file and ldconfig trigger.
set(CPACK_DEBIAN_LIBS_PACKAGE_NAME libvcalib${VCALIB_SOVERSION})
set(CPACK_DEBIAN_LIBS_PACKAGE_SECTION libs)
set(CPACK_DEBIAN_LIBS_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/deb/libs/triggers)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)  # only libvcalib0 has shared libraries
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
set(CPACK_COMPONENT_LIBS_DESCRIPTION "vcalib SDK: shared libraries (estimator, core, drivers)")
# libvcalib-dev: headers, static libraries, CMake package, pkg-config files; what the headers and
# the static libraries need.
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libvcalib-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "libvcalib${VCALIB_SOVERSION} (= ${PROJECT_VERSION}), libopencv-dev, libeigen3-dev, nlohmann-json3-dev, libyaml-cpp-dev, liblcm-dev, libgpiod-dev, libturbojpeg0-dev")
set(CPACK_COMPONENT_DEV_DESCRIPTION "vcalib SDK: headers, static libraries, CMake and pkg-config files")
# Each package's /usr/share/doc/<package>/: the copyright file and the (native) changelog.
set(_changelog_gz ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
add_custom_command(OUTPUT ${_changelog_gz}
                   COMMAND sh -c "gzip -9nc \"$1\" > \"$2\"" sh
                           ${CMAKE_CURRENT_SOURCE_DIR}/deb/changelog ${_changelog_gz}
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/deb/changelog VERBATIM)
add_custom_target(vcalib_deb_changelog ALL DEPENDS ${_changelog_gz})
foreach(_c daemon libs dev)
  string(TOUPPER ${_c} _C)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/deb/copyright ${_changelog_gz}
          DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${CPACK_DEBIAN_${_C}_PACKAGE_NAME} COMPONENT ${_c})
endforeach()
include(CPack)

if(VCALIB_BUILD_TESTS)
  add_test(NAME systemd.unit_security
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-unit-security.sh ${_unit_src} 2.0)
  set_tests_properties(systemd.unit_security PROPERTIES LABELS systemd)
  add_test(NAME systemd.package
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-package.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(systemd.package PROPERTIES LABELS systemd RUN_SERIAL ON TIMEOUT 300)
endif()

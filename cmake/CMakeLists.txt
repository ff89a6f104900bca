# Installs the SDK: the public headers, the CMake package (find_package(vcalib)) and pkg-config files.
install(DIRECTORY ${VCALIB_INCLUDE_DIR}/vcalib DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)

include(CMakePackageConfigHelpers)
set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/vcalib)
install(EXPORT vcalibTargets NAMESPACE vcalib:: DESTINATION ${_cmake_dir} COMPONENT dev)
configure_package_config_file(vcalibConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/vcalibConfig.cmake
                              INSTALL_DESTINATION ${_cmake_dir})
# 0.x: a minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vcalibConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vcalibConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vcalibConfigVersion.cmake DESTINATION ${_cmake_dir}
        COMPONENT dev)

# pkg-config: vcalib-estimator, vcalib-core, vcalib-drivers (Libs.private/Requires.private: --static).
# The prefix relative to the .pc file (${pcfiledir}), so that an install under any --prefix works.
file(RELATIVE_PATH VCALIB_PC_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" VCALIB_PC_PREFIX "${VCALIB_PC_PREFIX}")
foreach(_pc estimator core drivers)
  configure_file(vcalib-${_pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/vcalib-${_pc}.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vcalib-${_pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
          COMPONENT dev)
endforeach()

# Generates the C++ LCM message code from lcmtypes/*.lcm at build time.
file(GLOB VCALIB_LCM_DEFS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(_gen_dir ${CMAKE_BINARY_DIR}/gen)
set(_outputs)
foreach(_def ${VCALIB_LCM_DEFS})
  get_filename_component(_name ${_def} NAME_WE)
  list(APPEND _outputs ${_gen_dir}/vcalib/${_name}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${_gen_dir} ${VCALIB_LCM_DEFS}
  DEPENDS ${VCALIB_LCM_DEFS}
  COMMENT "lcm-gen: C++ message code"
  VERBATIM)
add_custom_target(vcalib_lcmtypes_gen DEPENDS ${_outputs})
add_library(vcalib_lcmtypes INTERFACE)
add_dependencies(vcalib_lcmtypes vcalib_lcmtypes_gen)
target_include_directories(vcalib_lcmtypes SYSTEM INTERFACE ${_gen_dir})
target_link_libraries(vcalib_lcmtypes INTERFACE PkgConfig::LCM)
install(FILES ${VCALIB_LCM_DEFS} DESTINATION ${CMAKE_INSTALL_DATADIR}/vcalib/lcmtypes)
install(DIRECTORY ${_gen_dir}/vcalib DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vcalib/lcmtypes)

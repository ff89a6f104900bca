# Generates the LCM message code from lcmtypes/*.lcm at build time: C++ (the daemon), Python
# (scripts) and, with VCALIB_JAVA, a jar of Java classes (lcm-spy); installs all three.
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
install(FILES ${_outputs} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vcalib COMPONENT dev)  # <vcalib/extrinsics_t.hpp>

# --- Python: package `vcalib` (one module per type), pure standard library (struct, io). ---
# Generated afresh each time (lcm-gen -p adds to an existing __init__.py instead of rewriting it).
# VCALIB_PYTHON_DIR is the build-tree folder to put on PYTHONPATH (tests, examples).
set(VCALIB_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(VCALIB_PYTHON_DIR ${VCALIB_PYTHON_DIR} PARENT_SCOPE)
set(VCALIB_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the Python package vcalib/ is installed, relative to the prefix (Debian's python3 path for /usr)")
set(_py_outputs ${VCALIB_PYTHON_DIR}/vcalib/__init__.py)
foreach(_def ${VCALIB_LCM_DEFS})
  get_filename_component(_name ${_def} NAME_WE)
  list(APPEND _py_outputs ${VCALIB_PYTHON_DIR}/vcalib/${_name}.py)
endforeach()
add_custom_command(
  OUTPUT ${_py_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${VCALIB_PYTHON_DIR}/vcalib
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VCALIB_PYTHON_DIR}
  COMMAND ${LCM_GEN} --python --ppath ${VCALIB_PYTHON_DIR} ${VCALIB_LCM_DEFS}
  DEPENDS ${VCALIB_LCM_DEFS}
  COMMENT "lcm-gen: Python message code"
  VERBATIM)
add_custom_target(vcalib_lcmtypes_python ALL DEPENDS ${_py_outputs})
install(FILES ${_py_outputs} DESTINATION ${VCALIB_PYTHON_INSTALL_DIR}/vcalib)

# --- Java: vcalib-lcmtypes.jar, compiled against Debian's lcm.jar (liblcm-java), for lcm-spy. ---
set(VCALIB_JAVA AUTO CACHE STRING "Build the Java jar of the LCM types (AUTO: when javac and lcm.jar are found; ON: required; OFF: never)")
set_property(CACHE VCALIB_JAVA PROPERTY STRINGS AUTO ON OFF)
if(NOT VCALIB_JAVA MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "VCALIB_JAVA=${VCALIB_JAVA}: use AUTO, ON or OFF")
endif()
set(_java_enabled OFF)
if(NOT VCALIB_JAVA STREQUAL "OFF")
  find_package(Java 1.8 COMPONENTS Development Runtime)
  # lcm.jar: where pkg-config's lcm-java says (Debian: /usr/share/java/lcm.jar), else search.
  pkg_get_variable(_lcm_java_cp lcm-java classpath)
  set(_lcm_java_dir)
  if(_lcm_java_cp)
    get_filename_component(_lcm_java_dir "${_lcm_java_cp}" DIRECTORY)
  endif()
  find_file(VCALIB_LCM_JAR lcm.jar HINTS ${_lcm_java_dir} PATHS /usr/share/java /usr/local/share/java
            DOC "LCM's Java library (Debian package liblcm-java)")
  set(_java_missing)
  if(NOT Java_JAVAC_EXECUTABLE OR NOT Java_JAR_EXECUTABLE OR NOT Java_JAVA_EXECUTABLE)
    list(APPEND _java_missing "javac/jar/java (Debian: default-jdk-headless)")
  endif()
  if(NOT VCALIB_LCM_JAR)
    list(APPEND _java_missing "lcm.jar (Debian: liblcm-java)")
  endif()
  if(_java_missing)
    list(JOIN _java_missing " and " _java_missing)
    if(VCALIB_JAVA STREQUAL "ON")
      message(FATAL_ERROR "VCALIB_JAVA=ON but ${_java_missing} not found: install them "
                          "(scripts/install-deps.sh does) or configure with -DVCALIB_JAVA=OFF")
    endif()
    message(STATUS "Java LCM types: not built (${_java_missing} not found; VCALIB_JAVA=AUTO)")
  else()
    set(_java_enabled ON)
    message(STATUS "Java LCM types: building vcalib-lcmtypes.jar against ${VCALIB_LCM_JAR}")
  endif()
endif()

# For the tests: whether the jar is built, and where.
set(VCALIB_JAVA_ENABLED ${_java_enabled} PARENT_SCOPE)
if(_java_enabled)
  set(_java_dir ${CMAKE_BINARY_DIR}/java)
  set(VCALIB_JAVA_JAR ${_java_dir}/vcalib-lcmtypes.jar)
  set(VCALIB_JAVA_JAR ${VCALIB_JAVA_JAR} PARENT_SCOPE)
  set(_java_srcs)
  foreach(_def ${VCALIB_LCM_DEFS})
    get_filename_component(_name ${_def} NAME_WE)
    list(APPEND _java_srcs ${_java_dir}/src/vcalib/${_name}.java)
  endforeach()
  # The manifest's Class-Path finds lcm.jar beside the installed jar (/usr/share/java).
  file(WRITE ${_java_dir}/manifest.txt "Class-Path: lcm.jar\n")
  # --release 8: the class version of Debian's lcm.jar, so the jar runs wherever lcm.jar does.
  add_custom_command(
    OUTPUT ${VCALIB_JAVA_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_java_dir}/src ${_java_dir}/classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_java_dir}/src ${_java_dir}/classes
    COMMAND ${LCM_GEN} --java --jpath ${_java_dir}/src ${VCALIB_LCM_DEFS}
    COMMAND ${Java_JAVAC_EXECUTABLE} --release 8 -Xlint:-options -encoding UTF-8
            -cp ${VCALIB_LCM_JAR} -d ${_java_dir}/classes ${_java_srcs}
    COMMAND ${Java_JAR_EXECUTABLE} --create --file ${VCALIB_JAVA_JAR}
            --manifest ${_java_dir}/manifest.txt -C ${_java_dir}/classes .
    DEPENDS ${VCALIB_LCM_DEFS}
    COMMENT "lcm-gen + javac + jar: vcalib-lcmtypes.jar"
    VERBATIM)
  add_custom_target(vcalib_lcmtypes_java ALL DEPENDS ${VCALIB_JAVA_JAR})
  # Debian's Java policy (and lintian's bad-jar-name): name-version.jar, and the unversioned
  # name, which users put on CLASSPATH, a symbolic link to it.
  set(_jar_versioned vcalib-lcmtypes-${PROJECT_VERSION}.jar)
  install(FILES ${VCALIB_JAVA_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java RENAME ${_jar_versioned})
  install(CODE "
    set(_link \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/java/vcalib-lcmtypes.jar\")
    message(STATUS \"Installing: \${_link} -> ${_jar_versioned}\")
    file(CREATE_LINK ${_jar_versioned} \"\${_link}\" SYMBOLIC)")
endif()

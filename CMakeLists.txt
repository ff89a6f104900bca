# vcalib: online extrinsic calibration of car cameras (top-level build).
cmake_minimum_required(VERSION 3.25)
project(vcalib VERSION 0.1.0 DESCRIPTION "Online extrinsic camera calibration daemon" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(VCALIB_WERROR "Treat warnings as errors" OFF)
option(VCALIB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VCALIB_BUILD_TESTS "Build the test suite" ON)
option(VCALIB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(VCALIB_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(VCALIB_WERROR)
  add_compile_options(-Werror)
endif()
if(VCALIB_SANITIZE)
  # -O1 (after the build type's flags, so it wins over Debug's -O0): what ASan recommends, and the
  # sanitized test suite runs ~3x faster than at -O0 while still catching what it catches.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d features2d video)
# Each library links the OpenCV modules it uses: imgcodecs and videoio bring over a hundred more
# shared libraries (GDAL, FFmpeg, GStreamer), which only the file readers and writers need.
set(VCALIB_OPENCV_COMPUTE opencv_core opencv_imgproc opencv_calib3d opencv_features2d opencv_video)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(Threads REQUIRED)

# Libraries in Debian's multiarch folder (lib/x86_64-linux-gnu, lib/aarch64-linux-gnu) under any
# prefix, as Debian's own packages have them (GNUInstallDirs does so only for the prefix /usr).
if(NOT DEFINED CMAKE_INSTALL_LIBDIR AND CMAKE_LIBRARY_ARCHITECTURE)
  set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "Object code libraries")
endif()
include(GNUInstallDirs)
# Install components, one Debian package each (systemd/CMakeLists.txt): "daemon" (vcalib: the
# programs, the unit, the LCM types for scripts), "libs" (libvcalib0: the SDK's shared libraries)
# and "dev" (libvcalib-dev: headers, static libraries, CMake package, pkg-config files).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME daemon)

# Sources are listed per folder by glob so that each component owns its folder.
function(vcalib_sources out)
  file(GLOB _srcs CONFIGURE_DEPENDS ${ARGN})
  set(${out} ${_srcs} PARENT_SCOPE)
endfunction()

# The SDK (docs/embedding.md): public headers in include/vcalib/, included as "vcalib/<part>/x.h".
set(VCALIB_INCLUDE_DIR ${PROJECT_SOURCE_DIR}/include)
set(VCALIB_SOVERSION 0)  # 0.x: the ABI may change with any minor version

# vcalib_object_library(name SOURCES ...): the objects of one library (position-independent, so
# that both the static library the project links and the installed shared one use them).
function(vcalib_object_library name)
  cmake_parse_arguments(A "" "" "SOURCES" ${ARGN})
  add_library(${name} OBJECT ${A_SOURCES})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${VCALIB_INCLUDE_DIR}>
                                            $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
endfunction()

# vcalib_sdk_library(part OBJECTS objlib... PUBLIC_SHARED ... PUBLIC_STATIC ... PRIVATE ...): the
# installed libraries libvcalib_<part>.so.<SOVERSION> (target vcalib_<part>_shared, exported as
# vcalib::<part>) and libvcalib_<part>.a (vcalib_<part>_static, vcalib::<part>_static) from the
# objects. PUBLIC_* are the link dependencies their headers need (the SDK parts they build on
# differ: shared or static), PRIVATE the others.
function(vcalib_sdk_library part)
  cmake_parse_arguments(A "" "" "OBJECTS;PUBLIC_SHARED;PUBLIC_STATIC;PRIVATE" ${ARGN})
  set(_objs)
  foreach(_o ${A_OBJECTS})
    list(APPEND _objs $<TARGET_OBJECTS:${_o}>)
  endforeach()
  add_library(vcalib_${part}_shared SHARED ${_objs})
  add_library(vcalib_${part}_static STATIC ${_objs})
  set_target_properties(vcalib_${part}_shared PROPERTIES OUTPUT_NAME vcalib_${part} EXPORT_NAME ${part}
                        VERSION ${PROJECT_VERSION} SOVERSION ${VCALIB_SOVERSION})
  set_target_properties(vcalib_${part}_static PROPERTIES OUTPUT_NAME vcalib_${part}
                        EXPORT_NAME ${part}_static)
  target_link_libraries(vcalib_${part}_shared PUBLIC ${A_PUBLIC_SHARED} PRIVATE ${A_PRIVATE})
  target_link_libraries(vcalib_${part}_static PUBLIC ${A_PUBLIC_STATIC} PRIVATE ${A_PRIVATE})
  foreach(_t vcalib_${part}_shared vcalib_${part}_static)
    target_include_directories(${_t} PUBLIC $<BUILD_INTERFACE:${VCALIB_INCLUDE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_compile_features(${_t} PUBLIC cxx_std_20)
  endforeach()
  # Only the shared library's own code: no undefined symbol left for the application to supply.
  target_link_options(vcalib_${part}_shared PRIVATE LINKER:--no-undefined LINKER:--as-needed)
  install(TARGETS vcalib_${part}_shared vcalib_${part}_static EXPORT vcalibTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT libs NAMELINK_COMPONENT dev
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  # A stripping install (cpack's CPACK_STRIP_FILES) strips the shared library; the static one
  # only loses its debug information (it keeps the symbols it must be linked by).
  install(CODE "if(CMAKE_INSTALL_DO_STRIP)
      execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug
        \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libvcalib_${part}.a\")
    endif()" COMPONENT dev)
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(estimator)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(cmake)  # the installed headers, CMake package and pkg-config files
if(VCALIB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VCALIB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(systemd)
# Example of the generated Python types (docs/operations.md, "LCM"); tests/bindings runs it.
install(FILES examples/python/decode_lcm_log.py DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/python)

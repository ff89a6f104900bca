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

include(GNUInstallDirs)

# Sources are listed per folder by glob so that each component owns its folder.
function(vcalib_sources out)
  file(GLOB _srcs CONFIGURE_DEPENDS ${ARGN})
  set(${out} ${_srcs} PARENT_SCOPE)
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(estimator)
add_subdirectory(drivers)
add_subdirectory(daemon)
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

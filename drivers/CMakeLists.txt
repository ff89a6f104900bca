# vcalib_drivers: hardware and file I/O, one static library per folder (what the project's
# programs link), and the installed vcalib::drivers made of all of them but the simulator.
# Headers: include/vcalib/drivers/ (the simulator's stay in sim/: it is not installed).
vcalib_object_library(vcalib_base_obj SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/log.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/string_format.cpp)
target_link_libraries(vcalib_base_obj PUBLIC Threads::Threads)
add_library(vcalib_base STATIC)
target_link_libraries(vcalib_base PUBLIC vcalib_base_obj)

# CAN: DBC parser/decoder/encoder, candump logs, SocketCAN, vehicle-signal mapping.
vcalib_sources(_can ${CMAKE_CURRENT_SOURCE_DIR}/can/*.cpp)
vcalib_object_library(vcalib_can_obj SOURCES ${_can})
target_link_libraries(vcalib_can_obj PUBLIC vcalib_estimator_obj vcalib_base_obj)
add_library(vcalib_can STATIC)
target_link_libraries(vcalib_can PUBLIC vcalib_can_obj vcalib_estimator vcalib_base)

# Devices and outputs: V4L2 camera, GPIO (libgpiod 1.6), LCM publisher.
vcalib_sources(_devices ${CMAKE_CURRENT_SOURCE_DIR}/camera/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/output/*.cpp)
vcalib_object_library(vcalib_devices_obj SOURCES ${_devices})
target_link_libraries(vcalib_devices_obj PUBLIC vcalib_core_obj vcalib_base_obj vcalib_lcmtypes
                      PkgConfig::GPIOD PkgConfig::TURBOJPEG)
add_library(vcalib_devices STATIC)
target_link_libraries(vcalib_devices PUBLIC vcalib_devices_obj vcalib_core vcalib_base)

# Recorded drives: image folders, video files, KITTI, motion CSV, intrinsics files.
vcalib_sources(_recorded ${CMAKE_CURRENT_SOURCE_DIR}/recorded/*.cpp)
vcalib_object_library(vcalib_recorded_obj SOURCES ${_recorded})
target_link_libraries(vcalib_recorded_obj PUBLIC vcalib_devices_obj yaml-cpp opencv_imgcodecs
                      opencv_videoio)
add_library(vcalib_recorded STATIC)
target_link_libraries(vcalib_recorded PUBLIC vcalib_recorded_obj vcalib_devices)

# The simulated car's CAN bus: its DBC, signal mapping and sample encoder (no rendering).
add_library(vcalib_sim_can STATIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/sim_can.cpp)
target_include_directories(vcalib_sim_can PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vcalib_sim_can PUBLIC vcalib_can)

# Simulator: rendered drives with known truth (tests, benchmarks, the vcalib tool; not vcalibd).
vcalib_sources(_sim ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
list(REMOVE_ITEM _sim ${CMAKE_CURRENT_SOURCE_DIR}/sim/sim_can.cpp)
add_library(vcalib_sim STATIC ${_sim})
target_link_libraries(vcalib_sim PUBLIC vcalib_sim_can vcalib_estimator vcalib_base yaml-cpp
                      opencv_imgcodecs)

# The installed vcalib::drivers. Its headers include the generated LCM types (installed beside
# them, include/vcalib/*.hpp) and LCM's own headers.
set(_drivers_deps ${VCALIB_OPENCV_COMPUTE} opencv_imgcodecs opencv_videoio yaml-cpp PkgConfig::LCM
                  PkgConfig::GPIOD PkgConfig::TURBOJPEG Threads::Threads)
vcalib_sdk_library(drivers OBJECTS vcalib_base_obj vcalib_can_obj vcalib_devices_obj vcalib_recorded_obj
                   PUBLIC_SHARED vcalib_core_shared PUBLIC_STATIC vcalib_core_static
                   PRIVATE ${_drivers_deps})
foreach(_t vcalib_drivers_shared vcalib_drivers_static)
  target_include_directories(${_t} PUBLIC $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/gen>)
  add_dependencies(${_t} vcalib_lcmtypes_gen)
endforeach()

# Every driver and the simulator, for the project's own programs and tests.
add_library(vcalib_drivers INTERFACE)
target_link_libraries(vcalib_drivers INTERFACE vcalib_devices vcalib_recorded vcalib_can vcalib_sim)

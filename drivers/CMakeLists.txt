# vcalib_drivers: hardware and file I/O, one sub-library per folder, aggregated as vcalib_drivers.
add_library(vcalib_base STATIC ${CMAKE_CURRENT_SOURCE_DIR}/log.cpp ${CMAKE_CURRENT_SOURCE_DIR}/string_format.cpp)
target_include_directories(vcalib_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vcalib_base PUBLIC Threads::Threads)

# CAN: DBC parser/decoder/encoder, candump logs, SocketCAN, vehicle-signal mapping.
vcalib_sources(_can ${CMAKE_CURRENT_SOURCE_DIR}/can/*.cpp)
add_library(vcalib_can STATIC ${_can})
target_link_libraries(vcalib_can PUBLIC vcalib_estimator vcalib_base)

# Simulator: rendered drives with known truth, simulated CAN.
vcalib_sources(_sim ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(vcalib_sim STATIC ${_sim})
target_link_libraries(vcalib_sim PUBLIC vcalib_estimator vcalib_base vcalib_can yaml-cpp
                      opencv_imgcodecs)

# Devices and outputs: V4L2 camera, GPIO (libgpiod 1.6), LCM publisher.
vcalib_sources(_devices ${CMAKE_CURRENT_SOURCE_DIR}/camera/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/output/*.cpp)
add_library(vcalib_devices STATIC ${_devices})
target_link_libraries(vcalib_devices PUBLIC vcalib_estimator vcalib_base vcalib_lcmtypes PkgConfig::GPIOD
                      PkgConfig::TURBOJPEG)

# Recorded drives: image folders, video files, KITTI, motion CSV, intrinsics files.
vcalib_sources(_recorded ${CMAKE_CURRENT_SOURCE_DIR}/recorded/*.cpp)
add_library(vcalib_recorded STATIC ${_recorded})
target_link_libraries(vcalib_recorded PUBLIC vcalib_estimator vcalib_base vcalib_devices yaml-cpp
                      opencv_imgcodecs opencv_videoio)

add_library(vcalib_drivers INTERFACE)
target_link_libraries(vcalib_drivers INTERFACE vcalib_devices vcalib_recorded vcalib_can vcalib_sim)

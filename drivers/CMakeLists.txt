# vcalib_drivers: hardware and file I/O, one sub-library per folder, aggregated as vcalib_drivers.
add_library(vcalib_base STATIC ${CMAKE_CURRENT_SOURCE_DIR}/log.cpp)
target_include_directories(vcalib_base PUBLIC ${PROJECT_SOURCE_DIR})

vcalib_sources(_can ${CMAKE_CURRENT_SOURCE_DIR}/can/*.cpp)
add_library(vcalib_can STATIC ${_can})
target_link_libraries(vcalib_can PUBLIC vcalib_estimator vcalib_base)

vcalib_sources(_sim ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(vcalib_sim STATIC ${_sim})
target_link_libraries(vcalib_sim PUBLIC vcalib_estimator vcalib_can yaml-cpp)

vcalib_sources(_camera ${CMAKE_CURRENT_SOURCE_DIR}/camera/*.cpp)
vcalib_sources(_recorded ${CMAKE_CURRENT_SOURCE_DIR}/recorded/*.cpp)
vcalib_sources(_output ${CMAKE_CURRENT_SOURCE_DIR}/output/*.cpp)
add_library(vcalib_io STATIC ${_camera} ${_recorded} ${_output})
target_link_libraries(vcalib_io PUBLIC vcalib_estimator vcalib_base vcalib_can vcalib_lcmtypes
                      PkgConfig::GPIOD yaml-cpp Threads::Threads)

add_library(vcalib_drivers INTERFACE)
target_link_libraries(vcalib_drivers INTERFACE vcalib_io vcalib_can vcalib_sim)

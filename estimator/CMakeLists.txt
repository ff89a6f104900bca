# vcalib_estimator: the pure estimator (OpenCV + Eigen only).
vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vcalib_estimator STATIC ${_srcs})
target_include_directories(vcalib_estimator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vcalib_estimator PUBLIC ${VCALIB_OPENCV_COMPUTE} Eigen3::Eigen)
target_include_directories(vcalib_estimator SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

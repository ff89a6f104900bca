# vcalib_estimator: the pure estimator (OpenCV + Eigen only); installed as vcalib::estimator.
vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vcalib_object_library(vcalib_estimator_obj SOURCES ${_srcs})
target_link_libraries(vcalib_estimator_obj PUBLIC ${VCALIB_OPENCV_COMPUTE} Eigen3::Eigen)
target_include_directories(vcalib_estimator_obj SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

vcalib_sdk_library(estimator OBJECTS vcalib_estimator_obj
                   PUBLIC_SHARED ${VCALIB_OPENCV_COMPUTE} Eigen3::Eigen
                   PUBLIC_STATIC ${VCALIB_OPENCV_COMPUTE} Eigen3::Eigen)
# The project's programs and tests link the static library.
add_library(vcalib_estimator ALIAS vcalib_estimator_static)

# vcalib_core: the calibration pipeline around the estimator (vehicle buffer, gates, drift, saved
# state); no LCM, systemd or YAML. Installed as vcalib::core.
vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
vcalib_object_library(vcalib_core_obj SOURCES ${_srcs})
target_link_libraries(vcalib_core_obj PUBLIC vcalib_estimator_obj PRIVATE nlohmann_json::nlohmann_json)

vcalib_sdk_library(core OBJECTS vcalib_core_obj
                   PUBLIC_SHARED vcalib_estimator_shared PUBLIC_STATIC vcalib_estimator_static
                   PRIVATE nlohmann_json::nlohmann_json)
add_library(vcalib_core ALIAS vcalib_core_static)

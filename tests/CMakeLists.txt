# Test suite: one GoogleTest executable per area (tests/<area>/*.cpp), registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)
set(VCALIB_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "shared/data folder (tests skip when absent)")

# Test support (not part of any test executable's glob): ground truth of KITTI raw drives from
# their own files (calib, OXTS, lidar), and replays on them scored against it (the real-drive tests
# and bench/real_drive_accuracy).
set(_support_srcs ${CMAKE_CURRENT_SOURCE_DIR}/recorded/kitti_raw_truth.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/recorded/lidar_odometry.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/recorded/real_drive_score.cpp)
add_library(vcalib_kitti_truth STATIC ${CMAKE_CURRENT_SOURCE_DIR}/recorded/kitti_raw_truth.cpp
                                      ${CMAKE_CURRENT_SOURCE_DIR}/recorded/lidar_odometry.cpp)
target_link_libraries(vcalib_kitti_truth PUBLIC Eigen3::Eigen)
target_include_directories(vcalib_kitti_truth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_library(vcalib_real_drive_score STATIC ${CMAKE_CURRENT_SOURCE_DIR}/recorded/real_drive_score.cpp)
target_link_libraries(vcalib_real_drive_score PUBLIC vcalib_kitti_truth vcalib_tools)

function(vcalib_test area)
  vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  list(REMOVE_ITEM _srcs ${_support_srcs})
  if(NOT _srcs)
    return()
  endif()
  add_executable(test_${area} ${_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_paths.cpp)
  target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${area} PRIVATE
    VCALIB_SHARED_DATA="${VCALIB_SHARED_DATA}" VCALIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VCALIB_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
endfunction()

vcalib_test(estimator vcalib_estimator)       # exact math, no images
vcalib_test(estimator_sim vcalib_estimator vcalib_sim)  # image-based, on simulator drives
vcalib_test(core vcalib_core)  # the pipeline around the estimator (no LCM, systemd or YAML)
vcalib_test(sim vcalib_sim)
vcalib_test(can vcalib_can vcalib_sim)
vcalib_test(devices vcalib_devices opencv_imgcodecs)  # imencode makes test JPEGs
vcalib_test(recorded vcalib_recorded vcalib_sim vcalib_kitti_truth)
vcalib_test(daemon vcalib_tools vcalib_real_drive_score)

# vcalibd loads only the shared libraries its own code needs (daemon/CMakeLists.txt): no image-file
# or video codecs, which added 113 libraries and ~40 MB to every camera's process.
add_test(NAME daemon.VcalibdLoadsNoFileCodecLibraries
         COMMAND sh -c "ldd \"$1\" | tee /dev/stderr | awk 'END {print NR \" shared libraries\"}'; \
                        ! ldd \"$1\" | grep -E 'opencv_(imgcodecs|videoio)|gdal|avcodec|gstreamer'"
                 sh $<TARGET_FILE:vcalibd>)
set_tests_properties(daemon.VcalibdLoadsNoFileCodecLibraries PROPERTIES LABELS daemon)

# vcalibd needs camera.source (only vcalib replay of a recording may omit it): exit 78 naming it.
add_test(NAME daemon.VcalibdWithoutCameraSourceIsAConfigError
         COMMAND sh -c "printf 'camera: {name: front}\\nmounting: {height_m: 1.5}\\n' > \"$2\"; \
                        \"$1\" --config \"$2\" --check-config 2> \"$2.err\"; rc=$?; cat \"$2.err\"; \
                        [ $rc -eq 78 ] && grep -q 'camera.source: required' \"$2.err\""
                 sh $<TARGET_FILE:vcalibd> ${CMAKE_CURRENT_BINARY_DIR}/no_camera_source.yaml)
set_tests_properties(daemon.VcalibdWithoutCameraSourceIsAConfigError PROPERTIES LABELS daemon)

# A v4l2: camera with the simulator's vehicle bus (sim:, also the default without vehicle:) would
# reject every pair as vehicle_data_stale: exit 78 naming vehicle.source.
add_test(NAME daemon.VcalibdV4l2WithSimVehicleIsAConfigError
         COMMAND sh -c "printf 'camera: {name: front, source: \"v4l2:/dev/video0\"}\\nintrinsics: cam.yaml\\nmounting: {height_m: 1.5}\\n' > \"$2\"; \
                        \"$1\" --config \"$2\" --check-config 2> \"$2.err\"; rc=$?; cat \"$2.err\"; \
                        [ $rc -eq 78 ] && grep -q 'vehicle.source: required for a v4l2: camera' \"$2.err\" || exit 1; \
                        printf 'vehicle: {source: sim}\\n' >> \"$2\"; \
                        \"$1\" --config \"$2\" --check-config 2> \"$2.err\"; rc=$?; cat \"$2.err\"; \
                        [ $rc -eq 78 ] && grep -q 'vehicle.source: sim:' \"$2.err\""
                 sh $<TARGET_FILE:vcalibd> ${CMAKE_CURRENT_BINARY_DIR}/v4l2_sim_vehicle.yaml)
set_tests_properties(daemon.VcalibdV4l2WithSimVehicleIsAConfigError PROPERTIES LABELS daemon)

# vcalibd has no simulator (daemon/CMakeLists.txt): a sim: camera is a configuration error that
# points to `vcalib simulate`, and no simulator code is in the executable.
add_test(NAME daemon.VcalibdHasNoSimulator
         COMMAND sh -c "\"$1\" --config \"$2\" --check-config 2> \"$3\"; rc=$?; cat \"$3\"; \
                        [ $rc -eq 78 ] && grep -q 'camera.source: sim: vcalibd has no simulator; run a simulated drive with .vcalib simulate' \"$3\" || exit 1; \
                        n=$(nm -C \"$1\" | grep -c 'vcalib::sim::DriveSimulator\\|vcalib::SimDrive'); echo \"simulator symbols: $n\"; [ $n -eq 0 ]"
                 sh $<TARGET_FILE:vcalibd> ${PROJECT_SOURCE_DIR}/systemd/examples/sim-demo.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/vcalibd_sim.err)
set_tests_properties(daemon.VcalibdHasNoSimulator PROPERTIES LABELS daemon)

# vcalib simulate runs only a sim: camera: a v4l2: configuration is exit 78 naming camera.source.
add_test(NAME daemon.SimulateRefusesARealCamera
         COMMAND sh -c "\"$1\" simulate --config \"$2\" 2> \"$3\"; rc=$?; cat \"$3\"; \
                        [ $rc -eq 78 ] && grep -q 'front-camera.yaml: camera.source: not sim:' \"$3\""
                 sh $<TARGET_FILE:vcalib> ${PROJECT_SOURCE_DIR}/systemd/examples/front-camera.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/simulate_real.err)
set_tests_properties(daemon.SimulateRefusesARealCamera PROPERTIES LABELS daemon)

# The SDK as an integrator uses it (docs/embedding.md): install into a temporary prefix, build
# examples/embed against it (CMake package and pkg-config), run it on a simulated recording. Not
# in a sanitizer build: its installed libraries need the sanitizer runtime loaded first.
if(NOT VCALIB_SANITIZE)
  add_test(NAME sdk.InstallAndBuildEmbedExample
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sdk/check_install.sh ${CMAKE_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} $<TARGET_FILE:vcalib> ${CMAKE_CURRENT_BINARY_DIR}/sdk_work)
  set_tests_properties(sdk.InstallAndBuildEmbedExample PROPERTIES LABELS sdk TIMEOUT 600)
endif()

# The VM test's frame player (tests/hil/run.sh copies it into the guest with vcalibd).
add_executable(vcalib-hil-play-frames ${CMAKE_CURRENT_SOURCE_DIR}/hil/play_frames.cpp)
set_target_properties(vcalib-hil-play-frames PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The generated Python and Java LCM types and the Python example (tests/bindings/).
add_subdirectory(bindings)

if(VCALIB_FUZZ)
  add_subdirectory(fuzz)
endif()

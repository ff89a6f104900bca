# Google Benchmark programs: one executable per bench/*.cpp.
find_package(benchmark REQUIRED)
vcalib_sources(_benches ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_name ${_b} NAME_WE)
  if(_name STREQUAL "real_drive_accuracy" AND NOT TARGET vcalib_real_drive_score)
    continue()  # needs the test-support library of tests/ (VCALIB_BUILD_TESTS)
  endif()
  add_executable(${_name} ${_b})
  target_link_libraries(${_name} PRIVATE vcalib_drivers benchmark::benchmark)
  if(_name MATCHES "^viz_")  # benchmarks of daemon/ code (the --viz drawings, the monitor view)
    target_link_libraries(${_name} PRIVATE vcalib_daemon)
  endif()
  if(_name STREQUAL "real_drive_accuracy")  # replays scored against the KITTI raw truth
    target_link_libraries(${_name} PRIVATE vcalib_real_drive_score)
  endif()
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # shared test fixtures
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()

# Google Benchmark programs: one executable per bench/*.cpp.
find_package(benchmark REQUIRED)
vcalib_sources(_benches ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_name ${_b} NAME_WE)
  add_executable(${_name} ${_b})
  target_link_libraries(${_name} PRIVATE vcalib_drivers benchmark::benchmark)
  if(_name MATCHES "^viz_")  # benchmarks of daemon/ code (the --viz drawings, the monitor view)
    target_link_libraries(${_name} PRIVATE vcalib_daemon)
  endif()
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # shared test fixtures
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()

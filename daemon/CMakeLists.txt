# vcalib_daemon (wiring), vcalib_tools (what only the vcalib tool and the tests add: replay and
# the simulated drive) and the executables vcalibd and vcalib.
vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _srcs EXCLUDE REGEX ".*_main\\.cpp$")
set(_tool_srcs ${CMAKE_CURRENT_SOURCE_DIR}/replay.cpp ${CMAKE_CURRENT_SOURCE_DIR}/replay_inputs.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/sim_drive.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim_drive_source.cpp)
list(REMOVE_ITEM _srcs ${_tool_srcs})
add_library(vcalib_daemon STATIC ${_srcs})
target_include_directories(vcalib_daemon PUBLIC ${PROJECT_SOURCE_DIR})
# No simulator: only the simulated car's CAN definitions (vcalib_sim_can), which the
# configuration's vehicle.source sim: defaults come from.
target_link_libraries(vcalib_daemon PUBLIC vcalib_core vcalib_devices vcalib_recorded vcalib_can
                      vcalib_sim_can vcalib_lcmtypes PkgConfig::SYSTEMD yaml-cpp
                      nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads opencv_imgcodecs)

add_library(vcalib_tools STATIC ${_tool_srcs})
target_link_libraries(vcalib_tools PUBLIC vcalib_daemon vcalib_sim)

add_executable(vcalibd ${CMAKE_CURRENT_SOURCE_DIR}/vcalibd_main.cpp)
target_link_libraries(vcalibd PRIVATE vcalib_daemon)
# Only the shared libraries vcalibd's own code calls: not the image-file and video readers that
# the libraries it shares with the vcalib tool link (CTest daemon.VcalibdLoadsNoFileCodecLibraries).
target_link_options(vcalibd PRIVATE LINKER:--as-needed)
vcalib_sources(_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(vcalib ${CMAKE_CURRENT_SOURCE_DIR}/vcalib_main.cpp ${_cli})
target_link_libraries(vcalib PRIVATE vcalib_tools)
set_target_properties(vcalibd vcalib PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS vcalibd vcalib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

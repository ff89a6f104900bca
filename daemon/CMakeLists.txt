# vcalib_daemon (wiring) and the executables vcalibd and vcalib.
vcalib_sources(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _srcs EXCLUDE REGEX ".*_main\\.cpp$")
add_library(vcalib_daemon STATIC ${_srcs})
target_link_libraries(vcalib_daemon PUBLIC vcalib_drivers vcalib_lcmtypes PkgConfig::SYSTEMD
                      yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
                      opencv_imgcodecs)

add_executable(vcalibd ${CMAKE_CURRENT_SOURCE_DIR}/vcalibd_main.cpp)
target_link_libraries(vcalibd PRIVATE vcalib_daemon)
# Only the shared libraries vcalibd's own code calls: not the image-file and video readers that
# the libraries it shares with the vcalib tool link (CTest daemon.VcalibdLoadsNoFileCodecLibraries).
target_link_options(vcalibd PRIVATE LINKER:--as-needed)
vcalib_sources(_cli ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(vcalib ${CMAKE_CURRENT_SOURCE_DIR}/vcalib_main.cpp ${_cli})
target_link_libraries(vcalib PRIVATE vcalib_daemon)
set_target_properties(vcalibd vcalib PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS vcalibd vcalib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

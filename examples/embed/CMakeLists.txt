# examples/embed: a program that embeds vcalib's pipeline, built against the installed SDK only.
cmake_minimum_required(VERSION 3.25)
project(vcalib_embed_example LANGUAGES CXX)

find_package(vcalib 0.1 REQUIRED)
add_executable(embed_calibration embed_calibration.cpp)
# vcalib::drivers reads the recording (images, intrinsics, vehicle CSV); vcalib::core is the
# pipeline. Link vcalib::drivers_static instead for a program without vcalib's shared libraries.
target_link_libraries(embed_calibration PRIVATE vcalib::core vcalib::drivers)

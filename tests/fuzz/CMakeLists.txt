# libFuzzer targets (clang only; enabled with -DVCALIB_FUZZ=ON, run by scripts/run-fuzzers.sh).
#
# Adding a target: write tests/fuzz/fuzz_<name>.cpp (defining LLVMFuzzerTestOneInput) and add
#   vcalib_fuzzer(<name> <library> [<library>...])
# below. The executable is <build>/tests/fuzz/fuzz_<name>. For coverage feedback inside the
# libraries, configure the whole build with CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,
# undefined" as scripts/run-fuzzers.sh does; the targets themselves link -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VCALIB_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()

function(vcalib_fuzzer name)
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
endfunction()

vcalib_fuzzer(dbc vcalib_can)
vcalib_fuzzer(candump vcalib_can)
vcalib_fuzzer(timestamps vcalib_recorded)
vcalib_fuzzer(config vcalib_daemon)

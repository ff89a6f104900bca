# CMake toolchain file: cross-builds vcalib for Debian 12 arm64 against the sysroot of scripts/arm64-sysroot.sh.
# Usage: cmake -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake -DVCALIB_ARM64_SYSROOT=DIR ...
# (scripts/arm64.sh does this). Test binaries run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR),
# so gtest_discover_tests and CTest work as in a native build.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(VCALIB_ARM64_SYSROOT "$ENV{VCALIB_ARM64_SYSROOT}" CACHE PATH "Debian 12 arm64 sysroot (scripts/arm64-sysroot.sh)")
if(NOT VCALIB_ARM64_SYSROOT OR NOT EXISTS "${VCALIB_ARM64_SYSROOT}/usr/include/aarch64-linux-gnu")
  message(FATAL_ERROR "aarch64-linux-gnu.cmake: VCALIB_ARM64_SYSROOT='${VCALIB_ARM64_SYSROOT}' is not an arm64 "
                      "sysroot: make one with scripts/arm64-sysroot.sh and pass -DVCALIB_ARM64_SYSROOT=DIR")
endif()
# Try-compiles get the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES VCALIB_ARM64_SYSROOT)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${VCALIB_ARM64_SYSROOT}")
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# Libraries, headers and CMake packages from the sysroot only; programs (lcm-gen, python3, java)
# from the host.
set(CMAKE_FIND_ROOT_PATH "${VCALIB_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (lcm, libgpiod, libsystemd, libturbojpeg): the sysroot's .pc files, paths prefixed.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${VCALIB_ARM64_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${VCALIB_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${VCALIB_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# qemu-user runs the arm64 test binaries, finding the dynamic loader and libraries in the sysroot.
find_program(VCALIB_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64
             DOC "qemu-user for aarch64 (Debian: qemu-user-static)")
if(NOT VCALIB_QEMU_AARCH64)
  message(FATAL_ERROR "aarch64-linux-gnu.cmake: qemu-aarch64-static not found: "
                      "scripts/install-deps.sh --with-arm64 installs qemu-user-static")
endif()
set(CMAKE_CROSSCOMPILING_EMULATOR "${VCALIB_QEMU_AARCH64};-L;${VCALIB_ARM64_SYSROOT}")

# The .deb: Architecture arm64 (CPack asks dpkg, which would say amd64).
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)

#!/usr/bin/env bash
# Installs every build, test and run-time dependency of vcalib from Debian 12 packages (idempotent).
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (it calls apt-get)" >&2
  exit 1
fi

BUILD_PKGS=(
  build-essential cmake ninja-build pkg-config git ccache
  libopencv-dev libeigen3-dev
  liblcm-dev liblcm-bin libglib2.0-dev
  libgpiod-dev gpiod libturbojpeg0-dev
  libsystemd-dev systemd
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang clang-format libclang-rt-14-dev
  iproute2 can-utils
  # The Python and Java LCM types (lcmtypes/CMakeLists.txt) and their tests: python3 runs the
  # tests and examples/python; the JDK and lcm.jar build vcalib-lcmtypes.jar for lcm-spy. Measured
  # 2026-12-17 on Debian 12: the JDK's ~120 MB download / ~278 MB installed where no JDK is
  # installed yet, 0.2 MB where openjdk-17 already is (the project's machines); the rest of this
  # list is ~1.9 GB installed. -DVCALIB_JAVA=OFF builds without them.
  python3 default-jdk-headless liblcm-java
  # scripts/check-package.sh (CTest systemd.package): no lintian error in the .deb packages.
  lintian
)
# Only for the hardware-in-the-loop VM test (tests/hil/).
HIL_PKGS=(qemu-system-x86 busybox-static cpio kmod v4l-utils xz-utils python3 make gcc bc udev)
# Only for the arm64 cross build (scripts/arm64.sh): the cross compiler, qemu-user to run the
# arm64 test binaries, mmdebstrap to make the Debian 12 arm64 sysroot, lintian for the .deb.
ARM64_PKGS=(gcc-aarch64-linux-gnu g++-aarch64-linux-gnu binutils-aarch64-linux-gnu qemu-user-static
            mmdebstrap dpkg-dev lintian)

want=("${BUILD_PKGS[@]}")
for opt in "$@"; do
  case "$opt" in
    --with-hil) want+=("${HIL_PKGS[@]}") ;;
    --with-arm64) want+=("${ARM64_PKGS[@]}") ;;
    *) echo "install-deps.sh: unknown option $opt (known: --with-hil, --with-arm64)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#want[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
stamp=/var/lib/apt/periodic/vcalib-update-stamp
if [ ! -f "$stamp" ] || [ -n "$(find "$stamp" -mmin +1440 2>/dev/null)" ]; then
  apt-get update -q
  mkdir -p "$(dirname "$stamp")" && touch "$stamp"
fi
apt-get install -y -q --no-upgrade --no-install-recommends "${missing[@]}"

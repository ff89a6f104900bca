#!/usr/bin/env bash
# Cross-builds vcalib for arm64 (Debian 12 sysroot), runs its unit tests under qemu-user and builds the arm64 .deb.
# Usage: scripts/arm64.sh   (as root; docs/testing.md, "arm64")
# Env: VCALIB_ARM64_BUILD_DIR (default build-arm64), VCALIB_ARM64_CACHE (sysroot cache, default
# /var/cache/vcalib-arm64), VCALIB_CMAKE_ARGS, VCALIB_CTEST_ARGS (replace the default test
# selection below), VCALIB_CCACHE=0 (no ccache).
set -euo pipefail
cd "$(dirname "$0")/.."
top=$PWD
fail() { echo "arm64: FAIL: $*" >&2; exit 1; }
t0=$(date +%s)
step() { echo "=== arm64: $* ($(( $(date +%s) - t0 )) s)"; }

step "dependencies (scripts/install-deps.sh --with-arm64)"
bash scripts/install-deps.sh --with-arm64

step "sysroot (scripts/arm64-sysroot.sh)"
sysroot=$(bash scripts/arm64-sysroot.sh) || fail "making the arm64 sysroot failed"
echo "arm64: sysroot $sysroot"

step "configure and build"
. scripts/compiler-cache.sh
build=${VCALIB_ARM64_BUILD_DIR:-build-arm64}
extra=()
[ "${CI:-}" = "true" ] && extra+=(-DVCALIB_WERROR=ON)
# No benchmarks (not run under emulation) and no Java jar (architecture-independent: the amd64
# build makes it).
cmake -S . -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$top/cmake/aarch64-linux-gnu.cmake" \
  -DVCALIB_ARM64_SYSROOT="$sysroot" -DVCALIB_BUILD_TESTS=ON -DVCALIB_BUILD_BENCHMARKS=OFF \
  -DVCALIB_JAVA=OFF "${extra[@]}" "${cache_args[@]}" ${VCALIB_CMAKE_ARGS:-}
cmake --build "$build" -j"$(nproc)"
file -L "$build/bin/vcalibd" | grep -q 'ARM aarch64' || fail "$build/bin/vcalibd is not an arm64 executable"

# dpkg-shlibdeps (CPack's Depends, scripts/check-package.sh) for arm64 against the sysroot's dpkg
# database: DEB_HOST_ARCH=arm64 makes it look for libraries in /usr/lib/aarch64-linux-gnu, which a
# private mount namespace of its own binds to the sysroot's. Nothing outside that process changes.
tools="$(cd "$build" && pwd)/arm64-tools"
mkdir -p "$tools"
cat > "$tools/dpkg-shlibdeps" <<EOF
#!/bin/sh
# Written by scripts/arm64.sh: dpkg-shlibdeps for arm64 against the sysroot $sysroot.
[ -d /usr/lib/aarch64-linux-gnu ] || { echo "dpkg-shlibdeps (arm64): /usr/lib/aarch64-linux-gnu missing (binutils-aarch64-linux-gnu)" >&2; exit 1; }
exec unshare --mount sh -c 'mount --bind "\$0/usr/lib/aarch64-linux-gnu" /usr/lib/aarch64-linux-gnu &&
  exec env DEB_HOST_ARCH=arm64 /usr/bin/dpkg-shlibdeps --admindir="\$0/var/lib/dpkg" "\$@"' "$sysroot" "\$@"
EOF
chmod +x "$tools/dpkg-shlibdeps"
export PATH="$tools:$PATH"

step "tests under qemu-user (ctest)"
# The default selection (docs/testing.md, "arm64"): the estimator, SDK core and drivers tests
# (labels estimator, core, can, devices, recorded), without the three that took 55-280 s each
# under qemu-user (the whole selection otherwise exceeds CI's budget; the amd64 suite runs them):
# the IEKF's 95 % bound over many noisy drives, KITTI's per-pair check and the 221-frame highway
# video; and the lidar odometry of drive 0013 (11 s natively).
slow='IekfFilter[.]NinetyFivePercentBoundCoversTheTruthOnNoisyDrives|KittiPerPair[.]MotionDirectionAndHeightMatchThePoses'
slow+='|VideoFileSource[.]HighwayVideoHas221GreyFramesAt25Fps|LidarOdometry[.]Drive0013.*'
ctest_args=(-L '^(estimator|core|can|devices|recorded)$' -E "^($slow)\$")
[ -n "${VCALIB_CTEST_ARGS:-}" ] && read -r -a ctest_args <<<"$VCALIB_CTEST_ARGS"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "${ctest_args[@]}"

step "arm64 .deb (scripts/check-package.sh)"
build=$(cd "$build" && pwd)
bash scripts/check-package.sh "$build" "$build/package" > "$build/check-package.log" 2>&1 ||
  { tail -n 40 "$build/check-package.log" >&2; fail "scripts/check-package.sh $build failed (log $build/check-package.log)"; }
deb=$(ls -t "$build"/package/vcalib_*_arm64.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || fail "no vcalib_*_arm64.deb in $build/package"
dpkg-deb --info "$deb"
[ "$(dpkg-deb -f "$deb" Architecture)" = arm64 ] || fail "$deb: Architecture is not arm64"
depends=$(dpkg-deb -f "$deb" Depends)
dep_names=$(sed 's/ *([^)]*)//g; s/, */\n/g' <<<"$depends")
for lib in libc6 libstdc++6 libopencv-core406 libsystemd0 libgpiod2 liblcm1 libturbojpeg0 libyaml-cpp0.7; do
  grep -qxF "$lib" <<<"$dep_names" || fail "$deb: Depends has no $lib: $depends"
done
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/bin/vcalibd | file - | grep -q 'ARM aarch64' ||
  fail "$deb: usr/bin/vcalibd is not an arm64 executable"
step "lintian $deb"
# Tags that the amd64 package has too (its metadata, not the architecture: no copyright file or
# changelog, a placeholder maintainer address, no manual pages, systemctl in prerm): shown, not
# failed on. Any other error or warning (e.g. binary-from-other-architecture) fails.
known='bogus-mail-host|extended-description-is-empty|no-changelog|no-copyright-file|maintainer-script-calls-systemctl|no-manual-page'
lintian --fail-on none "$deb" 2>&1 | tee "$build/lintian.log"
new_tags=$(grep -E '^[EW]: ' "$build/lintian.log" | grep -vE "^[EW]: vcalib: ($known)( |$)" || true)
[ -z "$new_tags" ] || fail "lintian: $deb has errors or warnings beyond the amd64 package's: $new_tags"
step "done: $deb ($(du -h "$deb" | cut -f1))"

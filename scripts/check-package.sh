#!/usr/bin/env bash
# Checks installation and packaging: cmake --install into a DESTDIR, cpack -G DEB (the packages
# vcalib, libvcalib0 and libvcalib-dev), dpkg-deb -c.
# Usage: scripts/check-package.sh [BUILD_DIR] [OUTPUT_DIR]   (build first: cmake --build BUILD_DIR)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
out=${2:-$build/package}
fail() { echo "check-package: FAIL: $*" >&2; exit 1; }

for exe in vcalibd vcalib; do
  [ -x "$build/bin/$exe" ] || fail "$build/bin/$exe missing: build first (cmake --build $build)"
done
examples=()
for f in "$here"/systemd/examples/*.yaml; do [ -e "$f" ] && examples+=("$(basename "$f")"); done
[ ${#examples[@]} -gt 0 ] || echo "check-package: warning: no systemd/examples/*.yaml yet" >&2
expected=(
  usr/bin/vcalibd
  usr/bin/vcalib
  usr/lib/systemd/system/vcalibd@.service
  usr/lib/sysusers.d/vcalib.conf
  usr/lib/tmpfiles.d/vcalib.conf
  usr/lib/udev/rules.d/60-vcalib-gpio.rules
  usr/share/vcalib/lcmtypes/extrinsics_t.lcm
  usr/share/vcalib/lcmtypes/status_t.lcm
  usr/share/doc/vcalib/operations.md
  usr/lib/python3/dist-packages/vcalib/__init__.py
  usr/share/doc/vcalib/examples/python/decode_lcm_log.py
)
for f in "$here"/lcmtypes/*.lcm; do
  expected+=("usr/lib/python3/dist-packages/vcalib/$(basename "${f%.lcm}").py")
done
# The jar, when this build made it (VCALIB_JAVA): name-version.jar and the unversioned link to it.
jar_link=
if [ -f "$build/java/vcalib-lcmtypes.jar" ]; then
  version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
  expected+=("usr/share/java/vcalib-lcmtypes-$version.jar")
  jar_link="usr/share/java/vcalib-lcmtypes.jar -> vcalib-lcmtypes-$version.jar"
fi
for e in "${examples[@]}"; do expected+=("usr/share/vcalib/examples/$e"); done
# The SDK (docs/embedding.md): libvcalib0 and libvcalib-dev.
libdir=usr/$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
expected_libs=()
expected_dev=(usr/include/vcalib/extrinsics_t.hpp usr/include/vcalib/status_t.hpp
              usr/include/vcalib/core/pipeline.h usr/include/vcalib/estimator/calibrator.h
              "$libdir/cmake/vcalib/vcalibConfig.cmake" "$libdir/cmake/vcalib/vcalibTargets.cmake")
for part in estimator core drivers; do
  expected_libs+=("$libdir/libvcalib_$part.so.0.1.0")
  expected_dev+=("$libdir/libvcalib_$part.a" "$libdir/pkgconfig/vcalib-$part.pc")
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== cmake --install $build --prefix /usr (DESTDIR=$tmp/root)"
DESTDIR="$tmp/root" cmake --install "$build" --prefix /usr >"$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install failed"; }
(cd "$tmp/root" && find . -type f | sed 's|^\./||' | sort) | tee "$tmp/installed.txt"
for e in "${expected[@]}" "${expected_libs[@]}" "${expected_dev[@]}"; do
  grep -qxF "$e" "$tmp/installed.txt" || fail "cmake --install did not install $e"
done
if [ -n "$jar_link" ]; then
  [ "$(readlink "$tmp/root/${jar_link%% -> *}")" = "${jar_link##* -> }" ] ||
    fail "cmake --install did not install the link ${jar_link}"
fi
grep -q '^ExecStart=/usr/bin/vcalibd --config /etc/vcalib/%i.yaml$' \
  "$tmp/root/usr/lib/systemd/system/vcalibd@.service" || fail "installed unit: wrong ExecStart"

echo "== cpack -G DEB (output $out)"
mkdir -p "$out"
(cd "$build" && cpack -G DEB -B "$out" >"$tmp/cpack.log" 2>&1) ||
  { cat "$tmp/cpack.log" >&2; fail "cpack -G DEB failed"; }
rm -rf "$out/_CPack_Packages"
# contains DEB FILE...: each file is in the package
contains() {
  local deb=$1; shift
  dpkg-deb -c "$deb" > "$tmp/deb.txt"
  for e in "$@"; do grep -qE " \./$e\$" "$tmp/deb.txt" || fail "$deb does not contain /$e"; done
}
newest() { ls -t "$out"/$1_*.deb 2>/dev/null | head -n1; }
lib_deb=$(newest libvcalib0) dev_deb=$(newest libvcalib-dev)
[ -n "$lib_deb" ] && [ -n "$dev_deb" ] || fail "cpack made no libvcalib0 or libvcalib-dev .deb in $out"
contains "$lib_deb" "${expected_libs[@]}"
contains "$dev_deb" "${expected_dev[@]}"
dpkg-deb -f "$lib_deb" Depends | grep -q 'libopencv' || fail "$lib_deb: no OpenCV in Depends"
dpkg-deb -I "$lib_deb" shlibs > /dev/null || fail "$lib_deb has no shlibs file"
dpkg-deb -f "$dev_deb" Depends | grep -q "libvcalib0 (= " || fail "$dev_deb does not depend on libvcalib0"
deb=$(newest vcalib)
[ -n "$deb" ] || fail "cpack produced no vcalib .deb in $out"
echo "== dpkg-deb -c $deb"
dpkg-deb -c "$deb" | tee "$tmp/deb.txt"
for e in "${expected[@]}"; do
  grep -qE " \./$e\$" "$tmp/deb.txt" || fail "$deb does not contain /$e"
done
grep -q 'libvcalib\|/include/' "$tmp/deb.txt" && fail "$deb contains SDK files (libvcalib0 or libvcalib-dev's)"
if [ -n "$jar_link" ]; then
  grep -qF " ./$jar_link" "$tmp/deb.txt" || fail "$deb does not contain the link /$jar_link"
fi
dpkg-deb -I "$deb"
for s in preinst postinst prerm postrm; do
  dpkg-deb -I "$deb" "$s" > "$tmp/$s" 2>/dev/null || fail "$deb has no $s script"
  sh -n "$tmp/$s" || fail "$deb: $s is not valid sh"
done
# The preinst creates the users and groups before the udev rule lands (systemd/deb/preinst.in).
grep -v '^#' "$here/systemd/vcalib.sysusers.conf" | while IFS= read -r line; do
  [ -z "$line" ] || grep -qxF "$line" "$tmp/preinst" || fail "$deb: the preinst lacks sysusers line '$line'"
done
# lintian: no error in any package (the warnings left, and why: docs/operations.md, "Packages").
echo "== lintian"
for d in "$deb" "$lib_deb" "$dev_deb"; do
  lintian --tag-display-limit 0 "$d" 2>&1 | grep -v 'running with root privileges' | tee "$tmp/lintian.txt" || true
  if grep -q '^E: ' "$tmp/lintian.txt"; then fail "lintian reports errors in $d"; fi
done
echo "check-package: OK: $deb $lib_deb $dev_deb"

#!/usr/bin/env bash
# Checks installation and packaging: cmake --install into a DESTDIR, cpack -G DEB, dpkg-deb -c.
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
  usr/include/vcalib/lcmtypes/vcalib/extrinsics_t.hpp
  usr/include/vcalib/lcmtypes/vcalib/status_t.hpp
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

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== cmake --install $build --prefix /usr (DESTDIR=$tmp/root)"
DESTDIR="$tmp/root" cmake --install "$build" --prefix /usr >"$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install failed"; }
(cd "$tmp/root" && find . -type f | sed 's|^\./||' | sort) | tee "$tmp/installed.txt"
for e in "${expected[@]}"; do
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
deb=$(ls -t "$out"/*.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || fail "cpack produced no .deb in $out"
rm -rf "$out/_CPack_Packages"
echo "== dpkg-deb -c $deb"
dpkg-deb -c "$deb" | tee "$tmp/deb.txt"
for e in "${expected[@]}"; do
  grep -qE " \./$e\$" "$tmp/deb.txt" || fail "$deb does not contain /$e"
done
if [ -n "$jar_link" ]; then
  grep -qF " ./$jar_link" "$tmp/deb.txt" || fail "$deb does not contain the link /$jar_link"
fi
dpkg-deb -I "$deb"
for s in postinst prerm postrm; do
  dpkg-deb -I "$deb" "$s" >/dev/null 2>&1 || fail "$deb has no $s script"
done
echo "check-package: OK: $deb"

#!/bin/sh
# The SDK as an integrator uses it: installs the build into a temporary prefix, builds
# examples/embed against that prefix only (CMake package; then pkg-config), runs it on a simulated
# recording and compares its final extrinsics with the simulator's truth (truth.csv).
# Usage: check_install.sh BUILD_DIR SOURCE_DIR VCALIB_TOOL WORK_DIR
set -eu
build=$1 src=$2 vcalib=$3 work=$4
rm -rf "$work"
mkdir -p "$work/drive"
prefix=$work/prefix
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/vcalib/core/pipeline.h include/vcalib/estimator/calibrator.h \
         include/vcalib/drivers/can/dbc.h include/vcalib/extrinsics_v3_t.hpp \
         "$libdir/cmake/vcalib/vcalibConfig.cmake" "$libdir/cmake/vcalib/vcalibConfigVersion.cmake" \
         "$libdir/pkgconfig/vcalib-core.pc" "$libdir/libvcalib_estimator.so.0" "$libdir/libvcalib_core.a"; do
  [ -e "$prefix/$f" ] || { echo "FAIL: the install has no $f"; exit 1; }
done
# The simulator is not part of the SDK.
if find "$prefix/include" -path '*/sim/*' -o -name 'sim_*' | grep -q .; then echo "FAIL: simulator headers installed"; exit 1; fi

# 1. CMake package: find_package(vcalib) from the prefix, nothing of the source or build tree.
cmake -S "$src/examples/embed" -B "$work/embed" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_PACKAGE_NO_SYSTEM_PACKAGE_REGISTRY=ON > "$work/embed-configure.log"
cmake --build "$work/embed" > "$work/embed-build.log"
# (The work folder itself may be inside the build tree: its own paths are left out.)
if sed "s|$work||g" "$work/embed/build.ninja" | grep -q -e "$build" -e "$src/include"; then
  echo "FAIL: the example's build uses the vcalib source or build tree"; exit 1
fi

# 2. pkg-config: the same program, compiled and linked by hand.
PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
export PKG_CONFIG_PATH
c++ -O1 -o "$work/embed_pc" "$src/examples/embed/embed_calibration.cpp" \
    $(pkg-config --cflags --libs vcalib-drivers) > "$work/embed-pc.log" 2>&1 ||
  { cat "$work/embed-pc.log"; echo "FAIL: pkg-config build"; exit 1; }

# 3. Run it on a simulated recording, the nominal mounting 2 deg off in each angle, height +10%.
"$vcalib" sim-export --recording --out "$work/drive" --duration 12 --fps 15 > /dev/null
truth=$(sed -n 2p "$work/drive/truth.csv")  # t,yaw_deg,pitch_deg,roll_deg,height_m,...
nominal=$(echo "$truth" | awk -F, '{ printf "%.3f %.3f %.3f %.4f", $2 + 2, $3 - 2, $4 + 2, $5 * 1.1 }')
export LD_LIBRARY_PATH=$prefix/$libdir  # libvcalib_core.so finds libvcalib_estimator.so.0 there
rc=0
"$work/embed/embed_calibration" "$work/drive" $nominal > "$work/embed.out" || rc=$?
cat "$work/embed.out"
[ "$rc" -eq 0 ] || { echo "FAIL: embed_calibration exit $rc (2: not calibrated)"; exit 1; }
final=$(grep '^final ' "$work/embed.out")
echo "$final" | awk -v truth="$truth" '
  BEGIN { split(truth, t, ",") }
  { for (i = 1; i <= NF; ++i) { split($i, kv, "="); v[kv[1]] = kv[2] } }
  END {
    dy = v["yaw"] - t[2]; dp = v["pitch"] - t[3]; dr = v["roll"] - t[4]
    dh = (v["height"] - t[5]) / t[5]
    printf "error: yaw %+.3f pitch %+.3f roll %+.3f deg, height %+.2f%%\n", dy, dp, dr, 100 * dh
    bad = (dy > 0.3 || dy < -0.3 || dp > 0.3 || dp < -0.3 || dr > 0.3 || dr < -0.3 ||
           dh > 0.03 || dh < -0.03)
    if (bad) { print "FAIL: more than 0.3 deg or 3% from the truth"; exit 1 }
  }'
# The pkg-config build runs too (it is the same source).
"$work/embed_pc" "$work/drive" $nominal | tail -n 1 | grep -q "^final status=calibrated" ||
  { echo "FAIL: the pkg-config build does not calibrate"; exit 1; }
echo "PASS"

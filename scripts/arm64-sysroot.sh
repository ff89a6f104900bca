#!/usr/bin/env bash
# Makes (or reuses) the Debian 12 arm64 sysroot of the cross build with mmdebstrap; prints its path.
# Cached in ${VCALIB_ARM64_CACHE:-/var/cache/vcalib-arm64}/sysroot, made again when its key (a hash
# of the package list below and of this script's recipe) changes. The path stays the same, so
# ccache's hashes of the compiler's --sysroot argument stay valid.
# The packages are only extracted (mmdebstrap --variant=extract: no maintainer scripts, so no
# emulation), then a dpkg database is written from the same .debs (status, file lists, shlibs and
# symbols: what dpkg-shlibdeps reads for the package's Depends), and absolute symbolic links are
# made relative so that the cross linker and pkg-config resolve them inside the sysroot.
set -euo pipefail
cache=${VCALIB_ARM64_CACHE:-/var/cache/vcalib-arm64}
mirror=${VCALIB_ARM64_MIRROR:-http://deb.debian.org/debian}
suite=bookworm
fail() { echo "arm64-sysroot: FAIL: $*" >&2; exit 1; }

# The arm64 -dev packages of the libraries in the top-level CMakeLists.txt (their run-time
# libraries come as dependencies), the C and C++ runtime, and GoogleTest.
PKGS=(
  libc6-dev libstdc++-12-dev
  libopencv-dev libeigen3-dev
  liblcm-dev libglib2.0-dev
  libgpiod-dev libturbojpeg0-dev libsystemd-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
)
recipe=3   # bump when the steps below change what ends up in the sysroot
key=$( { echo "$suite $recipe"; printf '%s\n' "${PKGS[@]}"; } | sha256sum | cut -c1-12)
root="$cache/sysroot"
if [ "$(cat "$root/.vcalib-sysroot-key" 2>/dev/null)" = "$key" ]; then echo "$root"; exit 0; fi

command -v mmdebstrap >/dev/null || fail "mmdebstrap is not installed (scripts/install-deps.sh --with-arm64 installs it)"
mkdir -p "$cache" || fail "cannot create the cache folder $cache (set VCALIB_ARM64_CACHE)"
tmp="$cache/tmp-$key"
rm -rf "$tmp"
echo "arm64-sysroot: making $root (mmdebstrap --variant=extract --arch=arm64 $suite, ${#PKGS[@]} packages and their dependencies)" >&2
start=$(date +%s)
# Merged /usr, as Debian 12 installs it. The extract hook runs while the downloaded .debs are still
# there: one dpkg database entry per .deb (what dpkg would have recorded had it installed them).
# shellcheck disable=SC2016
mmdebstrap --variant=extract --arch=arm64 --mode=root --format=directory --aptopt='Acquire::Retries "3"' \
  --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr --include="$(IFS=,; echo "${PKGS[*]}")" \
  --extract-hook='set -e; db="$1/var/lib/dpkg"; mkdir -p "$db/info"; : > "$db/status"
    for deb in "$1"/var/cache/apt/archives/*.deb; do
      pkg=$(dpkg-deb -f "$deb" Package); ma=$(dpkg-deb -f "$deb" Multi-Arch)
      name=$pkg; [ "$ma" = same ] && name="$pkg:$(dpkg-deb -f "$deb" Architecture)"
      { dpkg-deb -f "$deb" | sed "/^Package:/a Status: install ok installed"; echo; } >> "$db/status"
      dpkg-deb --fsys-tarfile "$deb" | tar -t | sed "s|^\./|/|; s|/$||; s|^$|/.|" > "$db/info/$name.list"
      ctl=$(mktemp -d); dpkg-deb -e "$deb" "$ctl"
      for f in shlibs symbols triggers postinst; do [ -f "$ctl/$f" ] && cp "$ctl/$f" "$db/info/$name.$f"; done
      rm -rf "$ctl"
    done' \
  "$suite" "$tmp" "$mirror" >&2 || fail "mmdebstrap of the arm64 sysroot failed (mirror $mirror)"

# Absolute links (e.g. usr/lib/aarch64-linux-gnu/libfoo.so -> /lib/...) point into the host
# when followed from outside: make each relative to its own folder inside the sysroot.
n=0
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  rel=$(realpath -m -s --relative-to="$(dirname "$link")" "$tmp$target")
  ln -sfn "$rel" "$link"
  n=$((n + 1))
done < <(find "$tmp" -type l -lname '/*' -print0)
# The links that postinst scripts make with update-alternatives (not run here), e.g.
# liblapack.so.3 and libblas.so.3, which libopencv_core needs: the highest priority's target.
alts=$(cat "$tmp"/var/lib/dpkg/info/*.postinst 2>/dev/null | sed -e ':a' -e '/\\$/{N; s/\\\n/ /; ba}' | tr '\t' ' ' |
  grep -oE 'update-alternatives +--install +/[^ $]+ +[^ $]+ +/[^ $]+ +[0-9]+' | awk '{print $6, $3, $5}' | sort -rn) || true
nalt=0
while read -r _prio link target; do
  [ -n "$link" ] && [ ! -e "$tmp$link" ] && [ ! -L "$tmp$link" ] && [ -e "$tmp$target" ] || continue
  mkdir -p "$(dirname "$tmp$link")"
  ln -s "$(realpath -m -s --relative-to="$(dirname "$tmp$link")" "$tmp$target")" "$tmp$link"
  nalt=$((nalt + 1))
done <<<"$alts"
[ -e "$tmp/usr/lib/aarch64-linux-gnu/liblapack.so.3" ] || fail "the sysroot $tmp has no liblapack.so.3 (alternatives not set up)"
[ -f "$tmp/usr/include/opencv4/opencv2/core.hpp" ] || fail "the sysroot $tmp has no OpenCV headers"
[ -s "$tmp/var/lib/dpkg/status" ] || fail "the sysroot $tmp has no dpkg database"
echo "arm64-sysroot: $(grep -c '^Package:' "$tmp/var/lib/dpkg/status") packages, $nalt alternatives set, $n absolute links made relative, $(du -sh "$tmp" | cut -f1), $(( $(date +%s) - start )) s" >&2
echo "$key" > "$tmp/.vcalib-sysroot-key"
rm -rf "$root" && mv "$tmp" "$root"
echo "$root"

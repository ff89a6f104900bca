#!/usr/bin/env bash
# Hardware-in-the-loop test: boots Debian's kernel under qemu (TCG) with the host root read-only,
# and runs tests/hil/guest.sh inside it against vivid, vcan and gpio-sim. One command, idempotent.
# Usage: tests/hil/run.sh [BUILD_DIR] [CHECK...]   (CHECK names as printed; default: all)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$top/build}" 2>/dev/null && pwd) || { echo "hil: build dir ${1:-$top/build} missing (run ./scripts/test.sh first)"; exit 1; }
shift || true
cache=${VCALIB_HIL_CACHE:-/var/cache/vcalib-hil}

ver=$("$here/prepare.sh") || { echo "hil: preparing the guest kernel failed"; exit 1; }
command -v qemu-system-x86_64 >/dev/null || { echo "hil: SKIP: qemu-system-x86_64 is not installed"; exit 0; }

work="$build/hil-work"
rm -rf "$work" && mkdir -p "$work/initramfs"/{bin,mods,proc,sys,dev,host}
cp /bin/busybox "$work/initramfs/bin/busybox"
for t in sh mount insmod mkdir cat chroot poweroff sync echo; do ln -sf busybox "$work/initramfs/bin/$t"; done
mods="virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci 9pnet 9pnet_virtio netfs fscache 9p"
for m in $mods; do
  f=$(grep -E "/${m//_/[-_]}\.ko:" "$cache/root/lib/modules/$ver/modules.dep" | head -n 1 | cut -d: -f1)
  [ -n "$f" ] && cp "$cache/root/lib/modules/$ver/$f" "$work/initramfs/mods/$m.ko"
done
echo "$mods" > "$work/initramfs/modules.list"
echo "$work" > "$work/initramfs/workdir"
cp "$here/init.sh" "$work/initramfs/init" && chmod +x "$work/initramfs/init"
(cd "$work/initramfs" && find . | cpio -o -H newc --quiet | gzip -1 > "$work/initramfs.cpio.gz")
cp "$here/guest.sh" "$work/" && cp "${VCALIB_HIL_CHECKS_FILE:-$here/checks.sh}" "$work/checks.sh"
# The drive the guest plays: frames for the vivid output node, its CAN log, DBC and intrinsics.
mkdir -p "$work/drive"
"$build/bin/vcalib" sim-export --out "$work/drive" ${VCALIB_HIL_DRIVE_ARGS:---duration 120 --step-at 75 --step-pitch 1.0} \
  || { echo "hil: vcalib sim-export failed"; exit 1; }
# The normal build's binaries, copied into the share (the guest's /tmp is its own tmpfs).
mkdir -p "$work/bin" && cp "$build/bin/vcalibd" "$build/bin/vcalib" "$work/bin/" || {
  echo "hil: FAIL: $build/bin/vcalibd and vcalib are missing (build first)"; exit 1; }
cat > "$work/env.sh" <<ENV
VCALIB_TOP=$top
VCALIB_BUILD=$build
VCALIB_BIN=$work/bin
VCALIB_HIL_CACHE=$cache
VCALIB_KVER=$ver
VCALIB_CHECKS="$*"
ENV

accel="-accel tcg,thread=multi -cpu max"
if [ -d /sys/module/kvm_intel ] || [ -d /sys/module/kvm_amd ]; then accel="-accel kvm -cpu host"; fi
echo "hil: booting $ver under qemu ($accel)"
start=$(date +%s)
timeout "${VCALIB_HIL_TIMEOUT:-540}" qemu-system-x86_64 $accel -smp 2 -m 1536 -nographic -no-reboot \
  -bios /usr/share/qemu/qboot.rom -kernel "$cache/vmlinux-$ver" -initrd "$work/initramfs.cpio.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$work",mount_tag=work,security_model=none,multidevs=remap \
  -serial stdio -monitor none > "$work/console.log" 2>&1
qrc=$?
cat "$work/console.log" | tr -d '\r' | grep -v -E 'schedule_timeout: wrong timeout value|^\s*$' || true
echo "hil: guest finished after $(( $(date +%s) - start )) s (qemu exit $qrc)"
if [ ! -f "$work/rc" ]; then
  if [ "$qrc" -eq 124 ]; then echo "hil: FAIL: the guest timed out"; exit 1; fi
  # qemu itself could not start (no kernel output at all): skip; anything else is a failure.
  if [ "$qrc" -ne 0 ] && ! grep -q -E "Linux version|reboot: |init: " "$work/console.log"; then
    echo "hil: SKIP: qemu could not start (exit $qrc):"; tail -n 5 "$work/console.log"; exit 0
  fi
  echo "hil: FAIL: the guest ran but reported no result (see $work/console.log)"; exit 1
fi
exit "$(cat "$work/rc")"

#!/usr/bin/env bash
# Hardware-in-the-loop test: boots Debian's kernel under qemu (TCG) with the host root read-only,
# systemd as PID 1 on a tmpfs overlay of it, and runs tests/hil/guest.sh inside it against vivid,
# vcan and gpio-sim, then vcalibd@ from the .deb under the shipped unit. One command, idempotent.
# Usage: tests/hil/run.sh [BUILD_DIR] [CHECK...]   (CHECK names as printed; default: all)
# VCALIB_HIL_SYSTEMD=0: chroot into the host root instead of booting systemd (no systemd checks).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$top/build}" 2>/dev/null && pwd) || { echo "hil: build dir ${1:-$top/build} missing (run ./scripts/test.sh first)"; exit 1; }
shift || true
cache=${VCALIB_HIL_CACHE:-/var/cache/vcalib-hil}

# Whether qemu can run at all is decided first: without it the test skips (exit 0).
ver=$("$here/prepare.sh"); prc=$?
command -v qemu-system-x86_64 >/dev/null || { echo "hil: SKIP: qemu-system-x86_64 is not installed (prepare.sh exit $prc)"; exit 0; }
[ -f /usr/share/qemu/qboot.rom ] || { echo "hil: SKIP: /usr/share/qemu/qboot.rom is missing (package qemu-system-data)"; exit 0; }
[ "$prc" -eq 0 ] && [ -n "$ver" ] || { echo "hil: FAIL: preparing the guest kernel failed (tests/hil/prepare.sh exit $prc)"; exit 1; }

work="$build/hil-work"
rm -rf "$work" && mkdir -p "$work/initramfs"/{bin,mods,proc,sys,dev,host}
cp /bin/busybox "$work/initramfs/bin/busybox"
for t in sh mount umount insmod mkdir cat cp chroot switch_root poweroff sync echo; do ln -sf busybox "$work/initramfs/bin/$t"; done
mods="virtio_ring virtio virtio_pci_modern_dev virtio_pci_legacy_dev virtio_pci 9pnet 9pnet_virtio netfs fscache 9p overlay"
for m in $mods; do
  f=$(grep -E "/${m//_/[-_]}\.ko:" "$cache/root/lib/modules/$ver/modules.dep" | head -n 1 | cut -d: -f1)
  [ -n "$f" ] && cp "$cache/root/lib/modules/$ver/$f" "$work/initramfs/mods/$m.ko"
done
echo "$mods" > "$work/initramfs/modules.list"
echo "$work" > "$work/initramfs/workdir"
pid1=systemd; [ "${VCALIB_HIL_SYSTEMD:-1}" = 0 ] && pid1=chroot
echo "$pid1" > "$work/initramfs/pid1"
cp "$here/init.sh" "$work/initramfs/init" && chmod +x "$work/initramfs/init"
(cd "$work/initramfs" && find . | cpio -o -H newc --quiet | gzip -1 > "$work/initramfs.cpio.gz")
# The normal build's daemon under test, copied into the share (the guest's /tmp is its own tmpfs).
[ -x "$build/bin/vcalibd" ] && [ -x "$build/bin/vcalib" ] && [ -x "$build/bin/vcalib-hil-play-frames" ] || {
  echo "hil: FAIL: $build/bin/vcalibd, vcalib or vcalib-hil-play-frames is missing (build them first)"; exit 1; }
mkdir -p "$work/bin" && cp "$build/bin/vcalibd" "$build/bin/vcalib-hil-play-frames" "$work/bin/" ||
  { echo "hil: FAIL: cannot copy vcalibd and the frame player into $work/bin"; exit 1; }
cp "$here/guest.sh" "$here/lcm_follow.py" "$here/checks_systemd.sh" "$work/" &&
  cp "${VCALIB_HIL_CHECKS_FILE:-$here/checks.sh}" "$work/checks.sh"
if [ "$pid1" = systemd ]; then
  # The package the systemd checks install: cpack as in scripts/check-package.sh, into
  # BUILD_DIR/package (where that test leaves it too); made again only when something it packs
  # from the build or from systemd/ is newer than the newest .deb there.
  deb=$(ls -t "$build"/package/vcalib_*.deb 2>/dev/null | head -n 1)
  if [ -z "$deb" ] || [ -n "$(find "$build/bin" "$build/lcmtypes" "$top/systemd" -newer "$deb" -print -quit 2>/dev/null)" ]; then
    echo "hil: cpack -G DEB (output $build/package)"
    mkdir -p "$build/package" && (cd "$build" && cpack -G DEB -B "$build/package" > "$work/cpack.log" 2>&1) ||
      { cat "$work/cpack.log"; echo "hil: FAIL: cpack -G DEB failed"; exit 1; }
    rm -rf "$build/package/_CPack_Packages"
    deb=$(ls -t "$build"/package/vcalib_*.deb | head -n 1)
  fi
  cp "$deb" "$work/vcalib.deb" || { echo "hil: FAIL: no .deb to install"; exit 1; }
  # The guest's /etc/systemd (copied in by init.sh; systemd runs with --unit=vcalib-hil.target):
  # basic.target and the test service, which runs guest.sh, writes $work/rc and powers off.
  # Masked: the generators and units that cost boot time under TCG (every file is a 9p round trip)
  # and that the test does not need: timers, dbus, coldplug (the test's devices come later, udevd
  # sees them), module loading (guest.sh does it), sysusers (the package's preinst runs it), API mounts
  # nothing here uses, the host's enabled extras. Kept: journald, udevd, tmpfiles.
  sd="$work/etc-systemd"
  mkdir -p "$sd/system" "$sd/system-generators"
  cat > "$sd/system/vcalib-hil.target" <<UNIT
[Unit]
Description=vcalib VM test
Requires=basic.target vcalib-hil.service
After=basic.target vcalib-hil.service
AllowIsolate=yes
UNIT
  cat > "$sd/system/vcalib-hil.service" <<UNIT
[Unit]
Description=vcalib VM test (tests/hil/guest.sh)
Wants=systemd-udevd.service
After=basic.target systemd-journald.service systemd-udevd.service
[Service]
Type=oneshot
ExecStart=/bin/sh -c 'bash $work/guest.sh; echo \$\$? > $work/rc; sync; systemctl poweroff -ff'
StandardOutput=tty
StandardError=inherit
TimeoutStartSec=infinity
FailureAction=poweroff-immediate
UNIT
  for u in timers.target dbus.socket dbus.service systemd-udev-trigger.service modprobe@.service \
           systemd-modules-load.service systemd-remount-fs.service systemd-timesyncd.service \
           systemd-pstore.service systemd-firstboot.service systemd-repart.service \
           systemd-pcrphase-sysinit.service systemd-pcrphase.service proc-sys-fs-binfmt_misc.automount \
           systemd-binfmt.service systemd-journal-flush.service systemd-update-utmp.service \
           systemd-machine-id-commit.service systemd-random-seed.service systemd-sysctl.service \
           systemd-sysusers.service systemd-tmpfiles-setup-dev.service dev-hugepages.mount dev-mqueue.mount \
           sys-kernel-debug.mount sys-kernel-tracing.mount sys-fs-fuse-connections.mount; do
    ln -sf /dev/null "$sd/system/$u"
  done
  for g in /lib/systemd/system-generators/*; do ln -sf /dev/null "$sd/system-generators/${g##*/}"; done
  # The dpkg database in the initramfs (a second, uncompressed cpio; init.sh copies it into a
  # tmpfs over /var/lib/dpkg): dpkg reading its ~1200 file lists over 9p took a minute under TCG.
  # Of info/, what installing a package reads: the file lists, and the postinst scripts (triggers).
  truncate -s %4 "$work/initramfs.cpio.gz" &&  # the kernel finds the next archive 4-byte aligned
    (cd /var/lib && { find dpkg -path dpkg/info -prune -o -print; echo dpkg/info
                      find dpkg/info -name '*.list' -o -name '*.postinst'; } | cpio -o -H newc --quiet) >> "$work/initramfs.cpio.gz" ||
    { echo "hil: FAIL: cannot pack /var/lib/dpkg into the initramfs"; exit 1; }
fi
# The LCM types as Python, for decoding lcm-logger's log in the guest.
lcm-gen -p --ppath "$work/lcmpy" "$top"/lcmtypes/*.lcm > /dev/null || { echo "hil: FAIL: lcm-gen -p failed"; exit 1; }
# The drives the guest plays (frames for the vivid output node, CAN log, DBC, intrinsics, truth):
# the same straight road at 15 m/s, with the nominal mounting and with the mounting stepped by
# +1 deg pitch. The guest loops the first and switches to the second once calibrated.
secs=${VCALIB_HIL_DRIVE_S:-30}
mkdir -p "$work/drive" "$work/drive-step"
"$build/bin/vcalib" sim-export --out "$work/drive" --duration "$secs" &&
  "$build/bin/vcalib" sim-export --out "$work/drive-step" --duration "$secs" --step-at 0 --step-pitch 1.0 ||
  { echo "hil: FAIL: vcalib sim-export failed"; exit 1; }
cat > "$work/env.sh" <<ENV
VCALIB_TOP=$top
VCALIB_BUILD=$build
VCALIB_BIN=$work/bin
VCALIB_HIL_CACHE=$cache
VCALIB_KVER=$ver
VCALIB_CHECKS="$*"
VCALIB_PID1=$pid1
ENV

accel="-accel tcg,thread=multi -cpu max"
if [ -d /sys/module/kvm_intel ] || [ -d /sys/module/kvm_amd ]; then accel="-accel kvm -cpu host"; fi
echo "hil: booting $ver under qemu ($accel)"
start=$(date +%s)
timeout "${VCALIB_HIL_TIMEOUT:-900}" qemu-system-x86_64 $accel -smp 2 -m 1536 -nographic -no-reboot \
  -bios /usr/share/qemu/qboot.rom -kernel "$cache/vmlinux-$ver" -initrd "$work/initramfs.cpio.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$work",mount_tag=work,security_model=none,multidevs=remap \
  -serial stdio -monitor none > "$work/console.log" 2>&1
qrc=$?
cat "$work/console.log" | tr -d '\r' | grep -v -E 'schedule_timeout: wrong timeout value|^\s*$' || true
echo "hil: guest finished after $(( $(date +%s) - start )) s (qemu exit $qrc)"
if [ ! -f "$work/rc" ]; then
  # qemu itself could not start or boot the kernel (no output from the kernel or the guest's init
  # at all): skip. A guest that booted and reported no result is a failure.
  if ! grep -q -E "hil-init:|Kernel panic|Linux version|guest: " "$work/console.log" && { [ "$qrc" -ne 0 ] || [ ! -s "$work/console.log" ]; }; then
    echo "hil: SKIP: qemu could not start or boot the guest kernel (qemu exit $qrc):"; tail -n 5 "$work/console.log"; exit 0
  fi
  if [ "$qrc" -eq 124 ]; then echo "hil: FAIL: the guest timed out after ${VCALIB_HIL_TIMEOUT:-900} s"; exit 1; fi
  echo "hil: FAIL: the guest ran but reported no result (see $work/console.log)"; exit 1
fi
rc=$(cat "$work/rc")
# A guest that passed but did not power off (a unit that does not stop, e.g. vcalibd ignoring
# SIGTERM at shutdown) fails too.
if [ "$rc" = 0 ] && [ "$qrc" -eq 124 ]; then
  echo "hil: FAIL: the checks passed but the guest did not power off within ${VCALIB_HIL_TIMEOUT:-900} s"; exit 1
fi
if [ "$rc" = 0 ]; then echo "hil: PASS"; else echo "hil: FAIL: guest exit $rc"; fi
exit "$rc"

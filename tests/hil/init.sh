#!/bin/sh
# Guest /init (busybox): mounts the host root read-only over 9p and a read-write work share, then
# either boots systemd as PID 1 on an overlay of that root (default) or chroots into it and runs
# the test script; both power off at the end with the exit code in $work/rc.
export PATH=/bin
echo "hil-init: kernel booted, init running"  # run.sh tells "qemu could not start" from this
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in $(cat /modules.list); do insmod "/mods/$m.ko" 2>/dev/null; done
work=$(cat /workdir)
mkdir -p /host
mount -t 9p -o trans=virtio,version=9p2000.L,ro,cache=loose,msize=262144 hostroot /host || {
  echo "init: cannot mount the host root over 9p"; poweroff -f; }
root=/host tmpfs_dirs="tmp run root var/tmp"
if [ "$(cat /pid1)" = systemd ]; then
  # A writable root for systemd and dpkg: a tmpfs overlay over the read-only host root.
  mkdir -p /ovl /newroot
  mount -t tmpfs -o mode=0755 tmpfs /ovl && mkdir -p /ovl/upper /ovl/work &&
    mount -t overlay overlay -o lowerdir=/host,upperdir=/ovl/upper,workdir=/ovl/work /newroot || {
    echo "init: cannot mount an overlay over the host root"; poweroff -f; }
  root=/newroot tmpfs_dirs="tmp root var/tmp"  # systemd mounts /run
fi
for d in $tmpfs_dirs; do mount -t tmpfs tmpfs "$root/$d" 2>/dev/null; done
# After the tmpfs mounts, so that a checkout under /tmp stays visible (make its mount point).
mkdir -p "$root$work" 2>/dev/null
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 work "$root$work" || {
  echo "init: cannot mount the work share at $work"; poweroff -f; }
if [ "$root" = /newroot ]; then
  # systemd mounts /proc, /sys, /dev and /run itself; the test runs as vcalib-hil.service (see
  # run.sh), which writes $work/rc and powers off. The host's fstab is not the guest's.
  # A host that is a container (/.dockerenv) would make systemd think the VM is one too: it
  # would skip units and take its options from its own argv only (so they are given there).
  cp -a "/newroot$work/etc-systemd/." /newroot/etc/systemd/ && : > /newroot/etc/fstab
  rm -f /newroot/.dockerenv /newroot/.containerenv
  # The dpkg database from the initramfs (run.sh): much faster for dpkg than the 9p copy.
  if [ -d /dpkg ]; then mount -t tmpfs tmpfs /newroot/var/lib/dpkg && cp -a /dpkg/. /newroot/var/lib/dpkg/; fi
  umount /proc /sys /dev 2>/dev/null
  exec switch_root /newroot /lib/systemd/systemd --unit=vcalib-hil.target --show-status=error
fi
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mkdir -p /host/dev/pts /host/dev/shm
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmpfs /host/dev/shm
ln -sf /proc/self/fd /host/dev/fd  # bash process substitution
chroot /host /bin/bash "$work/guest.sh" > /dev/console 2>&1
echo $? > "/host$work/rc"
sync
poweroff -f

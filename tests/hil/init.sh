#!/bin/sh
# Guest /init (busybox): mounts the host root read-only over 9p, a read-write work share, chroots
# into it, runs the test script and powers off. The exit code goes to $work/rc.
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
for d in tmp run root var/tmp; do mount -t tmpfs tmpfs "/host/$d" 2>/dev/null; done
# After the tmpfs mounts, so that a checkout under /tmp stays visible (make its mount point).
mkdir -p "/host$work" 2>/dev/null
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 work "/host$work" || {
  echo "init: cannot mount the work share at $work"; poweroff -f; }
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

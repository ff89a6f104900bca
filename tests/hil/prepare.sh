#!/usr/bin/env bash
# Prepares the VM test (idempotent): Debian's kernel, its modules, gpio-sim built out of tree, vmlinux.
# Everything comes from Debian packages, downloaded (not installed) into $VCALIB_HIL_CACHE.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cache=${VCALIB_HIL_CACHE:-/var/cache/vcalib-hil}
bash "$here/../../scripts/install-deps.sh" --with-hil >/dev/null

ver=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-/{sub("linux-image-","",$2); print $2; exit}')
if [ -z "$ver" ]; then
  apt-get update -q >/dev/null
  ver=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-/{sub("linux-image-","",$2); print $2; exit}')
fi
[ -n "$ver" ] || { echo "prepare.sh: cannot find Debian's linux-image-amd64 version" >&2; exit 1; }
series=${ver%%-*}; series=${series%.*}   # 6.1.0-58-amd64 -> 6.1
common=${ver%-amd64}-common
stamp="$cache/ready-$ver"
if [ -f "$stamp" ]; then echo "$ver"; exit 0; fi

# One download folder per kernel version, so that a later version never mixes with this one.
dl="$cache/dl-$ver"
rm -rf "$dl" "$cache/src" && mkdir -p "$dl" "$cache/root" "$cache/src"
(cd "$dl" && apt-get download -q "linux-image-$ver" "linux-headers-$ver" "linux-headers-$common" \
   "linux-kbuild-$series" "linux-source-$series" >/dev/null 2>&1) ||
  { echo "prepare.sh: apt-get download of Debian's linux-image/headers/kbuild/source $ver failed" >&2; exit 1; }
for d in "$dl"/linux-image-*.deb "$dl"/linux-headers-*.deb "$dl"/linux-kbuild-*.deb; do
  dpkg-deb -x "$d" "$cache/root"
done
depmod -b "$cache/root" "$ver"

# vmlinux: the uncompressed kernel boots faster under TCG (qboot, no decompression).
vmlinuz="$cache/root/boot/vmlinuz-$ver"
off=$(grep -abo $'\xfd7zXZ' "$vmlinuz" | head -n 1 | cut -d: -f1)
tail -c +"$((off + 1))" "$vmlinuz" | xz -dc --single-stream > "$cache/vmlinux-$ver" 2>/dev/null || true
head -c 4 "$cache/vmlinux-$ver" | grep -q ELF || { echo "prepare.sh: no ELF kernel extracted from $vmlinuz" >&2; exit 1; }

# gpio-sim and irq_sim are not in Debian's kernel: build them from linux-source against the headers.
dpkg-deb --fsys-tarfile "$dl"/linux-source-"$series"_*.deb | tar -x -C "$cache/src" --wildcards '*.tar.xz'
src=linux-source-$series
tar -xJf "$cache/src/usr/src/$src.tar.xz" -C "$cache/src" "$src/drivers/gpio/gpio-sim.c" \
  "$src/drivers/gpio/gpiolib.h" "$src/kernel/irq/irq_sim.c"
mod="$cache/gpiosim"
rm -rf "$mod" && mkdir -p "$mod"
cp "$cache/src/$src/drivers/gpio/gpio-sim.c" "$cache/src/$src/drivers/gpio/gpiolib.h" \
   "$cache/src/$src/kernel/irq/irq_sim.c" "$mod/"
# irq_to_desc is not exported to modules; irq_sim is normally built in (and needs a licence as a module).
sed -i 's|handle_simple_irq(irq_to_desc(irqnum))|generic_handle_irq(irqnum)|' "$mod/irq_sim.c"
sed -i '0,/^#include/s//#include <linux\/module.h>\n#include/' "$mod/irq_sim.c"
echo 'MODULE_LICENSE("GPL");' >> "$mod/irq_sim.c"
echo 'obj-m += irq_sim.o gpio-sim.o' > "$mod/Kbuild"
hdr="$cache/root/usr/src/linux-headers-$ver"
sed -i "s|^include /usr/src/linux-headers-$common/Makefile|include $cache/root/usr/src/linux-headers-$common/Makefile|" "$hdr/Makefile"
make -s -C "$hdr" M="$mod" modules >/dev/null
rm -rf "$cache/src"
touch "$stamp"
echo "$ver"

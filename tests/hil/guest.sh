#!/bin/bash
# Runs inside the VM guest (under systemd, or chrooted into the host root): sets up vcan0, vivid and gpio-sim, then the checks.
set -u
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root
work=$(dirname "$0")
. "$work/env.sh"
modprobe_() { modprobe -d "$VCALIB_HIL_CACHE/root" "$@"; }
pass=0; fail=0
check() {  # check NAME COMMAND...: runs the command, prints one line "PASS|FAIL NAME (N s)"
  local name=$1; shift; local s0=$SECONDS
  if "$@" > "$work/$name.log" 2>&1; then echo "PASS $name ($((SECONDS - s0)) s)"; pass=$((pass + 1));
  else echo "FAIL $name ($((SECONDS - s0)) s)"; sed 's/^/    /' "$work/$name.log" | tail -n 25; fail=$((fail + 1)); fi
}

setup_lo() { ip link set lo up && ip route add 239.0.0.0/8 dev lo; }
setup_can() {
  for m in can-dev vcan can can-raw; do modprobe_ "$m" || return 1; done
  ip link add dev vcan0 type vcan && ip link set up vcan0
}
setup_video() {
  for m in rc-core cec mc videodev videobuf2-common videobuf2-v4l2 videobuf2-memops videobuf2-vmalloc \
           videobuf2-dma-contig v4l2-dv-timings v4l2-tpg; do modprobe_ "$m" || return 1; done
  modprobe_ vivid n_devs=1 node_types=0x101 || return 1
  for d in /sys/class/video4linux/video*; do
    case $(cat "$d/name") in
      *vid-cap*) echo "/dev/$(basename "$d")" > "$work/video_cap" ;;
      *vid-out*) echo "/dev/$(basename "$d")" > "$work/video_out" ;;
    esac
  done
  [ -s "$work/video_cap" ] && [ -s "$work/video_out" ]
}
setup_gpio() {
  modprobe_ configfs || true
  mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config || return 1
  insmod "$VCALIB_HIL_CACHE/gpiosim/irq_sim.ko" && insmod "$VCALIB_HIL_CACHE/gpiosim/gpio-sim.ko" || return 1
  local c=/sys/kernel/config/gpio-sim/vcalib
  mkdir -p "$c/bank0" && echo 4 > "$c/bank0/num_lines" && echo vcalib-sim > "$c/bank0/label" || return 1
  local i=0
  for n in calibrated drift_alarm camera_trigger; do
    mkdir -p "$c/bank0/line$i" && echo "$n" > "$c/bank0/line$i/name"; i=$((i + 1))
  done
  echo 1 > "$c/live" || return 1
  cat "$c/bank0/chip_name" > "$work/gpio_chip" && cat "$c/dev_name" > "$work/gpio_dev"
}
# run_checks ALIVE NAME:FUNCTION...: the checks in order, each building on the state the ones before
# it leave; with check names given (VCALIB_CHECKS), up to the last one named (none if none is).
# ALIVE: a command that must succeed (else it prints why) before each check after the first.
run_checks() {
  local alive=$1 i last why; shift; local list=("$@"); last=${#list[@]}
  if [ -n "$VCALIB_CHECKS" ]; then
    last=0
    for i in "${!list[@]}"; do grep -qw "${list[$i]%%:*}" <<<"$VCALIB_CHECKS" && last=$((i + 1)); done
  fi
  for ((i = 0; i < last; i++)); do
    if [ "$i" -gt 0 ] && ! why=$($alive); then echo "FAIL ${list[$i]%%:*} ($why)"; fail=$((fail + 1)); continue; fi
    VCALIB_CHECKS='' check "${list[$i]%%:*}" "${list[$i]#*:}"
  done
}
gpio_value() {  # gpio_value OFFSET: the value the simulator sees on that line
  cat "/sys/devices/platform/$(cat "$work/gpio_dev")/$(cat "$work/gpio_chip")/sim_gpio$1/value"
}

echo "guest: kernel $(uname -r), $(nproc) cpus, PID 1 $(cat /proc/1/comm), up $(cut -d' ' -f1 /proc/uptime) s"
# Under systemd, the package for checks_systemd.sh goes in while the devices are set up (dpkg -i
# takes ~15 s under TCG); the vcalibd checks wait for it, so that it does not load their VM.
# dpkg -i in its two steps, with udev made to read its rules between them: udev parses a rules
# file when it lands (at its next event), so the package's 60-vcalib-gpio.rules must work when
# parsed before the postinst runs; the groups it names come from the preinst.
if [ "${VCALIB_PID1:-}" = systemd ] && { [ -z "$VCALIB_CHECKS" ] || grep -q systemd_ <<<"$VCALIB_CHECKS"; }; then
  (s0=$SECONDS; export DEBIAN_FRONTEND=noninteractive
   dpkg --unpack "$work/vcalib.deb" && udevadm control --reload && dpkg --configure vcalib; rc=$?
   echo "dpkg -i: exit $rc after $((SECONDS - s0)) s"; exit "$rc") > "$work/dpkg.log" 2>&1 &
  dpkg_pid=$!
fi
# The environment checks always run (the vcalibd checks need them); checks.sh picks its own.
check env_lo_multicast setup_lo
check env_vcan setup_can
check env_vivid setup_video
check env_gpio_sim setup_gpio

# shellcheck disable=SC2034  # dpkg_rc: for checks_systemd.sh
if [ -n "${dpkg_pid:-}" ]; then
  s0=$SECONDS; wait "$dpkg_pid"; dpkg_rc=$?; dpkg_pid=
  echo "guest: dpkg -i exit $dpkg_rc, $((SECONDS - s0)) s after the environment checks"
fi
if [ -f "$work/checks.sh" ]; then . "$work/checks.sh"; fi
# vcalibd@ from the .deb under the shipped unit, when systemd is PID 1 (run.sh's default).
if [ "${VCALIB_PID1:-}" = systemd ]; then . "$work/checks_systemd.sh"; fi
echo "guest: checks done, up $(cut -d' ' -f1 /proc/uptime) s"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]

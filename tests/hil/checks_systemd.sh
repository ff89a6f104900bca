# The systemd checks of the VM test: the .deb installed, vcalibd@hil under the shipped unit with
# systemd as PID 1. Sourced by guest.sh after checks.sh, whose set-up it reuses (write_config,
# configure_video, play, start_can, wait_for, now_us; the devices of guest.sh's env_* checks; the
# package guest.sh installed, $dpkg_rc).
# shellcheck shell=bash disable=SC2154  # work, cap, drive, ...: set by guest.sh and checks.sh
sd_unit=vcalibd@hil.service
sd_bad=vcalibd@bad.service
sd_state=/var/lib/vcalib/hil  # StateDirectory=vcalib/%i
declare -A P
# sd_show [UNIT]: the unit's properties into P[...] and the usual ones, on one line, into $SD (one
# systemctl call: each costs ~0.3 s under TCG)
sd_show() {
  local k v; P=()
  while IFS='=' read -r k v; do P[$k]=$v; done < <(systemctl show "${1:-$sd_unit}" -p ActiveState,SubState,Result,MainPID,ExecMainCode,ExecMainStatus,NRestarts,StatusText,ActiveEnterTimestampMonotonic,WatchdogTimestampMonotonic)
  SD="${P[ActiveState]}/${P[SubState]} Result=${P[Result]} MainPID=${P[MainPID]} ExecMainStatus=${P[ExecMainStatus]} NRestarts=${P[NRestarts]}"
}
sd_journal() { journalctl -b --no-pager -o short-monotonic -u "$@"; }

# 1. dpkg -i of the package; `systemctl start` of the Type=notify unit returns once vcalibd sent
#    READY=1: active/running, as the vcalib user, on the devices' groups that udev set.
check_sd_ready() {
  [ "$(cat /proc/1/comm)" = systemd ] || { echo "PID 1 is $(cat /proc/1/comm), not systemd"; return 1; }
  cat "$work/dpkg.log"; [ "${dpkg_rc:-1}" -eq 0 ] || { echo "dpkg -i failed"; return 1; }  # guest.sh
  echo "$(id vcalib); the unit: $(systemctl show -p FragmentPath --value "$sd_unit")"
  # checks.sh's daemon (sent SIGTERM) and frame player hold the video nodes until they are gone.
  [ -n "${daemon_pid:-}" ] && wait "$daemon_pid" 2>/dev/null
  [ -n "${video_pid:-}" ] && { kill "$video_pid" 2>/dev/null; wait "$video_pid" 2>/dev/null; video_pid=; }
  # The package's rules (60-vcalib-gpio.rules, group gpio) apply to devices udev sees after the
  # install: re-trigger the ones that came before it (when dpkg ran slower than gpio-sim's set-up).
  udevadm control --reload && udevadm trigger --action=change --subsystem-match=gpio \
    --subsystem-match=video4linux && udevadm settle
  local chip; chip=/dev/$(cat "$work/gpio_chip")
  ls -l "$cap" "$chip"
  # udev resolves GROUP= when it parses the rules file; a group made after that is never seen
  # (its log says "Unknown group"), which the preinst prevents.
  [ "$(stat -c %G "$chip")" = gpio ] || { echo "$chip: group $(stat -c %G "$chip"), not gpio (60-vcalib-gpio.rules)"
    journalctl -b --no-pager -u systemd-udevd | grep -i 'gpio' | tail -n 5; return 1; }
  write_config /etc/vcalib/hil.yaml "save_interval_s: 5" || return 1  # the directory: $STATE_DIRECTORY
  # The unit has PrivateTmp=yes: a work share under /tmp (a CI clone there) is not visible to the
  # daemon, so the files the configuration names go where an installation keeps them.
  mkdir -p /etc/vcalib/hil-drive && cp "$drive/intrinsics.yaml" "$drive/vehicle.dbc" /etc/vcalib/hil-drive/ &&
    sed -i "s|$drive/|/etc/vcalib/hil-drive/|" /etc/vcalib/hil.yaml || return 1
  configure_video > /dev/null && play "$drive" && start_can || return 1
  local t0; t0=$(now_us)
  systemctl start "$sd_unit" || { sd_show; echo "systemctl start failed: $SD"; sd_journal "$sd_unit" | tail -n 20; return 1; }
  local ms=$(( ($(now_us) - t0) / 1000 )); sd_show
  echo "systemctl start returned after $ms ms: $SD"
  echo "status: ${P[StatusText]}"
  local pid=${P[MainPID]} user; user=$(stat -c %U /proc/"$pid")
  echo "main process $pid runs as $user, groups: $(id -Gn vcalib)"
  [ "${P[ActiveState]}/${P[SubState]}" = active/running ] && [ "$user" = vcalib ]
}

# 2. The daemon pings the watchdog; stopped (SIGSTOP), it is killed after WatchdogSec and
#    restarted (Restart=on-failure): NRestarts + 1, a new main process, active/running (READY) again.
check_sd_watchdog() {
  sd_show; echo "before: $SD"
  local pid0=${P[MainPID]} n0=${P[NRestarts]} ready=${P[ActiveEnterTimestampMonotonic]}
  # systemd stamps the watchdog at READY=1 and at every WATCHDOG=1 (every WatchdogSec/4 here).
  wait_for 10 eval 'sd_show; [ "${P[WatchdogTimestampMonotonic]}" -gt "$ready" ]' ||
    { echo "no WATCHDOG=1 within 10 s of READY"; return 1; }
  echo "latest WATCHDOG=1 $(( (${P[WatchdogTimestampMonotonic]} - ready) / 1000 )) ms after READY"
  local t0=$SECONDS; kill -STOP "$pid0" || return 1
  wait_for 90 eval 'sd_show; [ "${P[NRestarts]}" -gt "$n0" ] && [ "${P[SubState]}" = running ]'
  echo "SIGSTOP to $pid0; $((SECONDS - t0)) s later: $SD"
  sd_journal "$sd_unit" | grep -E 'Watchdog timeout|Main process exited|Scheduled restart|Started' | tail -n 4
  [ "${P[NRestarts]}" -gt "$n0" ] && [ "${P[MainPID]}" != "$pid0" ] && [ "${P[MainPID]}" != 0 ] &&
    [ "${P[SubState]}" = running ] && ! kill -0 "$pid0" 2>/dev/null &&
    sd_journal "$sd_unit" | grep -q 'Watchdog timeout'
}

# 3. `systemctl stop` (SIGTERM): inactive with Result=success, and the state file written then, in
#    the StateDirectory, owned by vcalib (directory mode 0750, the file 0600 from UMask=0077).
check_sd_state() {
  local t0; t0=$(now_us)
  systemctl stop "$sd_unit" || return 1
  local ms=$(( ($(now_us) - t0) / 1000 )); sd_show
  echo "stopped after $ms ms: $SD"
  local f=$sd_state/hil.state.json m
  ls -ld "$sd_state" "$f" || return 1
  m=$(stat -c '%.6Y' "$f" | tr -d .)
  echo "state file written $(( (m - t0) / 1000 )) ms after the stop began"
  sd_journal "$sd_unit" | grep -F 'STATE_DIRECTORY' | tail -n 1
  [ "${P[ActiveState]}" = inactive ] && [ "${P[Result]}" = success ] && [ "$m" -ge "$t0" ] &&
    [ "$(stat -c '%U:%G %a' "$sd_state")" = "vcalib:vcalib 750" ] && [ "$(stat -c '%U:%G %a' "$f")" = "vcalib:vcalib 600" ]
}

# 4. A configuration error: vcalibd exits 78 and the unit ends failed, not restarted
#    (RestartPreventExitStatus=78). systemd decides at the exit: a unit to be restarted would be
#    in activating/auto-restart for RestartSec (5 s), not failed/failed.
check_sd_exit78() {
  sed 's|^intrinsics: .*|intrinsics: /etc/vcalib/no-such-intrinsics.yaml|' /etc/vcalib/hil.yaml > /etc/vcalib/bad.yaml
  if systemctl start "$sd_bad"; then echo "systemctl start $sd_bad succeeded"; return 1; fi
  sd_show "$sd_bad"; echo "after systemctl start: $SD"
  sd_journal "$sd_bad" | tail -n 4
  [ "${P[ActiveState]}/${P[SubState]}" = failed/failed ] && [ "${P[Result]}" = exit-code ] &&
    [ "${P[ExecMainStatus]}" = 78 ] && [ "${P[NRestarts]}" = 0 ] && ! sd_journal "$sd_bad" | grep -q 'Scheduled restart'
}

# 5. journald has vcalibd's log levels (its "<N>" prefixes on stderr, drivers/log.cpp): notice (5)
#    from vcalibd@hil, the configuration error at err (3); no prefix left in a message.
check_sd_journal() {
  journalctl -b --no-pager -o json -u "$sd_unit" -u "$sd_bad" | python3 -c '
import collections, json, re, sys
n, first, raw = collections.Counter(), {}, []
for line in sys.stdin:
    e = json.loads(line)
    if e.get("SYSLOG_IDENTIFIER") != "vcalibd": continue
    m = e.get("MESSAGE"); m = m if isinstance(m, str) else bytes(m).decode(errors="replace")
    key = (e.get("_SYSTEMD_UNIT"), int(e.get("PRIORITY", -1)))
    n[key] += 1; first.setdefault(key, m)
    if re.match(r"<\d>", m): raw.append(m)
for k in sorted(n): print("%s PRIORITY=%d: %d entries, first: %s" % (k[0], k[1], n[k], first[k][:110]))
for m in raw[:3]: print("unparsed prefix:", m)
hil = {p for u, p in n if u == sys.argv[1]}
ok = 5 in hil and "no-such-intrinsics" in first.get((sys.argv[2], 3), "") and not raw
sys.exit(0 if ok else 1)' "$sd_unit" "$sd_bad"
}

systemd_checks=(systemd_ready:check_sd_ready systemd_watchdog_restart:check_sd_watchdog
  systemd_state_directory:check_sd_state systemd_exit78_no_restart:check_sd_exit78
  systemd_journal_levels:check_sd_journal)
run_checks true "${systemd_checks[@]}"
systemctl stop "$sd_unit" 2>/dev/null
kill "${video_pid:-}" "${can_pid:-}" 2>/dev/null

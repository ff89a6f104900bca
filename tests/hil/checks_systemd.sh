# The systemd checks of the VM test: the .deb installed, vcalibd@hil under the shipped unit with
# systemd as PID 1. Sourced by guest.sh after checks.sh, whose set-up it reuses (write_config,
# configure_video, play, start_can, wait_for, now_us; the devices of guest.sh's env_* checks).
# shellcheck shell=bash disable=SC2154  # work, cap, drive, ...: set by guest.sh and checks.sh
sd_unit=vcalibd@hil.service
sd_bad=vcalibd@bad.service
sd_state=/var/lib/vcalib/hil  # StateDirectory=vcalib/%i
sd_prop() { systemctl show -p "$1" --value "${2:-$sd_unit}"; }  # sd_prop PROPERTY [UNIT]
sd_props() { systemctl show -p ActiveState,SubState,Result,MainPID,ExecMainCode,ExecMainStatus,NRestarts "$1" | tr '\n' ' '; echo; }
sd_journal() { journalctl -b --no-pager -o short-monotonic -u "$@"; }

# 1. dpkg -i of the package; `systemctl start` of the Type=notify unit returns once vcalibd sent
#    READY=1: active/running, as the vcalib user, on the devices' groups that udev set.
check_sd_ready() {
  [ "$(cat /proc/1/comm)" = systemd ] || { echo "PID 1 is $(cat /proc/1/comm), not systemd"; return 1; }
  echo "PID 1: $(systemctl --version | head -n 1)"
  journalctl -b --no-pager -o short-monotonic _PID=1 > "$work/boot-journal.log"
  # checks.sh's daemon (sent SIGTERM) and frame player hold the video nodes until they are gone.
  [ -n "${daemon_pid:-}" ] && wait "$daemon_pid" 2>/dev/null
  [ -n "${video_pid:-}" ] && { kill "$video_pid" 2>/dev/null; wait "$video_pid" 2>/dev/null; video_pid=; }
  local t=$SECONDS
  DEBIAN_FRONTEND=noninteractive dpkg -i "$work/vcalib.deb" || { echo "dpkg -i failed"; return 1; }
  echo "dpkg -i: $((SECONDS - t)) s; $(id vcalib)"
  udevadm settle
  ls -l "$cap" "/dev/$(cat "$work/gpio_chip")"
  write_config /etc/vcalib/hil.yaml "save_interval_s: 5" || return 1  # the directory: $STATE_DIRECTORY
  configure_video > /dev/null && play "$drive" && start_can || return 1
  local t0; t0=$(now_us)
  systemctl start "$sd_unit" || { echo "systemctl start failed"; sd_props "$sd_unit"; sd_journal "$sd_unit" | tail -n 20; return 1; }
  echo "systemctl start returned after $(( ($(now_us) - t0) / 1000 )) ms: $(sd_props "$sd_unit")"
  echo "status: $(sd_prop StatusText)"
  local pid; pid=$(sd_prop MainPID)
  echo "main process $pid runs as $(stat -c %U /proc/"$pid"), groups: $(id -Gn vcalib)"
  [ "$(sd_prop ActiveState)/$(sd_prop SubState)" = active/running ] && [ "$(stat -c %U /proc/"$pid")" = vcalib ]
}

# 2. The daemon pings the watchdog; stopped (SIGSTOP), it is killed after WatchdogSec and
#    restarted (Restart=on-failure): NRestarts + 1, a new main process, active/running (READY) again.
check_sd_watchdog() {
  local pid0 n0 w0; pid0=$(sd_prop MainPID); n0=$(sd_prop NRestarts)
  # shellcheck disable=SC2034  # w0: read in the eval
  w0=$(sd_prop WatchdogTimestampMonotonic)
  echo "before: $(sd_props "$sd_unit")"
  wait_for 10 eval '[ "$(sd_prop WatchdogTimestampMonotonic)" != "$w0" ]' || { echo "no WATCHDOG=1 within 10 s"; return 1; }
  local t0=$SECONDS; kill -STOP "$pid0" || return 1
  wait_for 90 eval '[ "$(sd_prop NRestarts)" -gt "$n0" ] && [ "$(sd_prop SubState)" = running ]'
  local pid1; pid1=$(sd_prop MainPID)
  echo "after SIGSTOP of $pid0 at +0 s, at +$((SECONDS - t0)) s: $(sd_props "$sd_unit")"
  sd_journal "$sd_unit" | grep -E 'Watchdog timeout|Main process exited|Scheduled restart|Started' | tail -n 5
  [ "$(sd_prop NRestarts)" -gt "$n0" ] && [ "$pid1" != "$pid0" ] && [ "$pid1" != 0 ] &&
    [ "$(sd_prop SubState)" = running ] && ! kill -0 "$pid0" 2>/dev/null &&
    sd_journal "$sd_unit" | grep -q 'Watchdog timeout'
}

# 3. `systemctl stop` (SIGTERM): inactive with Result=success, and the state file written then, in
#    the StateDirectory, owned by vcalib (directory mode 0750, the file 0600 from UMask=0077).
check_sd_state() {
  local t0; t0=$(now_us)
  systemctl stop "$sd_unit" || return 1
  echo "stopped after $(( ($(now_us) - t0) / 1000 )) ms: $(sd_props "$sd_unit")"
  local f=$sd_state/hil.state.json m
  ls -ld "$sd_state" "$f" || return 1
  m=$(stat -c '%.6Y' "$f" | tr -d .)
  echo "state file written $(( (m - t0) / 1000 )) ms after the stop began"
  sd_journal "$sd_unit" | grep -F 'STATE_DIRECTORY' | tail -n 1
  [ "$(sd_prop ActiveState)" = inactive ] && [ "$(sd_prop Result)" = success ] && [ "$m" -ge "$t0" ] &&
    [ "$(stat -c '%U:%G %a' "$sd_state")" = "vcalib:vcalib 750" ] && [ "$(stat -c '%U:%G %a' "$f")" = "vcalib:vcalib 600" ]
}

# 4. A configuration error: vcalibd exits 78, the unit ends failed and is not restarted
#    (RestartPreventExitStatus=78), still after RestartSec.
check_sd_exit78() {
  sed 's|^intrinsics: .*|intrinsics: /etc/vcalib/no-such-intrinsics.yaml|' /etc/vcalib/hil.yaml > /etc/vcalib/bad.yaml
  if systemctl start "$sd_bad"; then echo "systemctl start $sd_bad succeeded"; return 1; fi
  echo "at once:       $(sd_props "$sd_bad")"
  sleep 7  # RestartSec=5s: a restart would have been scheduled and run by now
  echo "after 7 s:     $(sd_props "$sd_bad")"
  sd_journal "$sd_bad" | tail -n 4
  [ "$(sd_prop ActiveState "$sd_bad")" = failed ] && [ "$(sd_prop Result "$sd_bad")" = exit-code ] &&
    [ "$(sd_prop ExecMainStatus "$sd_bad")" = 78 ] && [ "$(sd_prop NRestarts "$sd_bad")" = 0 ] &&
    ! sd_journal "$sd_bad" | grep -q 'Scheduled restart'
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

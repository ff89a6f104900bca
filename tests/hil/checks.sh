# The vcalibd checks of the VM test, sourced by guest.sh after the environment is set up.
# Helpers and state: $work (share), $pass/$fail counters, check NAME CMD..., gpio_value OFFSET.
# Every wait is on a condition with a generous deadline (TCG on a loaded machine is slow);
# what the daemon published comes from lcm-logger's log, decoded into $tl by lcm_follow.py.
bin=$VCALIB_BIN
drive=$work/drive            # nominal mounting (looped until the step)
drive_step=$work/drive-step  # the same road with the mounting stepped (+1 deg pitch)
url='udpm://239.255.76.67:7667?ttl=0'
cap=$(cat "$work/video_cap" 2>/dev/null); out=$(cat "$work/video_out" 2>/dev/null)
notify=/run/vcalib-notify.sock
state_dir=/run/vcalib/hil
tl=$work/timeline.txt
pids=()

py() { python3 -c "$@"; }
now_us() { echo "${EPOCHREALTIME/./}"; }
# wait_for SECONDS CMD...: polls CMD every 2 s until it succeeds or the deadline passes
wait_for() { local t=$1; shift; local end=$((SECONDS + t)); while [ $SECONDS -lt $end ]; do "$@" && return 0; sleep 2; done; "$@"; }
# Timeline queries (lines "E|S|G t_us=... key=value ...", in the order written; see lcm_follow.py).
# tl_first / tl_last KIND SINCE_US [ERE]: the first / last line of KIND at or after SINCE_US matching ERE
tl_first() { awk -v k="$1" -v s="$2" -v re="${3:-.}" '$1==k && substr($2,6)+0>=s && $0~re {print; exit}' "$tl"; }
tl_last() { awk -v k="$1" -v s="$2" -v re="${3:-.}" '$1==k && substr($2,6)+0>=s && $0~re {l=$0} END {if (l!="") print l}' "$tl"; }
tl_has() { [ -n "$(tl_first "$@")" ]; }
# fld LINE KEY: the value of KEY in a timeline line
fld() { sed -n "s/.* $2=\([^ ]*\).*/\1/p" <<<"$1"; }
# tl_settled SINCE_US: "STATUS DRIFT GPIO_CAL GPIO_ALARM" for each GPIO sample taken at or after
# SINCE_US while the daemon's published state (status, drift level) was settled: no change within
# 0.3 s of the sample either way, and a message within the last second (the daemon sets both lines
# at every publish, and publishes at once on every change). Messages reach the timeline late, so
# a sample counts only once a message received 0.3 s after it is in (lcm-logger logs in order).
tl_settled() {
  awk '{print substr($2,6), $0}' "$tl" | sort -s -n -k1,1 | awk -v s="$1" -v m=300000 '
    function v(l, k,  i, n, a) { n = split(l, a, " "); for (i = 3; i <= n; i++) if (index(a[i], k "=") == 1) return substr(a[i], length(k) + 2); return "" }
    { t[NR] = $1 + 0; kind[NR] = $2; line[NR] = $0 }
    END {
      for (i = 1; i <= NR; i++) if (kind[i] == "E") {
        k = v(line[i], "status") " " v(line[i], "drift"); ne++; et[ne] = t[i]
        if (k != cur) { nc++; ct[nc] = t[i]; ck[nc] = k; cur = k }
      }
      for (i = 1; i <= NR; i++) if (kind[i] == "G") {
        T = t[i]; while (j < nc && ct[j + 1] <= T) j++; while (q < ne && et[q + 1] <= T) q++
        if (j == 0 || q == 0 || T < s || T - ct[j] < m || (j < nc && ct[j + 1] - T < m) || T - et[q] > 1000000 ||
            et[ne] - T < m) continue
        print ck[j], v(line[i], "gpio_cal"), v(line[i], "gpio_alarm")
      }
    }'
}
count_settled() { tl_settled "$1" | grep -c -E "$2"; }
truth_of() { sed -n '2p' "$1/truth.csv" | cut -d, -f2-4 | tr , ' '; }  # yaw pitch roll of a drive
truth_height() { sed -n '2p' "$1/truth.csv" | cut -d, -f5; }
rot_err_deg() {  # rot_err_deg yaw pitch roll yaw0 pitch0 roll0
  py '
import math,sys
y,p,r,y0,p0,r0=[float(x)*math.pi/180 for x in sys.argv[1:]]
def R(y,p,r):
    cy,sy,cp,sp,cr,sr=math.cos(y),math.sin(y),math.cos(p),math.sin(p),math.cos(r),math.sin(r)
    return [[cy*cp,cy*sp*sr-sy*cr,cy*sp*cr+sy*sr],[sy*cp,sy*sp*sr+cy*cr,sy*sp*cr-cy*sr],[-sp,cp*sr,cp*cr]]
A=R(y,p,r); B=R(y0,p0,r0)
t=sum(A[i][j]*B[i][j] for i in range(3) for j in range(3))
print("%.4f" % (math.degrees(math.acos(max(-1,min(1,(t-1)/2))))))' "$@"
}
le() { py "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)" "$1" "$2"; }

# The output node plays a drive file in a loop (the drive is straight at constant speed); vivid
# loops it back to the capture node. 30 Hz timings on both nodes: the drive's own rate.
configure_video() {
  local t=width=1280,height=720,interlaced=0,polarities=3,pixelclock=74250000,hfp=1760,hs=40,hbp=220,vfp=5,vs=5,vbp=20
  v4l2-ctl -d "$out" -o 1 >/dev/null && v4l2-ctl -d "$cap" -i 3 >/dev/null || return 1
  v4l2-ctl -d "$out" --set-dv-bt-timings "$t" >/dev/null && v4l2-ctl -d "$cap" --set-dv-bt-timings "$t" >/dev/null ||
    echo "30 Hz timings refused: vivid's default timings stay"
  v4l2-ctl -d "$out" --set-fmt-video-out=width=640,height=480,pixelformat=YUYV &&
  v4l2-ctl -d "$cap" --set-fmt-video=width=640,height=480,pixelformat=YUYV &&
  v4l2-ctl -d "$cap" -c loop_video=1,osd_text_mode=2 || return 1
  echo "capture: $(v4l2-ctl -d "$cap" --get-parm | grep -i 'frames per second')"
}
play() {  # play DRIVE_DIR: (re)starts the output stream, in real time (tests/hil/play_frames.cpp)
  [ -n "${video_pid:-}" ] && { kill "$video_pid" 2>/dev/null; wait "$video_pid" 2>/dev/null; }
  "$bin/vcalib-hil-play-frames" "$out" "$1/frames.raw" 30 >> "$work/video-out.log" 2>&1 &
  video_pid=$!
}
# Looping the constant-speed CAN log keeps vehicle data fresh and consistent.
start_can() { canplayer -l i -I "$drive/can.log" > /dev/null 2>&1 & can_pid=$!; }
start_daemon() {
  NOTIFY_SOCKET=$notify "$bin/vcalibd" --config "$work/hil.yaml" >> "$work/vcalibd.log" 2>&1 &
  daemon_pid=$!
}

# write_config [FILE [STATE]]: the daemon's configuration (default $work/hil.yaml); STATE: the
# entries of its state: mapping (default: the state directory $state_dir, saved every 5 s)
# shellcheck disable=SC2120  # checks_systemd.sh passes them
write_config() {
  cat > "${1:-$work/hil.yaml}" <<YAML
camera:
  name: hil
  source: "v4l2:$cap"
  width: 640
  height: 480
  fps: 30
  format: YUYV
intrinsics: $drive/intrinsics.yaml
mounting: {yaw_deg: 0.5, pitch_deg: 4.0, roll_deg: 0.5, height_m: 1.3}
vehicle:
  source: "can:vcan0"
  dbc: $drive/vehicle.dbc
$(grep -v '^#' "$drive/vehicle-mapping.yaml" | sed 's/^/  /')
gating: {min_speed_m_s: 5.0, max_yaw_rate_deg_s: 1.0, max_accel_m_s2: 1.0, max_vehicle_gap_ms: 500}
drift: {warning_deg: 0.4, alarm_deg: 0.7, hysteresis_deg: 0.1}
# Heights in the VM come within ~5% of the truth, and move by a few % with vivid's pace, so only
# a large height change counts as drift here: the drift check is about the rotation step. The
# drift window is the default, which decides at any measurement rate (2-25/s here, with the load).
estimator: {drift_height_threshold_frac: 0.5}
output: {lcm_url: "$url", publish_rate_hz: 4}
state: {${2:-directory: $state_dir, save_interval_s: 5}}
gpio:
  calibrated: {chip: vcalib-sim, line: calibrated}
  drift_alarm: {chip: vcalib-sim, line: drift_alarm}
log_level: info
YAML
}

# 1. READY through sd_notify, and messages on LCM that a real client (lcm-logger) recorded and
#    that decode with the generated types.
check_ready() {
  write_config && mkdir -p "$state_dir" || return 1
  "$bin/vcalibd" --config "$work/hil.yaml" --check-config || return 1
  python3 - "$notify" "$work/notify.log" <<'PY' &
import os,socket,sys
p,out=sys.argv[1],open(sys.argv[2],"a",buffering=1)
if os.path.exists(p): os.unlink(p)
s=socket.socket(socket.AF_UNIX,socket.SOCK_DGRAM); s.bind(p)
while True:
    for l in s.recv(4096).decode(errors="replace").split("\n"):
        if l: out.write(l+"\n")
PY
  pids+=($!)
  lcm-logger -q --lcm-url="$url" "$work/lcm.log" > "$work/lcm-logger.log" 2>&1 & pids+=($!)
  local gdir="/sys/devices/platform/$(cat "$work/gpio_dev")/$(cat "$work/gpio_chip")"
  python3 "$work/lcm_follow.py" "$work/lcm.log" "$work/lcmpy" "$tl" "$gdir" > "$work/lcm_follow.log" 2>&1 & pids+=($!)
  wait_for 30 test -S "$notify" || { echo "the sd_notify listener did not start"; return 1; }
  configure_video || return 1
  play "$drive"
  start_can
  local t0; t0=$(now_us)
  start_daemon
  wait_for 90 grep -q '^READY=1' "$work/notify.log" || { echo "no READY=1"; tail -20 "$work/vcalibd.log"; return 1; }
  echo "READY=1 after $(( ($(now_us) - t0) / 1000 )) ms; $(grep '^STATUS=' "$work/notify.log" | tail -n 1)"
  wait_for 60 tl_has S "$t0" || { echo "no status message decoded from lcm-logger's log"; cat "$work/lcm_follow.log"; return 1; }
  wait_for 30 tl_has E "$t0" || { echo "no extrinsics message decoded from lcm-logger's log"; return 1; }
  ! grep -q '^X ' "$tl" || { echo "undecodable messages:"; grep '^X ' "$tl" | head -3; return 1; }
  echo "decoded from lcm-logger's log: $(tl_first E "$t0")"
  echo "                               $(tl_first S "$t0")"
}

# 2. "calibrated" within 0.2 deg and 10% of the truth; the GPIO "calibrated" line high while
#    calibrated (and low before).
check_calibrated() {
  wait_for 360 tl_has E 0 ' status=calibrated ' || { echo "not calibrated in time: $(tl_last E 0)"; return 1; }
  local e1; e1=$(tl_first E 0 ' status=calibrated '); echo "first calibrated message: $e1"
  wait_for 60 eval '[ "$(count_settled 0 "^calibrated [a-z]+ 1 ")" -gt 0 ]'
  local high low_ok low_bad
  high=$(count_settled 0 "^calibrated [a-z]+ 1 "); low_ok=$(count_settled 0 "^(uncalibrated|calibrating) [a-z]+ 0 ")
  low_bad=$(count_settled 0 "^(uncalibrated|calibrating) [a-z]+ 1 ")
  echo "GPIO calibrated line: high in $high settled calibrated messages; before: low in $low_ok, high in $low_bad"
  local err; err=$(rot_err_deg "$(fld "$e1" yaw)" "$(fld "$e1" pitch)" "$(fld "$e1" roll)" $(truth_of "$drive"))
  echo "rotation error vs truth ($(truth_of "$drive")): $err deg"
  # The frames follow the wall clock like the CAN log (play_frames.cpp), so the height holds too.
  local h h0; h=$(fld "$e1" height); h0=$(truth_height "$drive")
  echo "height: $h m, truth $h0 m"
  [ "$h" != - ] && le "$(py "import sys; print(abs(float(sys.argv[1]) / float(sys.argv[2]) - 1))" "$h" "$h0")" 0.1 &&
  le "$err" 0.2 && [ "$high" -gt 0 ] && [ "$low_ok" -gt 0 ] && [ "$low_bad" -eq 0 ]
}

# 3. A mounting step in the frames (the output switches to the stepped drive) raises the drift
#    alarm line and "recalibrating"; then the daemon converges again.
check_drift_alarm() {
  local before_ok before_bad
  before_ok=$(count_settled 0 "^[a-z]+ ok [01] 0$"); before_bad=$(count_settled 0 "^[a-z]+ ok [01] 1$")
  echo "drift alarm line before the step: low in $before_ok, high in $before_bad settled messages"
  [ "$before_ok" -gt 0 ] && [ "$before_bad" -eq 0 ] || return 1
  local t0; t0=$(now_us)
  play "$drive_step"; echo "step: playing $(basename "$drive_step") (truth $(truth_of "$drive_step"))"
  wait_for 360 eval 'tl_has E $t0 " status=recalibrating " && [ "$(count_settled $t0 "^[a-z]+ alarm [01] 1$")" -gt 0 ]'
  local r a; r=$(tl_first E "$t0" ' status=recalibrating '); a=$(tl_first E "$t0" ' drift=alarm$')
  echo "first recalibrating: ${r:-none}"
  [ -n "$r" ] && echo "recalibrating $(( ($(fld "$r" t_us) - t0) / 1000 )) ms after the step (as received by lcm-logger)"
  echo "first drift alarm:   ${a:-none}"
  echo "drift alarm line high in $(count_settled "$t0" "^[a-z]+ alarm [01] 1$") settled alarm messages, low in $(count_settled "$t0" "^[a-z]+ alarm [01] 0$")"
  [ -n "$r" ] && [ "$(count_settled "$t0" "^[a-z]+ alarm [01] 1$")" -gt 0 ] && [ "$(count_settled "$t0" "^[a-z]+ alarm [01] 0$")" -eq 0 ] || return 1
  local low_bad; low_bad=$(count_settled "$t0" "^recalibrating [a-z]+ 1 ")
  echo "GPIO calibrated line high in $low_bad settled recalibrating messages"
  [ "$low_bad" -eq 0 ] || return 1
  # Back to calibrated before the next checks (the restart check needs a calibrated state).
  local tr; tr=$(fld "$r" t_us)
  wait_for 360 tl_has E "$tr" ' status=calibrated ' || { echo "not calibrated again: $(tl_last E "$tr")"; return 1; }
  local c; c=$(tl_first E "$tr" ' status=calibrated ')
  echo "calibrated again: $c"
  echo "rotation error vs the stepped truth: $(rot_err_deg "$(fld "$c" yaw)" "$(fld "$c" pitch)" "$(fld "$c" roll)" $(truth_of "$drive_step")) deg"
}

# 4. Frames stop (vivid drops every buffer) -> reported; they return -> capture resumes by itself.
#    vcan0 removed -> reported; re-added -> CAN resumes by itself.
check_camera_stall() {
  local t0; t0=$(now_us)
  v4l2-ctl -d "$cap" -c percentage_of_dropped_buffers=100 || return 1
  wait_for 60 tl_has S "$t0" ' camera_state=(stalled|disconnected|error)'
  local s; s=$(tl_first S "$t0" ' camera_state=(stalled|disconnected|error)')
  v4l2-ctl -d "$cap" -c percentage_of_dropped_buffers=0 || return 1
  [ -n "$s" ] || { echo "stall not reported: $(tl_last S "$t0")"; return 1; }
  echo "frames stopped after $(( ($(fld "$s" t_us) - t0) / 1000 )) ms: $s"
  local t1; t1=$(now_us); sleep 1
  local f0; f0=$(fld "$(tl_last S 0)" frames)
  wait_for 60 tl_has S "$t1" " camera_state=streaming " || { echo "capture did not resume: $(tl_last S "$t1")"; return 1; }
  wait_for 60 eval '[ "$(fld "$(tl_last S "$t1")" frames)" -gt "$f0" ]' || { echo "no frames after resuming"; return 1; }
  echo "capture resumed: $(tl_last S "$t1")"
}

check_can_reconnect() {
  local t0; t0=$(now_us)
  kill "$can_pid" 2>/dev/null; wait "$can_pid" 2>/dev/null
  ip link del dev vcan0 || return 1
  wait_for 60 tl_has S "$t0" ' vehicle_state=(stale|down)'
  local s; s=$(tl_first S "$t0" ' vehicle_state=(stale|down)')
  [ -n "$s" ] || { echo "vcan0 removal not reported: $(tl_last S "$t0")"; ip link add dev vcan0 type vcan; ip link set up vcan0; start_can; return 1; }
  echo "vcan0 removed: $s"
  local c0; c0=$(fld "$(tl_last S 0)" can_frames)
  local t1; t1=$(now_us)
  ip link add dev vcan0 type vcan && ip link set up vcan0 && start_can
  wait_for 60 eval 'tl_has S "$t1" " vehicle_state=ok " && [ "$(fld "$(tl_last S "$t1")" can_frames)" -gt "$c0" ]' ||
    { echo "CAN did not resume: $(tl_last S "$t1")"; return 1; }
  echo "CAN resumed: $(tl_last S "$t1" ' vehicle_state=ok ')"
}

# 5. SIGTERM: exit within one second, state file written; restarted, "calibrated" at once.
check_sigterm_restore() {
  # The restored state must be a calibrated one: wait until the daemon is calibrated.
  wait_for 300 eval '[ "$(fld "$(tl_last E 0)" status)" = calibrated ]' || { echo "not calibrated: $(tl_last E 0)"; return 1; }
  local last; last=$(tl_last E 0); echo "before SIGTERM: $last"
  local t0 t1 rc
  t0=$(now_us); kill -TERM "$daemon_pid"; wait "$daemon_pid"; rc=$?; t1=$(now_us)
  local ms=$(( (t1 - t0) / 1000 )); echo "SIGTERM -> exit $rc in $ms ms"
  local stop; stop=$(grep -E 'processing still busy|stopped in' "$work/vcalibd.log" | tail -n 1)
  echo "vcalibd: $stop"
  # The daemon's own stop (signal taken -> state saved, published, closed) within its 1 s budget;
  # the whole kill -> exit within 2 s, which adds the signal's wait for the main loop and the
  # kernel's teardown of the process (1.7 s once under this emulated CPU with a 403 ms stop).
  local stop_ms; stop_ms=$(echo "$stop" | sed -n 's/.*\(stopped in \|without waiting (\)\([0-9]*\) ms.*/\2/p')
  local f="$state_dir/hil.state.json" m
  m=$(stat -c '%.6Y' "$f" 2>/dev/null | tr -d .); echo "state file $f written $(( (${m:-0} - t0) / 1000 )) ms after the signal"
  local exit_ok=0  # the restart below runs either way, so that the next check has a daemon
  [ "$rc" -eq 0 ] && [ -n "$stop_ms" ] && [ "$stop_ms" -le 1000 ] && [ "$ms" -le 2000 ] &&
    [ -n "$m" ] && [ "$m" -ge "$t0" ] || exit_ok=1
  local t2; t2=$(now_us)
  start_daemon
  wait_for 60 tl_has E "$t2" || { echo "no message after the restart"; tail -5 "$work/vcalibd.log"; return 1; }
  local e; e=$(tl_first E "$t2"); echo "restarted, first message after $(( ($(fld "$e" t_us) - t2) / 1000 )) ms: $e"
  echo "rotation change across the restart: $(rot_err_deg "$(fld "$e" yaw)" "$(fld "$e" pitch)" "$(fld "$e" roll)" "$(fld "$last" yaw)" "$(fld "$last" pitch)" "$(fld "$last" roll)") deg"
  [ "$(fld "$e" status)" = calibrated ] && [ "$exit_ok" -eq 0 ]
}

# 6. A CAN flood of an unrelated id at full rate: frames still processed, CPU bounded.
check_can_flood() {
  local p0; p0=$(fld "$(tl_last E 0)" pairs)
  local n0; n0=$(cat /sys/class/net/vcan0/statistics/tx_packets)
  cangen vcan0 -g 0 -I 7FF -L 8 -D i > /dev/null 2>&1 & local flood=$!
  local t0; t0=$(now_us); local s0=$SECONDS
  sleep 15  # the measurement window (CPU and rates over at least 15 s of flood)
  wait_for 120 eval '[ "$(fld "$(tl_last E "$t0")" pairs)" -gt "$p0" ]'
  local t1; t1=$(now_us); local dt=$((SECONDS - s0))
  kill "$flood" 2>/dev/null; wait "$flood" 2>/dev/null
  local n1; n1=$(cat /sys/class/net/vcan0/statistics/tx_packets)
  local p1; p1=$(fld "$(tl_last E "$t0")" pairs)
  local cpu; cpu=$(awk -v a="$t0" -v b="$t1" '$1=="S" { t=substr($2,6)+0; if (t>=a+2e6 && t<=b) for (i=2;i<=NF;i++) if ($i ~ /^cpu=/) print substr($i,5) }' "$tl" | sort -n | awk '{v[NR]=$1} END {if (NR) print v[int((NR+1)/2)], v[NR]; else print "none none"}')
  echo "flood: $(( (n1 - n0) / (dt > 0 ? dt : 1) )) frames/s for $dt s; frame pairs used $p0 -> ${p1:-none}; daemon CPU median/max ${cpu/ //} % of one core"
  [ -n "$p1" ] && [ "$p1" -gt "$p0" ] && [ "$((n1 - n0))" -gt 0 ] && le "${cpu%% *}" 190 2>/dev/null
}

# Checks in order; each builds on the state the ones before it leave (guest.sh, run_checks).
daemon_checks=(vcalibd_ready_lcm:check_ready calibrated_gpio:check_calibrated
  drift_alarm_recalibrating:check_drift_alarm camera_stall_recovery:check_camera_stall
  can_interface_recovery:check_can_reconnect sigterm_state_restore:check_sigterm_restore
  can_flood:check_can_flood)
daemon_alive() { [ -n "${daemon_pid:-}" ] && kill -0 "$daemon_pid" 2>/dev/null || { echo "vcalibd is not running"; return 1; }; }
run_checks daemon_alive "${daemon_checks[@]}"
kill "${pids[@]}" "${video_pid:-}" "${can_pid:-}" "${daemon_pid:-}" 2>/dev/null

# The vcalibd checks of the VM test, sourced by guest.sh after the environment is set up.
# Helpers and state: $work (share), $pass/$fail counters, check NAME CMD..., gpio_value OFFSET.
bin=$VCALIB_BIN
drive=$work/drive
url='udpm://239.255.76.67:7667?ttl=0'
cap=$(cat "$work/video_cap" 2>/dev/null); out=$(cat "$work/video_out" 2>/dev/null)
notify=/run/vcalib-notify.sock
state_dir=/run/vcalib/hil
pids=()

py() { python3 -c "$@"; }
# snapshot: one `vcalib monitor --once --json`; prints "KEY=VALUE" lines for the shell.
snapshot() {
  "$bin/vcalib" monitor --url "$url" --once --json --timeout 3 > "$work/snap.jsonl" 2>/dev/null
  py '
import json,sys
ext=st=None
for l in open(sys.argv[1]):
    try: j=json.loads(l)
    except Exception: continue
    if j.get("type")=="vcalib.extrinsics_t": ext=j["msg"]
    if j.get("type")=="vcalib.status_t": st=j["msg"]
if ext:
    print("status=%s yaw=%s pitch=%s roll=%s pairs=%s drift=%s" % (ext["status_name"], ext["yaw_deg"], ext["pitch_deg"], ext["roll_deg"], ext["frame_pairs_used"], ext["drift_level_name"]))
if st:
    print("camera_state=%s vehicle_state=%s cpu=%s frames=%s" % (st["camera_state"], st["vehicle_state"], st["cpu_time_pct"], st["frames_received"]))
' "$work/snap.jsonl"
}
snap_field() { snapshot | tr ' ' '\n' | sed -n "s/^$1=//p" | head -n 1; }
# wait_for SECONDS CMD...: polls CMD every 2 s
wait_for() { local t=$1; shift; local end=$((SECONDS + t)); while [ $SECONDS -lt $end ]; do "$@" && return 0; sleep 2; done; "$@"; }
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

start_video() {
  v4l2-ctl -d "$out" -o 1 >/dev/null && v4l2-ctl -d "$cap" -i 3 >/dev/null &&
  v4l2-ctl -d "$out" --set-fmt-video-out=width=640,height=480,pixelformat=YUYV &&
  v4l2-ctl -d "$cap" --set-fmt-video=width=640,height=480,pixelformat=YUYV &&
  v4l2-ctl -d "$cap" -c loop_video=1,osd_text_mode=2 || return 1
  v4l2-ctl -d "$out" --stream-out-mmap --stream-from="$drive/frames.raw" > /dev/null 2>&1 &
  video_pid=$!
}
# The drive is straight at constant speed, so looping its CAN log keeps vehicle data fresh and
# consistent while TCG plays the frames slower than real time.
start_can() { canplayer -l i -I "$drive/can.log" > /dev/null 2>&1 & can_pid=$!; }
start_daemon() {
  NOTIFY_SOCKET=$notify "$bin/vcalibd" --config "$work/hil.yaml" > "$work/vcalibd.log" 2>&1 &
  daemon_pid=$!
}

write_config() {
  cat > "$work/hil.yaml" <<YAML
camera:
  name: hil
  source: "v4l2:$cap"
  width: 640
  height: 480
  fps: 60
  format: YUYV
intrinsics: $drive/intrinsics.yaml
mounting: {yaw_deg: 0.5, pitch_deg: 4.0, roll_deg: 0.5, height_m: 1.3}
vehicle:
  source: "can:vcan0"
  dbc: $drive/vehicle.dbc
$(grep -v '^#' "$drive/vehicle-mapping.yaml" | sed 's/^/  /')
gating: {min_speed_m_s: 5.0, max_yaw_rate_deg_s: 1.0, max_accel_m_s2: 1.0, max_vehicle_gap_ms: 500}
drift: {warning_deg: 0.4, alarm_deg: 0.7, hysteresis_deg: 0.1}
output: {lcm_url: "$url", publish_rate_hz: 4}
state: {directory: $state_dir, save_interval_s: 5}
gpio:
  calibrated: {chip: vcalib-sim, line: calibrated}
  drift_alarm: {chip: vcalib-sim, line: drift_alarm}
log_level: info
YAML
}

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
  lcm-logger --lcm-url="$url" "$work/lcm.log" > /dev/null 2>&1 & pids+=($!)
  sleep 1
  start_video || return 1
  start_can
  start_daemon
  wait_for 60 grep -q '^READY=1' "$work/notify.log" || { echo "no READY=1"; tail -20 "$work/vcalibd.log"; return 1; }
  echo "READY after start; STATUS: $(grep '^STATUS=' "$work/notify.log" | tail -n 1)"
  wait_for 20 test -s "$work/lcm.log" || { echo "lcm-logger recorded nothing"; return 1; }
  snapshot
  [ -n "$(snap_field status)" ]
}

check_calibrated() {
  local end=$((SECONDS + 150)) s
  while [ $SECONDS -lt $end ]; do
    s=$(snapshot); echo "$s" | head -n 1
    grep -q "status=calibrated" <<<"$s" && break
    sleep 5
  done
  grep -q "status=calibrated" <<<"$s" || { tail -5 "$work/vcalibd.log"; return 1; }
  local y p r
  y=$(sed -n 's/.*yaw=\([^ ]*\).*/\1/p' <<<"$s" | head -n 1)
  p=$(sed -n 's/.*pitch=\([^ ]*\).*/\1/p' <<<"$s" | head -n 1)
  r=$(sed -n 's/.*roll=\([^ ]*\).*/\1/p' <<<"$s" | head -n 1)
  local e; e=$(rot_err_deg "$y" "$p" "$r" 0 5 0)
  echo "rotation error vs truth: $e deg (yaw $y pitch $p roll $r; truth 0 5 0)"
  local g; g=$(gpio_value 0); echo "GPIO calibrated line: $g"
  py "import sys; sys.exit(0 if $e <= 0.2 else 1)" && [ "$g" = 1 ]
}

check_drift_alarm() {
  local end=$((SECONDS + 90)) s
  while [ $SECONDS -lt $end ]; do
    s=$(snapshot); echo "$s" | head -n 1
    grep -q "status=recalibrating" <<<"$s" && [ "$(gpio_value 1)" = 1 ] && { echo "drift alarm line high"; return 0; }
    sleep 4
  done
  return 1
}

check_camera_stall() {
  # vivid drops every buffer: no frame reaches vcalibd, as with a stalled camera.
  v4l2-ctl -d "$cap" -c percentage_of_dropped_buffers=100 || return 1
  sleep 4
  local st; st=$(snap_field camera_state); echo "frames stopped: camera_state=$st"
  v4l2-ctl -d "$cap" -c percentage_of_dropped_buffers=0 || return 1
  [ -n "$st" ] && [ "$st" != streaming ] || return 1
  wait_for 30 sh -c "\"$bin/vcalib\" monitor --url '$url' --once --json --timeout 3 2>/dev/null | grep -q '\"camera_state\":\"streaming\"'" || return 1
  echo "capture resumed: camera_state=streaming"
}

check_can_reconnect() {
  kill "$can_pid" 2>/dev/null
  ip link del dev vcan0 && sleep 4
  local st; st=$(snap_field vehicle_state); echo "vcan0 removed: vehicle_state=$st"
  [ "$st" != ok ] || return 1
  ip link add dev vcan0 type vcan && ip link set up vcan0 && start_can
  wait_for 30 sh -c "\"$bin/vcalib\" monitor --url '$url' --once --json --timeout 3 2>/dev/null | grep -q '\"vehicle_state\":\"ok\"'" || return 1
  echo "CAN resumed: vehicle_state=ok"
}

check_sigterm_restore() {
  local t0 t1
  t0=$(date +%s%N); kill -TERM "$daemon_pid"; wait "$daemon_pid"; local rc=$?; t1=$(date +%s%N)
  local ms=$(( (t1 - t0) / 1000000 )); echo "SIGTERM -> exit $rc in $ms ms"
  ls -la "$state_dir"
  [ "$rc" -eq 0 ] && [ "$ms" -le 1000 ] && ls "$state_dir"/* > /dev/null 2>&1 || return 1
  start_daemon
  wait_for 10 sh -c "\"$bin/vcalib\" monitor --url '$url' --once --json --timeout 2 2>/dev/null | grep -q 'extrinsics_t'" || return 1
  local s; s=$(snap_field status); echo "restarted: first status $s"
  [ "$s" = calibrated ] || [ "$s" = recalibrating ]
}

check_can_flood() {
  local before; before=$(snap_field pairs)
  cangen vcan0 -g 0 -I 7FF -L 8 -D i > /dev/null 2>&1 & local flood=$!
  sleep 15
  local s; s=$(snapshot); kill "$flood" 2>/dev/null
  echo "$s"
  local after cpu; after=$(sed -n 's/.*pairs=\([0-9]*\).*/\1/p' <<<"$s" | head -n 1); cpu=$(sed -n 's/.*cpu=\([0-9.]*\).*/\1/p' <<<"$s" | head -n 1)
  echo "frame pairs used: $before -> $after during a 15 s flood; daemon CPU ${cpu}% of one core"
  [ -n "$after" ] && [ "$after" -gt "${before:-0}" ] && py "import sys; sys.exit(0 if ${cpu:-999} < 190 else 1)"
}

check vcalibd_ready_lcm check_ready
[ -n "${daemon_pid:-}" ] && kill -0 "$daemon_pid" 2>/dev/null || { echo "vcalibd is not running: skipping the checks that need it"; fail=$((fail + 6)); return 0 2>/dev/null; }
check calibrated_gpio check_calibrated
check drift_alarm_recalibrating check_drift_alarm
check camera_stall_recovery check_camera_stall
check can_interface_recovery check_can_reconnect
check sigterm_state_restore check_sigterm_restore
check can_flood check_can_flood
kill "${pids[@]}" "$video_pid" "$can_pid" "$daemon_pid" 2>/dev/null
cp "$work/vcalibd.log" "$work/vcalibd-final.log" 2>/dev/null || true

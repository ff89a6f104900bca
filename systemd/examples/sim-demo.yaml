# Demo of vcalibd's runtime on a simulated front camera and CAN bus: `vcalib simulate --config
# systemd/examples/sim-demo.yaml` (scripts/demo.sh, from the repo root; vcalibd has no simulator).
# The nominal mounting below is deliberately off the simulator's truth (yaw 0, pitch 5, roll 0,
# height 1.4 m) so that the demo shows the estimate converging to the truth.
camera:
  name: demo
  source: "sim:front"
  width: 640
  height: 480
  fps: 30
  sim:
    duration_s: 30
    seed: 1
    realtime: false     # as fast as possible; true paces the simulator at 30 fps
mounting:
  yaw_deg: 1.0
  pitch_deg: 3.5
  roll_deg: -0.5
  height_m: 1.3
vehicle:
  source: "sim:"        # simulated CAN bus: samples -> DBC encode -> DBC decode
gating:
  min_speed_m_s: 5.0
  max_yaw_rate_deg_s: 0.6
  max_accel_m_s2: 0.5
  max_lateral_accel_m_s2: 0.4  # speed x yaw rate: the body rolls ~0.3-0.6 deg per m/s^2
  max_vehicle_gap_ms: 200
output:
  lcm_url: "memq://"    # in-process; use udpm://239.255.76.67:7667?ttl=0 to reach vcalib monitor
  publish_rate_hz: 4
drift:
  warning_deg: 1.0
  alarm_deg: 2.0
log_level: info

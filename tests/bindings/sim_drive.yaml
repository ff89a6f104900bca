# The bindings tests' drive: 5 s of the simulated front camera (320x240) and CAN bus, published at 4 Hz.
camera:
  name: bind
  source: "sim:front"
  width: 320
  height: 240
  fps: 30
  sim: {duration_s: 5, realtime: false}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: "sim:"}
gating: {max_yaw_rate_deg_s: 0.6}
output: {lcm_url: "memq://", publish_rate_hz: 4}
log_level: warning

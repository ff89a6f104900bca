# vcalibd@left: left side (mirror) camera looking down at the road, yaw 90, pitch 30.
camera:
  name: left
  source: "v4l2:/dev/video1"
  width: 1280
  height: 720
  fps: 30
  format: GREY
intrinsics: /etc/vcalib/left-intrinsics.yaml
mounting:
  yaw_deg: 90.0            # looks left
  pitch_deg: 30.0          # 30 degrees down
  roll_deg: 0.0
  height_m: 1.00
vehicle:
  source: "can:can0"
  dbc: /etc/vcalib/toyota_2017.dbc
  speed_signals: SPEED.SPEED
  speed_unit: km/h
  yaw_rate_signal: KINEMATICS.YAW_RATE
  yaw_rate_unit: deg/s
  yaw_rate_sign: 1
gating:
  min_speed_m_s: 5.0
  max_yaw_rate_deg_s: 3.0      # gentle curves too: the estimator removes each pair's rotation
  max_accel_m_s2: 1.0
  max_lateral_accel_m_s2: 0.4  # speed x yaw rate: the body rolls ~0.3-0.6 deg per m/s^2
drift:
  warning_deg: 1.0
  alarm_deg: 2.0
output:
  lcm_url: "udpm://239.255.76.67:7667?ttl=0"
state:
  directory: /var/lib/vcalib/left    # = StateDirectory of vcalibd@left (the only writable place)
gpio:
  drift_alarm: {chip: gpiochip0, line: 22}
log_level: info

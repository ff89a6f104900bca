# vcalibd@front: forward-looking windscreen camera on a car with a Toyota-style CAN bus.
camera:
  name: front
  source: "v4l2:/dev/video0"
  width: 1280
  height: 720
  fps: 30
  format: YUYV
intrinsics: /etc/vcalib/front-intrinsics.yaml   # OpenCV FileStorage or ROS camera_info
mounting:                  # nominal mounting: initial guess and drift reference
  yaw_deg: 0.0
  pitch_deg: 5.0           # looks 5 degrees down
  roll_deg: 0.0
  height_m: 1.40
  roll_gradient_deg_per_m_s2: 0.0  # body roll per m/s^2 of lateral acceleration, if known (0: off)
vehicle:
  source: "can:can0"
  dbc: /etc/vcalib/toyota_2017.dbc
  speed_signals: [WHEEL_SPEEDS.WHEEL_SPEED_FL, WHEEL_SPEEDS.WHEEL_SPEED_FR,
                  WHEEL_SPEEDS.WHEEL_SPEED_RL, WHEEL_SPEEDS.WHEEL_SPEED_RR]
  speed_unit: km/h
  yaw_rate_signal: KINEMATICS.YAW_RATE
  yaw_rate_unit: deg/s
  yaw_rate_sign: 1
  stale_timeout_ms: 200
gating:
  min_speed_m_s: 8.0
  max_yaw_rate_deg_s: 3.0      # gentle curves too: the estimator removes each pair's rotation
  max_accel_m_s2: 1.0
  max_lateral_accel_m_s2: 0.4  # speed x yaw rate: the body rolls ~0.3-0.6 deg per m/s^2
  max_vehicle_gap_ms: 200
estimator:
  method: vcalib
  min_measurements: 60
  max_spread_deg: 1.0
drift:
  warning_deg: 1.0
  alarm_deg: 2.0
  hysteresis_deg: 0.2
output:
  lcm_url: "udpm://239.255.76.67:7667?ttl=0"   # needs: ip route add 239.0.0.0/8 dev <iface>
  publish_rate_hz: 4
state:
  directory: /var/lib/vcalib/front   # = StateDirectory of vcalibd@front (the only writable place)
  save_interval_s: 30
gpio:
  calibrated: {chip: gpiochip0, line: CAM_FRONT_OK}
  drift_alarm: {chip: gpiochip0, line: CAM_FRONT_ALARM}
log_level: info

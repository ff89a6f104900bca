// Tests of the configuration loader: defaults, every section, and errors naming the key.
#include "daemon/config.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

const char kMinimal[] = R"(
camera: {name: front, source: "sim:front"}
mounting: {yaw_deg: 0.5, pitch_deg: 4.0, roll_deg: 0.0, height_m: 1.4}
)";

std::string errorOf(const std::string& yaml) {
  DaemonConfig c;
  std::string why;
  EXPECT_FALSE(parseConfig(yaml, "t.yaml", "/base", &c, &why)) << yaml;
  return why;
}

DaemonConfig parse(const std::string& yaml) {
  DaemonConfig c;
  std::string why;
  EXPECT_TRUE(parseConfig(yaml, "t.yaml", "/base", &c, &why)) << why;
  return c;
}

TEST(Config, MinimalSimConfigGetsDefaults) {
  const DaemonConfig c = parse(kMinimal);
  EXPECT_EQ(c.camera.name, "front");
  EXPECT_EQ(c.camera.source, CameraConfig::Source::kSim);
  EXPECT_EQ(c.camera.sim_scenario, "front");
  EXPECT_DOUBLE_EQ(c.nominal.angles.pitch_deg, 4.0);
  EXPECT_DOUBLE_EQ(c.nominal.height_m, 1.4);
  EXPECT_EQ(c.vehicle.source, VehicleConfig::Source::kSim);
  EXPECT_EQ(c.vehicle.signals.speed_signals.size(), 4u);  // the simulated car's mapping
  EXPECT_EQ(c.output.channels.extrinsics, "VCALIB_EXTRINSICS_FRONT");
  EXPECT_EQ(c.output.channels.status, "VCALIB_STATUS_FRONT");
  EXPECT_EQ(c.output.channels.extrinsics_v2, "VCALIB_EXTRINSICS2_FRONT");
  EXPECT_EQ(c.output.channels.extrinsics_v3, "VCALIB_EXTRINSICS3_FRONT");
  EXPECT_DOUBLE_EQ(c.output.publish_rate_hz, 4.0);
  EXPECT_TRUE(c.state.directory.empty());
  EXPECT_FALSE(c.drift_reference.has_value());
  EXPECT_EQ(c.method, "vcalib");
  EXPECT_TRUE(c.gating.require_vehicle);
  // pair_rotation_source: vehicle (docs/configuration.md).
  EXPECT_FALSE(c.estimator.measurer.motion.refine_rotation);
}

// GIVEN no vehicle time offset and no wait configured, then both set
// WHEN parsed
// THEN the defaults are 0 ms and 150 ms, and the values are taken (ms to ns, either sign)
TEST(Config, VehicleTimeOffsetAndWait) {
  DaemonConfig c = parse(kMinimal);
  EXPECT_EQ(c.vehicle.time_offset_ns, 0);
  EXPECT_EQ(c.gating.max_vehicle_wait_ns, 150'000'000);
  c = parse(std::string(kMinimal) +
            "vehicle: {time_offset_ms: -12.5}\ngating: {max_vehicle_wait_ms: 0}\n");
  EXPECT_EQ(c.vehicle.time_offset_ns, -12'500'000);
  EXPECT_EQ(c.gating.max_vehicle_wait_ns, 0);
  c = parse(std::string(kMinimal) + "vehicle: {time_offset_ms: 1000}\n");
  EXPECT_EQ(c.vehicle.time_offset_ns, 1'000'000'000);
  EXPECT_FALSE(c.vehicle.apply_estimated_time_offset);
  EXPECT_EQ(c.vehicle.apply_time_offset_max_std_ms, 10.0);
  c = parse(std::string(kMinimal) +
            "vehicle: {apply_estimated_time_offset: true, apply_time_offset_max_std_ms: 4}\n");
  EXPECT_TRUE(c.vehicle.apply_estimated_time_offset);
  EXPECT_EQ(c.vehicle.apply_time_offset_max_std_ms, 4.0);
}

// The drift window of the estimator: defaults, and set for a slow processor (fewer measurements/s).
TEST(Config, EstimatorDriftWindow) {
  const DaemonConfig d = parse(kMinimal);
  EXPECT_DOUBLE_EQ(d.estimator.drift_window_s, CalibratorOptions{}.drift_window_s);
  EXPECT_EQ(d.estimator.drift_min_samples, CalibratorOptions{}.drift_min_samples);
  EXPECT_DOUBLE_EQ(d.estimator.drift_height_threshold_frac,
                   CalibratorOptions{}.drift_height_threshold_frac);
  const DaemonConfig c = parse(std::string(kMinimal) +
                               "estimator: {drift_window_s: 10, drift_min_samples: 12, "
                               "drift_height_threshold_frac: 0.5}\n");
  EXPECT_DOUBLE_EQ(c.estimator.drift_window_s, 10.0);
  EXPECT_EQ(c.estimator.drift_min_samples, 12);
  EXPECT_DOUBLE_EQ(c.estimator.drift_height_threshold_frac, 0.5);
  std::string why;
  EXPECT_TRUE(c.estimator.isValid(&why)) << why;
}

TEST(Config, FullV4l2CanConfig) {
  const DaemonConfig c = parse(R"(
camera:
  name: front-left
  source: v4l2:/dev/video2
  width: 1280
  height: 720
  fps: 30
  format: YUYV
intrinsics: cam/front.yaml
mounting: {R_e: [0, -1, 0, 0, 0, -1, 1, 0, 0], height_m: 1.3, roll_gradient_deg_per_m_s2: 0.45,
           roll_gradient_std_deg_per_m_s2: 0.1}
vehicle:
  source: can:can1
  dbc: /etc/vcalib/car.dbc
  speed_signals: SPEED.SPEED
  speed_unit: km/h
  yaw_rate_signal: KINEMATICS.YAW_RATE
  yaw_rate_unit: deg/s
  yaw_rate_sign: -1
gating: {min_speed_m_s: 8, max_yaw_rate_deg_s: 1.0, max_accel_m_s2: 0.3, max_lateral_accel_m_s2: 0.6,
         max_vehicle_gap_ms: 150}
estimator: {method: opencv-baseline, min_measurements: 100, pair_tilt_rate_sigma_deg_s: 0.5,
            pair_rotation_source: images}
drift: {warning_deg: 0.8, alarm_deg: 1.5, hysteresis_deg: 0.1, reference: {yaw_deg: 0, pitch_deg: 1, roll_deg: 0}}
output: {lcm_url: "memq://", publish_rate_hz: 10, status_channel: MY_STATUS}
state: {directory: /var/lib/vcalib, save_interval_s: 60}
gpio:
  calibrated: {chip: gpiochip0, line: 17}
  drift_alarm: {chip: gpiochip0, line: CAM_ALARM, active_low: true}
log_level: debug
)");
  EXPECT_EQ(c.camera.source, CameraConfig::Source::kV4l2);
  EXPECT_EQ(c.camera.device, "/dev/video2");
  EXPECT_EQ(c.camera.width, 1280);
  EXPECT_EQ(c.camera.format, "YUYV");
  EXPECT_EQ(c.intrinsics_path, "/base/cam/front.yaml");
  EXPECT_NEAR(c.nominal.angles.pitch_deg, 0.0, 1e-9);
  EXPECT_EQ(c.vehicle.source, VehicleConfig::Source::kCan);
  EXPECT_EQ(c.vehicle.interface, "can1");
  ASSERT_EQ(c.vehicle.signals.speed_signals.size(), 1u);
  EXPECT_EQ(c.vehicle.signals.yaw_rate_sign, -1);
  EXPECT_NEAR(c.gating.max_yaw_rate_rad_s, M_PI / 180.0, 1e-12);
  EXPECT_EQ(c.gating.max_vehicle_gap_ns, 150'000'000);
  EXPECT_EQ(c.gating.max_lateral_accel_m_s2, 0.6);
  EXPECT_EQ(c.estimator.roll_gradient_deg_per_m_s2, 0.45);
  EXPECT_EQ(c.estimator.roll_gradient_std_deg_per_m_s2, 0.1);
  EXPECT_EQ(c.method, "opencv-baseline");
  EXPECT_EQ(c.estimator.min_measurements, 100);
  EXPECT_NEAR(c.estimator.measurer.motion.prior_tilt_rate_sigma_rad_s, 0.5 * M_PI / 180.0, 1e-12);
  EXPECT_TRUE(c.estimator.measurer.motion.refine_rotation);
  ASSERT_TRUE(c.drift_reference.has_value());
  EXPECT_NEAR(rotationAngleDeg(*c.drift_reference, rotationFromMounting({0, 1, 0})), 0.0, 1e-9);
  EXPECT_EQ(c.output.channels.status, "MY_STATUS");
  EXPECT_EQ(c.output.channels.extrinsics, "VCALIB_EXTRINSICS_FRONT_LEFT");
  EXPECT_EQ(c.gpio.calibrated.line_offset, 17);
  EXPECT_EQ(c.gpio.drift_alarm.line_name, "CAM_ALARM");
  EXPECT_TRUE(c.gpio.drift_alarm.active_low);
  EXPECT_EQ(c.log_level, LogLevel::kDebug);
}

TEST(Config, UnknownSchemeNamesKeyAndPlace) {
  const std::string why = errorOf(R"(camera: {name: front, source: "usb:0"}
mounting: {height_m: 1.4})");
  EXPECT_NE(why.find("t.yaml:1:"), std::string::npos) << why;
  EXPECT_NE(why.find("camera.source: unknown scheme \"usb:\""), std::string::npos) << why;
}

TEST(Config, UnknownKeysAreErrors) {
  EXPECT_NE(errorOf(std::string(kMinimal) + "colour: blue\n").find("colour: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf(R"(camera: {name: front, source: "sim:", fsp: 30}
mounting: {height_m: 1.4})")
                .find("camera.fsp: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kMinimal) + "gating: {min_speed: 3}\n")
                .find("gating.min_speed: unknown key"),
            std::string::npos);
}

struct BadCase {
  const char* yaml_suffix;  // appended to kMinimal (later keys override: use other sections)
  const char* expected;     // substring of the error
};

// GIVEN a narrow-angle camera's estimator keys, one limit alone, and the word "derived"
// WHEN parsed THEN the tracker and the given road region limits reach the estimator's options
//   each on its own; the defaults stay KLT and a derived road region (no limit given).
TEST(Config, EstimatorTrackerAndRoadRegion) {
  const DaemonConfig d = parse(kMinimal);
  EXPECT_EQ(d.estimator.measurer.tracker.method, TrackerOptions::Method::kKlt);
  const RectifyOptions& dr = d.estimator.measurer.rectify;
  EXPECT_FALSE(dr.roi_min_range_m || dr.roi_max_range_m || dr.roi_max_lateral_m);
  const DaemonConfig c = parse(std::string(kMinimal) +
                               "estimator: {tracker: block_matching, road_roi_min_m: 5, "
                               "road_roi_max_m: 20, road_roi_lateral_m: 3}\n");
  EXPECT_EQ(c.estimator.measurer.tracker.method, TrackerOptions::Method::kBlockMatching);
  EXPECT_EQ(c.estimator.measurer.rectify.roi_min_range_m, 5.0);
  EXPECT_EQ(c.estimator.measurer.rectify.roi_max_range_m, 20.0);
  EXPECT_EQ(c.estimator.measurer.rectify.roi_max_lateral_m, 3.0);
  const RectifyOptions one =
      parse(std::string(kMinimal) + "estimator: {road_roi_max_m: 12, road_roi_min_m: derived}\n")
          .estimator.measurer.rectify;
  EXPECT_FALSE(one.roi_min_range_m.has_value());
  EXPECT_EQ(one.roi_max_range_m, 12.0);
  EXPECT_FALSE(one.roi_max_lateral_m.has_value());
}

// GIVEN a configuration with only the camera name and the mounting
// WHEN parsed for vcalibd, for a replay of frames only, of frames with intrinsics (KITTI,
//   --intrinsics), and of frames with an intrinsics: key
// THEN vcalibd needs camera.source, frames alone need intrinsics, the others are accepted with
//   the camera from the recording
TEST(Config, CameraSourceIsOptionalOnlyWhenTheRecordingBringsIt) {
  const std::string yaml =
      "camera: {name: front}\nmounting: {yaw_deg: 2, pitch_deg: 2, roll_deg: 2, height_m: 1.815}\n";
  DaemonConfig c;
  std::string why;
  EXPECT_FALSE(parseConfig(yaml, "t.yaml", "/base", &c, &why));
  EXPECT_NE(why.find("t.yaml: camera.source: required"), std::string::npos) << why;
  EXPECT_FALSE(parseConfig(yaml, "t.yaml", "/base", &c, &why, {true, false}));
  EXPECT_NE(why.find("intrinsics: required: the recording brings no intrinsics"), std::string::npos)
      << why;
  ASSERT_TRUE(parseConfig(yaml, "t.yaml", "/base", &c, &why, {true, true})) << why;
  EXPECT_EQ(c.camera.source, CameraConfig::Source::kRecording);
  EXPECT_TRUE(c.intrinsics_path.empty());
  ASSERT_TRUE(
      parseConfig(yaml + "intrinsics: cam.yaml\n", "t.yaml", "/base", &c, &why, {true, false}))
      << why;
  EXPECT_EQ(c.intrinsics_path, "/base/cam.yaml");
  // A recording does not excuse a bad source.
  EXPECT_FALSE(parseConfig("camera: {name: f, source: \"usb:0\"}\nmounting: {height_m: 1}\n",
                           "t.yaml", "/base", &c, &why, {true, true}));
  EXPECT_NE(why.find("camera.source: unknown scheme"), std::string::npos) << why;
}

TEST(Config, EveryValueIsChecked) {
  const BadCase cases[] = {
      {"gating: {min_speed_m_s: -1}", "gating.min_speed_m_s: must be >= 0"},
      {"gating: {max_yaw_rate_deg_s: abc}", "gating.max_yaw_rate_deg_s: not a finite number"},
      {"gating: {max_accel_m_s2: 0}", "gating.max_accel_m_s2: must be > 0"},
      {"gating: {max_lateral_accel_m_s2: -0.1}", "gating.max_lateral_accel_m_s2: must be > 0"},
      {"gating: {max_lateral_accel_m_s2: .inf}",
       "gating.max_lateral_accel_m_s2: not a finite number"},
      {"gating: {max_vehicle_gap_ms: .nan}", "gating.max_vehicle_gap_ms: not a finite number"},
      {"gating: {max_vehicle_wait_ms: -1}", "gating.max_vehicle_wait_ms: must be in [0, 1000]"},
      {"gating: {max_vehicle_wait_ms: 1001}", "gating.max_vehicle_wait_ms: must be in [0, 1000]"},
      {"vehicle: {time_offset_ms: .inf}", "vehicle.time_offset_ms: not a finite number"},
      {"vehicle: {time_offset_ms: -1000.5}", "vehicle.time_offset_ms: must be in [-1000, 1000]"},
      {"vehicle: {time_offset_ms: 1e300}", "vehicle.time_offset_ms: must be in [-1000, 1000]"},
      {"vehicle: {apply_time_offset_max_std_ms: 0}",
       "vehicle.apply_time_offset_max_std_ms: must be in (0, 1000]"},
      {"vehicle: {apply_estimated_time_offset: 2}", "vehicle.apply_estimated_time_offset:"},
      {"estimator: {method: magic}", "estimator.method: unknown method"},
      {"estimator: {min_measurements: 0}", "estimator.min_measurements: must be >= 1"},
      {"estimator: {road_roi_min_m: -1}", "estimator.road_roi_min_m: must be >= 0"},
      {"estimator: {road_roi_min_m: 9, road_roi_max_m: 8}", "estimator.road_roi_max_m: must be >"},
      {"estimator: {road_roi_max_m: 0}", "estimator.road_roi_max_m: must be >"},
      {"estimator: {road_roi_lateral_m: derive}", "estimator.road_roi_lateral_m: not a finite"},
      {"estimator: {tracker: sift}", "estimator.tracker: unknown tracker"},
      {"estimator: {road_roi_lateral_m: 0}", "estimator.road_roi_lateral_m: must be > 0"},
      {"estimator: {min_measurements: 2.5}", "estimator.min_measurements: not an integer"},
      {"estimator: {drift_window_s: 0}", "estimator.drift_window_s: must be in (0, 600]"},
      {"estimator: {drift_min_samples: 0}", "estimator.drift_min_samples: must be >= 1"},
      {"estimator: {drift_height_threshold_frac: -1}",
       "estimator.drift_height_threshold_frac: must be > 0"},
      {"drift: {warning_deg: 2, alarm_deg: 1}", "drift.alarm_deg"},
      {"drift: {reference: {pitch_deg: 100}}", "drift.reference.pitch_deg: must be in"},
      {"output: {lcm_url: \"tcp://x\"}", "output.lcm_url: unknown LCM provider"},
      {"output: {publish_rate_hz: 0}", "output.publish_rate_hz: must be in"},
      {"output: {extrinsics_v3_channel: VCALIB_STATUS_FRONT}",
       "output.extrinsics_v3_channel: 'status_channel' and 'extrinsics_v3_channel' must differ "
       "(both are 'VCALIB_STATUS_FRONT')"},
      {"estimator: {filter: kalman}",
       "estimator.filter: unknown filter \"kalman\" (iekf, paper003)"},
      {"estimator: {iekf: {road_sigma_px: -1}}", "estimator.iekf.road_sigma_px: must be >= 0"},
      {"estimator: {iekf: {pair_gate_probability: 1}}",
       "estimator.iekf.pair_gate_probability: must be in (0.5, 1)"},
      {"estimator: {iekf: {initial_sigma_deg: 45}}",
       "estimator.iekf.initial_sigma_deg: must be in (0, 30]"},
      {"estimator: {iekf: {body_time_constant_s: -2}}",
       "estimator.iekf.body_time_constant_s: must be >= 0"},
      {"estimator: {iekf: {speed_scale_std_frac: 0.5}}",
       "estimator.iekf.speed_scale_std_frac: must be in [0, 0.2]"},
      {"estimator: {iekf: {speed_scale_std_frac: -0.01}}",
       "estimator.iekf.speed_scale_std_frac: must be in [0, 0.2]"},
      {"estimator: {iekf: {gate: 3}}", "estimator.iekf.gate: unknown key"},
      {"estimator: {pair_rotation_source: can}",
       "estimator.pair_rotation_source: unknown source \"can\" (images, vehicle)"},
      {"estimator: {pair_tilt_rate_sigma_deg_s: 0}",
       "estimator.pair_tilt_rate_sigma_deg_s: must be in (0, 30]"},
      {"state: {save_interval_s: 0.1}", "state.save_interval_s: must be >= 1"},
      {"gpio: {calibrated: {line: 3}}", "gpio.calibrated.chip: required"},
      {"gpio: {calibrated: {chip: gpiochip0}}", "gpio.calibrated.line: required"},
      {"log_level: loud", "log_level: unknown level"},
      {"vehicle: {source: \"lin:0\"}", "vehicle.source: unknown scheme \"lin:\""},
      {"vehicle: {source: \"can:can0\"}", "vehicle.dbc: required"},
      {"vehicle: {speed_unit: furlong/fortnight}", "vehicle.speed_unit: unknown unit"},
      {"vehicle: {yaw_rate_sign: 2}", "vehicle.yaw_rate_sign: must be 1 or -1"},
      {"vehicle: {speed_signals: [SPEED]}", "is not MESSAGE.SIGNAL"},
      {"intrinsics: [1, 2]", "intrinsics: not a string"},
  };
  for (const BadCase& bc : cases) {
    const std::string why = errorOf(std::string(kMinimal) + bc.yaml_suffix + "\n");
    EXPECT_NE(why.find(bc.expected), std::string::npos) << bc.yaml_suffix << " -> " << why;
  }
}

TEST(Config, CameraAndMountingErrors) {
  const BadCase cases[] = {
      {"camera: {source: \"sim:\"}\nmounting: {height_m: 1}", "camera.name: required"},
      {"camera: {name: \"a b\", source: \"sim:\"}\nmounting: {height_m: 1}",
       "camera.name: only letters"},
      {"camera: {name: f}\nmounting: {height_m: 1}", "camera.source: required"},
      {"camera: {name: f, source: \"sim:moon\"}\nmounting: {height_m: 1}",
       "unknown simulator scenario"},
      {"camera: {name: f, source: \"v4l2:\"}\nmounting: {height_m: 1}", "camera.source: v4l2:"},
      {"camera: {name: f, source: \"v4l2:/dev/video0\"}\nmounting: {height_m: 1}",
       "intrinsics: required"},
      {"camera: {name: f, source: \"sim:\", width: 5}\nmounting: {height_m: 1}",
       "camera.width: must be in"},
      {"camera: {name: f, source: \"sim:\", format: RGB3}\nmounting: {height_m: 1}",
       "camera.format: unknown pixel format"},
      {"camera: {name: f, source: \"sim:\", sim: {duration_s: -1}}\nmounting: {height_m: 1}",
       "camera.sim.duration_s: must be in"},
      {"camera: {name: f, source: \"sim:\"}", "mounting: required"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {height_m: 1, roll_gradient_deg_per_m_s2: "
       "6}",
       "mounting.roll_gradient_deg_per_m_s2: must be in [-5, 5]"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {height_m: 1, "
       "roll_gradient_std_deg_per_m_s2: -0.1}",
       "mounting.roll_gradient_std_deg_per_m_s2: must be in [0, 5]"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {height_m: 0}",
       "mounting.height_m: must be in"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {R_e: [1, 0, 0, 0, 1, 0, 0, 0, 2]}",
       "mounting.R_e: not a rotation matrix"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {R_e: [1, 0, 0], height_m: 1}",
       "mounting.R_e: must be a list of 9 numbers"},
      {"camera: {name: f, source: \"sim:\"}\nmounting: {R_e: [1,0,0,0,1,0,0,0,1], yaw_deg: 1}",
       "give either R_e or"},
      {"camera: [1, 2]\nmounting: {height_m: 1}", "camera: must be a mapping"},
      {"- just\n- a list", "(top level): must be a mapping"},
      {"camera: {name: f, source: \"sim:\"\nmounting: {height_m: 1}", "t.yaml:"},
  };
  for (const BadCase& bc : cases) {
    const std::string why = errorOf(bc.yaml_suffix);
    EXPECT_NE(why.find(bc.expected), std::string::npos) << bc.yaml_suffix << " -> " << why;
  }
}

// GIVEN a v4l2: camera whose configuration has no vehicle: section, one with a vehicle: section
//   without source, and one with vehicle.source sim: (the simulator's bus)
// WHEN parsed (for vcalibd and for a replay of a recording alike)
// THEN each is an error naming vehicle.source, at the key where there is one; can: and none are
//   accepted, and a sim: camera keeps the sim: default
TEST(Config, V4l2CameraNeedsARealVehicleSource) {
  const std::string v4l2 =
      "camera: {name: f, source: \"v4l2:/dev/video0\"}\nintrinsics: cam.yaml\n"
      "mounting: {height_m: 1.3}\n";
  for (const RecordingSupplies& supplies : {RecordingSupplies{}, RecordingSupplies{true, true}}) {
    DaemonConfig c;
    std::string why;
    EXPECT_FALSE(parseConfig(v4l2, "t.yaml", "/base", &c, &why, supplies));
    EXPECT_NE(why.find("t.yaml: vehicle.source: required for a v4l2: camera"), std::string::npos)
        << why;
    EXPECT_FALSE(parseConfig(v4l2 + "vehicle: {time_offset_ms: 5}\n", "t.yaml", "/base", &c, &why,
                             supplies));
    EXPECT_NE(why.find("t.yaml:4:10: vehicle.source: required for a v4l2: camera"),
              std::string::npos)
        << why;
    EXPECT_FALSE(
        parseConfig(v4l2 + "vehicle: {source: \"sim:\"}\n", "t.yaml", "/base", &c, &why, supplies));
    EXPECT_NE(why.find("t.yaml:4:19: vehicle.source: sim: (the simulator's CAN bus) cannot serve"),
              std::string::npos)
        << why;
  }
  EXPECT_EQ(parse(v4l2 + "vehicle: {source: none}\n").vehicle.source, VehicleConfig::Source::kNone);
  EXPECT_EQ(parse(v4l2 + "vehicle: {source: \"can:can0\", dbc: car.dbc, speed_signals: S.SPEED}\n")
                .vehicle.source,
            VehicleConfig::Source::kCan);
  EXPECT_EQ(parse(kMinimal).vehicle.source, VehicleConfig::Source::kSim);
}

TEST(Config, NoVehicleDisablesTheVehicleGates) {
  const DaemonConfig c = parse(std::string(kMinimal) + "vehicle: {source: none}\n");
  EXPECT_EQ(c.vehicle.source, VehicleConfig::Source::kNone);
  EXPECT_FALSE(c.gating.require_vehicle);
}

TEST(Config, MissingFileIsReported) {
  DaemonConfig c;
  std::string why;
  EXPECT_FALSE(loadConfigFile("/nonexistent/x.yaml", &c, &why));
  EXPECT_NE(why.find("/nonexistent/x.yaml"), std::string::npos);
}

TEST(Config, ExampleConfigsInTheRepositoryAreValid) {
  for (const char* name : {"sim-demo.yaml", "front-camera.yaml", "side-camera.yaml"}) {
    DaemonConfig c;
    std::string why;
    EXPECT_TRUE(
        loadConfigFile(std::string(VCALIB_SOURCE_DIR) + "/systemd/examples/" + name, &c, &why))
        << why;
  }
}

}  // namespace
}  // namespace vcalib

// A `vcalib replay` result on a KITTI raw drive scored against that drive's truth: test side.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "recorded/kitti_raw_truth.h"

namespace vcalib::test {

/// Truth speed, yaw-rate and acceleration limits of a usable pair (what the real-roads target
/// asks the estimator to use: KITTI drives curve gently, ~1 deg/s).
struct EligibleLimits {
  double min_speed_m_s = 5.0;
  double max_yaw_rate_rad_s = 3.0 * M_PI / 180.0;
  double max_accel_m_s2 = 1.0;
};

/// What a drive's result is compared with.
struct RealDriveReference {
  /// Mean OXTS motion direction over frames >= min_speed_m_s, camera coordinates.
  Eigen::Vector3d forward_C = Eigen::Vector3d::UnitZ();
  /// Mean lidar road normal, or the IMU's up axis without lidar.
  Eigen::Vector3d up_C = -Eigen::Vector3d::UnitY();
  bool up_from_lidar = false;
  double height_m = 0;                                   ///< mean lidar height, or the fallback
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< vcsToCamera(forward_C, up_C)
  int64_t eligible_pairs = 0;                            ///< eligiblePairs() with the limits
  /// The mean motion direction from the lidar odometry (lidarChords), when computed: a second truth
  /// that needs neither the IMU-to-velodyne calibration nor the INS.
  std::optional<Eigen::Vector3d> forward_lidar_C;
};

/// The reference of a drive; `fallback_height_m` is used when it has no lidar (e.g. the lidar
/// height of another drive of the same day: same car, same calibration).
RealDriveReference referenceOf(const KittiDriveTruth& truth, double fallback_height_m,
                               const EligibleLimits& limits = {});

/// Where a replay's nominal mounting starts: off the reference by `angle_off_deg` in each of yaw,
/// pitch and roll, its height times `height_factor`.
struct ReplayStart {
  double angle_off_deg = 2.0;
  double height_factor = 1.1;
};

/// The five starts the real-drive figures are measured from (docs/BENCHMARKS.md), the first the
/// targets' own (2 deg and 10% off).
inline constexpr ReplayStart kReplayStarts[] = {
    {2.0, 1.1}, {-2.0, 0.9}, {1.0, 1.05}, {-1.0, 0.95}, {3.0, 1.1}};

/// The minimal replay configuration (README) for a KITTI raw drive: the nominal mounting at
/// `start` (default: 2 deg off the reference in each angle and the height 10% high); `extra` is
/// appended as more YAML lines (e.g. "gating: {max_yaw_rate_deg_s: 3}"), `estimator_extra` to the
/// estimator's keys (e.g. ", pair_rotation: false").
std::string realDriveConfig(const RealDriveReference& ref, const std::string& method,
                            const std::string& extra, const std::string& estimator_extra = "",
                            const ReplayStart& start = {});

/// The scores of one result.
struct ReplayScore {
  std::string status;                              ///< final status
  double motion_dir_err_deg = NAN;                 ///< final t_c vs -forward_C
  std::optional<double> motion_dir_lidar_err_deg;  ///< final t_c vs -forward_lidar_C
  std::optional<double> road_normal_err_deg;       ///< final R_e e3 vs up_C, only with lidar
  std::optional<double> height_err_pct;            ///< signed; none when height_m is null
  double rotation_err_deg = NAN;                   ///< final R_e vs R_VtoC (0001: up is the IMU's)
  /// Final mounting yaw, pitch and roll minus the truth's, deg (signed).
  Eigen::Vector3d mount_err_ypr_deg = Eigen::Vector3d::Constant(NAN);
  int64_t pairs_used = 0;                    ///< frame_pairs_used
  int64_t pairs_eligible = 0;                ///< RealDriveReference::eligible_pairs
  std::optional<double> first_calibrated_s;  ///< first "calibrated" entry, s from the drive start
  std::string time_offset_status;            ///< the estimated camera-to-CAN offset's status
  std::optional<double> time_offset_ms, time_offset_std_ms;  ///< none while it is unknown
  /// Timeline entries from the first "calibrated" on with a published uncertainty, and per axis
  /// (yaw, pitch, roll of the mounting) the fraction whose truth lies within 1.96 std_deg; the
  /// mean NEES of the three angles over them (3 for a consistent filter).
  int64_t covered_entries = 0;
  Eigen::Vector3d coverage = Eigen::Vector3d::Constant(NAN);
  double nees = NAN;
};

/// Scores `result` (the replay's result JSON) against `ref`; `t0_s` is the drive's start on the
/// recording clock (KittiDriveTruth::t0_s).
ReplayScore scoreReplay(const nlohmann::json& result, const RealDriveReference& ref, double t0_s);

/// Writes `config_yaml` into `scratch_dir`, replays `drive_dir` with it (--kitti, as `vcalib
/// replay` does) and reads the result JSON into *result. False with *why on any failure.
bool replayDrive(const std::string& drive_dir, const std::string& config_yaml,
                 const std::string& scratch_dir, nlohmann::json* result, std::string* why);

}  // namespace vcalib::test

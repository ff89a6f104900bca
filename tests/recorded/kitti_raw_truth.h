// Ground truth of a KITTI raw drive computed from its own files (calib, OXTS, lidar): test side.
//
// Independent of drivers/recorded/kitti_raw (the production reader the replay uses): tests and
// benchmarks judge the replay's result against this. The facts used are those of
// ../shared/data/README.md: every calib file maps p_target = R p_source + T; IMU -> rectified
// camera 0 is R_rect_00 R(velo_to_cam) R(imu_to_velo); the OXTS velocities vf, vl, vu are
// earth-levelled and Rx(roll)^T Ry(pitch)^T takes them into the body (IMU) frame; the road plane
// is a robust plane fit to the lidar points ahead of the car, after KITTI's vertical-angle
// correction of the velodyne (correctVerticalAngle).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vcalib::test {

/// The truth of one frame, from its OXTS record (index-aligned with image_00 in a _sync drive).
struct KittiFrameTruth {
  double t_s = 0;  ///< oxts/timestamps.txt, s after the drive's first record
  /// Unit velocity of the vehicle (IMU), rectified camera 0 coordinates.
  Eigen::Vector3d motion_dir_C = Eigen::Vector3d::Zero();
  double speed_m_s = 0;       ///< |(vf, vl, vu)|
  double yaw_rate_rad_s = 0;  ///< wu, positive turning left
  double accel_m_s2 = 0;      ///< af, forward acceleration (earth-levelled, no gravity)
  double heading_rad = 0;     ///< yaw, 0 = east, counter-clockwise
  double pitch_rad = 0;       ///< pitch, 0 = level, positive front down
};

/// The road plane of one lidar scan, in rectified camera 0 coordinates.
struct KittiRoadTruth {
  int64_t frame = 0;                                 ///< index of the scan (= frame index)
  Eigen::Vector3d up_C = -Eigen::Vector3d::UnitY();  ///< unit road normal pointing up
  double height_m = 0;                               ///< camera 0 centre's distance to the plane
  int candidates = 0;                                ///< lidar points in the region searched
  int inliers = 0;   ///< points within the inlier distance of the final plane
  double rms_m = 0;  ///< RMS distance of the inliers to the plane
};

/// Everything derived from one drive folder.
struct KittiDriveTruth {
  /// IMU -> rectified camera 0 (its column 2: the body's up axis in the camera).
  Eigen::Matrix3d R_ImuToC = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_VeloToC = Eigen::Matrix3d::Identity();  ///< velodyne -> rectified camera 0
  Eigen::Vector3d t_VeloToC = Eigen::Vector3d::Zero();      ///< ... and its translation, m
  double t0_s = 0;  ///< the first OXTS record's KITTI date-time, s since 1970 (UTC)
  std::vector<KittiFrameTruth> frames;
  std::vector<KittiRoadTruth> roads;  ///< one per velodyne_points/data/*.bin (empty: no lidar)
};

/// Reads `drive_dir` (.../2011_09_26/2011_09_26_drive_XXXX_sync): the calib files of its parent
/// folder, oxts/data/*.txt with oxts/timestamps.txt, and velodyne_points/data/*.bin when present.
/// False with *why naming the file (and line or key) on any missing or malformed input.
bool loadKittiDriveTruth(const std::string& drive_dir, KittiDriveTruth* truth, std::string* why);

/// The points (x, y, z) of one velodyne_points/data/*.bin scan (float32 x, y, z, reflectance).
bool readVelodyne(const std::string& path, std::vector<Eigen::Vector3f>* points, std::string* why);

/// KITTI's velodyne reports every beam's elevation ~0.2 deg low (Deschaud, "IMLS-SLAM", ICRA
/// 2018; KISS-ICP and CT-ICP apply the same 0.205 deg): the ground 25 m ahead sits ~9 cm low and a
/// plane fitted to it tilts ~0.2 deg forward. Measured on drive 0013: the motion (OXTS and the
/// lidar odometry alike) runs 0.18 deg above the raw road plane, 0.02 deg below the corrected one.
constexpr double kVerticalAngleOffsetRad = 0.205 * M_PI / 180.0;

/// Raises each point by kVerticalAngleOffsetRad about the horizontal axis across its ray.
void correctVerticalAngle(std::vector<Eigen::Vector3f>* points);

/// Robust plane fit (RANSAC with a fixed seed, then least-squares refits on the inliers) to the
/// velodyne points (x, y, z) of one scan with 4 <= x <= 25 m, |y| < 4 m, |z + 1.73| < 0.3 m.
/// False when too few points support a plane.
bool fitRoadPlane(const std::vector<Eigen::Vector3f>& points_velo, const KittiDriveTruth& calib,
                  KittiRoadTruth* road);

/// The unit mean of the frames' motion directions over frames with speed >= min_speed_m_s.
Eigen::Vector3d meanMotionDirection(const KittiDriveTruth& truth, double min_speed_m_s);
/// The unit mean of the lidar road normals (zero when there is no lidar).
Eigen::Vector3d meanRoadUp(const KittiDriveTruth& truth);
/// The mean of the lidar heights (NaN when there is no lidar).
double meanRoadHeight(const KittiDriveTruth& truth);

/// R_e (VCS -> camera) whose VCS x is `forward_C` made orthogonal to `up_C` and whose z is up_C.
Eigen::Matrix3d vcsToCamera(const Eigen::Vector3d& forward_C, const Eigen::Vector3d& up_C);

/// Angle between two directions, degrees.
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// How late the OXTS yaw rate (wu) is stamped against the OXTS heading (yaw) it should be the
/// derivative of, ms (positive: the rate describes an earlier instant than its stamp): the lag L
/// in [-200, 200] ms minimising the RMS difference between each record interval's heading change
/// per second and the mean of the linearly interpolated rate over the interval shifted by L
/// (1 ms grid, parabola through the three best). The OXTS heading being synchronous with the
/// images (KITTI's timestamps), this is the camera-to-yaw-rate time offset a replay should find.
/// NaN with fewer than 20 records.
double yawRateLagMs(const KittiDriveTruth& truth);

/// Frame pairs (k, k+1) a calibration may use: mean OXTS speed >= min_speed_m_s, |mean yaw rate|
/// <= max_yaw_rate_rad_s and |mean acceleration| <= max_accel_m_s2 over the two frames.
int64_t eligiblePairs(const KittiDriveTruth& truth, double min_speed_m_s, double max_yaw_rate_rad_s,
                      double max_accel_m_s2);

}  // namespace vcalib::test

// Camera motion between two lidar scans of a KITTI raw drive by point-to-plane ICP: test side.
//
// A truth of the motion direction that does not go through the IMU: the scans are registered to
// each other, and the displacement of camera 0's centre is taken into the camera by KITTI's
// velodyne -> camera calibration alone (no IMU-to-velodyne calibration, no INS heading or vertical
// velocity). The OXTS data give only the initial guess and the de-skew velocity.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "recorded/kitti_raw_truth.h"

namespace vcalib::test {

/// The motion of rectified camera 0 from scan `from_frame` to scan `to_frame`.
struct LidarChord {
  int64_t from_frame = 0, to_frame = 0;
  /// Camera 0 at `to_frame` in camera 0 at `from_frame`: p_from = R_C p_to + d_C.
  Eigen::Matrix3d R_C = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d_C = Eigen::Vector3d::Zero();
  /// Unit direction of d_C in the camera half way between the two (R_C's half rotation): for a
  /// constant turn, the mean motion direction over the chord.
  Eigen::Vector3d dir_mid_C = Eigen::Vector3d::UnitZ();
  double rms_m = 0;       ///< point-to-plane RMS of the inliers
  int inliers = 0;        ///< source points matched within the final distance
  double yaw_rad = 0;     ///< rotation about the velodyne's up axis (left positive)
  double distance_m = 0;  ///< |d_C|
};

/// Registers `to` onto `from` (velodyne points of two scans), starting from the OXTS motion
/// between the two frames. `skew_sign` (+1, -1 or 0 for none) is the sense in which the laser
/// sweeps (de-skew with the OXTS velocity over each scan's 0.1 s). False when too few points match.
bool registerScans(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to,
                   int64_t from_frame, int64_t to_frame, const KittiDriveTruth& truth,
                   int skew_sign, LidarChord* chord);

/// The chords between consecutive scans of velodyne_points/data in `drive_dir` (truth loaded from
/// it). False with *why naming the file on a missing scan or a failed registration.
bool lidarChords(const std::string& drive_dir, const KittiDriveTruth& truth, int skew_sign,
                 std::vector<LidarChord>* chords, std::string* why);

/// The unit mean of the chords' dir_mid_C.
Eigen::Vector3d meanChordDirection(const std::vector<LidarChord>& chords);

}  // namespace vcalib::test

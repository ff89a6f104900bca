// KITTI odometry sequences: image_X/, calib.txt, times.txt (or 10 Hz), poses.txt -> RecordedDrive.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vcalib/drivers/recorded/recorded_drive.h"

namespace vcalib::recorded {

struct KittiOdometryOptions {
  int camera = 0;             ///< camera index 0..3 (P0..P3, image_0..image_3)
  double default_fps = 10.0;  ///< frame rate when there is no times.txt (KITTI records at 10 Hz)
  int64_t start_index = 0;    ///< first frame delivered
  int64_t max_frames = 0;     ///< at most this many frames (0: all)

  bool isValid(std::string* why) const;
};

/// Opens a KITTI odometry sequence folder: frames from image_<camera>/ (for camera 0 and 1 also
/// image_l/ and image_r/), timestamps from times.txt or default_fps, intrinsics from the P<camera>
/// line of calib.txt (with or without the "P0:" labels; fx fy cx cy, no distortion, image size
/// from the first image), and when poses.txt exists (one 3x4 camera pose per image) the poses and
/// the vehicle samples derived from them (vehicleSamplesFromPoses). False with *why naming the
/// file, line and problem.
bool loadKittiOdometry(const std::string& dir, const KittiOdometryOptions& options,
                       RecordedDrive* drive, std::string* why);

/// Parses calib.txt text: the projection matrix P<camera> (3x4 row-major) into *P. Labelled
/// files ("P0: ...") are searched by label, unlabelled ones take line <camera> + 1.
bool parseKittiOdometryCalib(std::string_view text, const std::string& name, int camera,
                             std::vector<double>* P, std::string* why);

/// Parses poses.txt text (one 3x4 row-major pose per line, camera to world); t_ns are set to 0.
/// Rotations must be orthonormal within 1e-3.
bool parseKittiPoses(std::string_view text, const std::string& name, std::vector<PoseSample>* poses,
                     std::string* why);

/// Vehicle motion from consecutive camera poses (KITTI camera axes: x right, y down, z forward).
/// One sample per frame interval, at its midpoint: speed = |delta position| / dt (negative when
/// the camera moves backwards along its z axis), yaw rate = rotation about the camera's -y axis
/// (left turn positive) / dt. Poses must have increasing t_ns.
std::vector<VehicleSample> vehicleSamplesFromPoses(const std::vector<PoseSample>& poses);

}  // namespace vcalib::recorded

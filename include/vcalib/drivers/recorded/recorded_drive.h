// RecordedDrive: what a recorded drive provides (frames, intrinsics, vehicle motion, truth poses).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/drivers/camera/frame_source.h"
#include "vcalib/drivers/recorded/truth_csv.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/types.h"

namespace vcalib::recorded {

/// A ground-truth camera pose (e.g. KITTI odometry poses.txt).
struct PoseSample {
  int64_t t_ns = 0;                                      ///< frame time, ns
  Eigen::Matrix3d R_CtoW = Eigen::Matrix3d::Identity();  ///< camera axes in the world frame
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();         ///< camera centre in the world, m
};

/// A recorded drive opened for replay. Every part but `frames` may be absent.
struct RecordedDrive {
  std::unique_ptr<FrameSource> frames;           ///< opened frame source
  std::optional<CameraModel> camera;             ///< intrinsics, checked against the image size
  std::vector<VehicleSample> vehicle;            ///< vehicle motion (empty: none recorded)
  std::vector<PoseSample> poses;                 ///< ground-truth camera poses (empty: none)
  std::vector<MountingTruthSample> mount_truth;  ///< true mounting per frame (empty: none)
  std::string can_log_path;                      ///< candump log next to the frames ("" if none)
  std::string dbc_path;                          ///< DBC for that log ("" if none)
  std::string description;                       ///< e.g. "KITTI odometry sequence /data/00"
};

/// Options of openRecordedDrive; the frame-source options apply to every layout.
struct RecordedDriveOptions {
  std::string intrinsics_path;  ///< intrinsics file (overrides the drive's own; "" none)
  std::string motion_csv_path;  ///< motion CSV (overrides the drive's own; "" none)
  double fixed_fps = 0.0;       ///< frame rate when the drive has no timestamps (0: required)
  int64_t start_index = 0;      ///< first frame delivered
  int64_t max_frames = 0;       ///< at most this many frames (0: all)
  int kitti_camera = 0;         ///< KITTI camera index (0..3)

  bool isValid(std::string* why) const;
};

/// Opens a recorded drive, detecting its layout:
/// - a file: a video (VideoFileSource);
/// - a folder with oxts/ or image_0X/data/: a KITTI raw drive (loadKittiRaw);
/// - a folder with calib.txt and image_0X/ (or image_l/, image_r/): a KITTI odometry sequence;
/// - else an image folder (ImageFolderSource): DIR/ or DIR/frames/, with DIR/intrinsics.yaml,
///   DIR/motion.csv, DIR/truth.csv, DIR/can.log and DIR/vehicle.dbc used when present
///   (simulator drives).
/// False with *why naming the file and the problem; *drive is then unchanged.
bool openRecordedDrive(const std::string& path, const RecordedDriveOptions& options,
                       RecordedDrive* drive, std::string* why);

}  // namespace vcalib::recorded

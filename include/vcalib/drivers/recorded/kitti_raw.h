// KITTI raw drives: image_0X/data + timestamps, oxts (vf, wu), calib_cam_to_cam.txt ->
// RecordedDrive.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vcalib/drivers/recorded/recorded_drive.h"

namespace vcalib::recorded {

struct KittiRawOptions {
  int camera = 0;           ///< camera index 0..3 (image_00..image_03)
  std::string calib_path;   ///< calib_cam_to_cam.txt; "" looks in the drive folder and its parent
  int64_t start_index = 0;  ///< first frame delivered
  int64_t max_frames = 0;   ///< at most this many frames (0: all)

  bool isValid(std::string* why) const;
};

/// Opens a KITTI raw drive folder (e.g. 2011_09_26/2011_09_26_drive_0001_sync): frames from
/// image_0X/data/ with image_0X/timestamps.txt (KITTI date-time), vehicle samples from oxts/data/
/// (forward velocity vf and yaw rate wu, fields 9 and 23 of the devkit's 30) with
/// oxts/timestamps.txt when oxts/ exists, intrinsics from calib_cam_to_cam.txt when found
/// (see parseKittiRawCalib). A timestamp line without its image is a missing frame
/// (ImageFolderSource), one without its oxts file a lost sample (warned about; file k keeps line
/// k + 1). False with *why naming the file, line, key and problem.
bool loadKittiRaw(const std::string& dir, const KittiRawOptions& options, RecordedDrive* drive,
                  std::string* why);

/// Intrinsics of camera `camera` from calib_cam_to_cam.txt text for images of width x height:
/// rectified (S_rect_0X, P_rect_0X, no distortion) when the size is S_rect_0X, unrectified
/// (S_0X, K_0X, D_0X) when it is S_0X; an error when it is neither.
bool parseKittiRawCalib(std::string_view text, const std::string& name, int camera, int width,
                        int height, CameraModel* model, std::string* why);

/// One oxts/data file's text -> a vehicle sample (speed vf, yaw rate wu; t_ns left 0).
bool parseOxtsLine(std::string_view text, const std::string& name, VehicleSample* sample,
                   std::string* why);

}  // namespace vcalib::recorded

// Rectification (Miksch et al. 2010 eq. 16-17, 25) for every mounting: a virtual pinhole camera
// whose x axis is the motion direction and whose optical axis looks at the road ROI, with cached
// maps.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/road_roi.h"

namespace vcalib {

/// Tunables of the rectification stage (see docs/estimator.md, "Per-pair stages").
struct RectifyOptions {
  /// Road ROI: horizontal distance from the camera foot and |VCS y|, m. Each empty limit is
  /// derived by `roi_rule` from the camera and the prior (deriveRoadRoi) whenever the maps are
  /// rebuilt.
  std::optional<double> roi_min_range_m;
  std::optional<double> roi_max_range_m;
  std::optional<double> roi_max_lateral_m;
  RoadRoiRule roi_rule;    ///< how the empty limits are derived
  int max_width_px = 384;  ///< rectified image size limits, px
  int max_height_px = 256;
  double image_margin_px = 3.0;       ///< ROI stays this far inside the source image, px
  double rebuild_angle_deg = 0.5;     ///< rebuild maps when the directions move more than this
  double rebuild_height_frac = 0.05;  ///< ... or the prior height by more than this fraction

  bool isValid(std::string* why) const;
  /// The limits given explicitly.
  RoadRoiLimits givenRoi() const { return {roi_min_range_m, roi_max_range_m, roi_max_lateral_m}; }
};

/// The virtual (rectified) pinhole camera: ray_C = R_T (V^-1 [x, y, 1]).
struct VirtualCamera {
  Eigen::Matrix3d R_T = Eigen::Matrix3d::Identity();  ///< columns: virtual axes in camera frame
  double f = 1.0, cu = 0.0, cv = 0.0;                 ///< virtual intrinsics, px
  int width = 0, height = 0;                          ///< rectified image size, px

  /// Virtual pixel -> camera-frame ray (eq. 25).
  Eigen::Vector3d ray(double x, double y) const;
};

/// Chooses the virtual camera for motion direction r1_C (camera frame) under the prior R_e and
/// height: x axis r1, optical axis towards the centre of the visible road ROI made
/// perpendicular to r1. The ROI is options' limits, the missing ones derived under the prior;
/// roi (optional) receives it, roi_px (optional) its outline in source pixels.
/// Empty (and *why = "no_road_in_view") when no ROI road point is visible.
std::optional<VirtualCamera> chooseVirtualCamera(
    const CameraModel& camera, const Eigen::Vector3d& r1_C, const Eigen::Matrix3d& R_prior_VtoC,
    double height_prior_m, const RectifyOptions& options, std::vector<Eigen::Vector2d>* roi_px,
    std::string* why, RoadRoi* roi = nullptr);

/// Rectification maps of one virtual camera (distortion folded in) and their validity mask.
struct RectificationMaps {
  VirtualCamera virt;
  cv::Mat map1, map2;  ///< cv::remap maps (CV_16SC2 + CV_16UC1)
  cv::Mat valid;       ///< CV_8UC1, 255 where the virtual pixel sees the road inside the image
  RoadRoi roi;         ///< the road ROI in use
  std::vector<Eigen::Vector2d> roi_px;  ///< ROI outline in source pixels
};

/// Builds the maps; road_up_C (r3 of the prior) marks rays above the horizon invalid.
RectificationMaps buildRectificationMaps(const CameraModel& camera, const VirtualCamera& virt,
                                         const Eigen::Vector3d& road_up_C, double margin_px);

/// Keeps the maps of the last virtual camera and rebuilds them only when the motion direction,
/// the prior rotation or the prior height moved beyond the options' thresholds.
class Rectifier {
 public:
  Rectifier(const CameraModel& camera, const RectifyOptions& options);

  /// Makes the maps current for r1_C and the prior; false (and *why) when no road is in view.
  bool update(const Eigen::Vector3d& r1_C, const Eigen::Matrix3d& R_prior_VtoC,
              double height_prior_m, std::string* why);
  /// The current maps (valid after a successful update()).
  const RectificationMaps& maps() const { return maps_; }
  /// Incremented on every rebuild (for caching rectified frames).
  int version() const { return version_; }
  /// Rectifies a source image (CV_8UC1) with the current maps.
  void rectify(const cv::Mat& src, cv::Mat* dst) const;

 private:
  CameraModel camera_;
  RectifyOptions options_;
  RectificationMaps maps_;
  Eigen::Vector3d r1_ = Eigen::Vector3d::Zero(), r3_ = Eigen::Vector3d::Zero();
  double height_ = 0.0;
  int version_ = 0;
};

}  // namespace vcalib

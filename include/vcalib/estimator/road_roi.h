// The road region of interest the camera sees well, derived from its intrinsics and mounting.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/estimator/camera_model.h"

namespace vcalib {

/// A road ROI: horizontal distances from the camera foot and the lateral limit, VCS, m.
struct RoadRoi {
  double min_range_m = 0.0;    ///< nearest horizontal distance from the camera foot
  double max_range_m = 0.0;    ///< farthest horizontal distance from the camera foot
  double max_lateral_m = 0.0;  ///< |VCS y| limit
};

/// Limits the user gave (explicit configuration); an empty one is derived.
struct RoadRoiLimits {
  std::optional<double> min_range_m;
  std::optional<double> max_range_m;
  std::optional<double> max_lateral_m;
};

/// The derivation rule (docs/estimator.md, "3. Rectification", "Road ROI").
struct RoadRoiRule {
  /// Near limit: the nearest road point that projects at least this fraction of the image height
  /// inside the image (the bottom rows for a forward camera).
  double edge_margin_frac = 0.02;
  /// Far limit: metres per pixel along the road, (rho^2 + h^2) / (f h), at most this many times
  /// their value at the near limit (the slant distance at most sqrt(ratio) = 2.5 times the near
  /// one; 9 made the front camera's rotation worse, docs/BENCHMARKS.md).
  double max_resolution_ratio = 6.25;
  double max_range_m = 30.0;   ///< far cap: the flat-road assumption holds near the car
  double max_lateral_m = 4.0;  ///< lateral cap: the road beside the car, not the next lanes

  bool isValid(std::string* why) const;
};

/// Largest undistorted normalised radius the image sees (with 5% margin): rays beyond it must
/// not be projected, the distortion polynomial folds back there.
double maxUndistortedRadius(const CameraModel& camera);

/// Pixel of the camera-frame point p_C when it lies in front of the camera, within max_radius
/// (maxUndistortedRadius) and at least margin_px inside the image; else empty.
std::optional<Eigen::Vector2d> pixelInImage(const CameraModel& camera, const Eigen::Vector3d& p_C,
                                            double margin_px, double max_radius);

/// The road ROI for the camera mounted at R_VtoC and height_m: each limit of `given` is kept, the
/// others follow the rule (near: nearest visible road point within the lateral limit; far: from
/// the near limit by the resolution ratio, capped; lateral: the largest visible |y| between them,
/// capped). Empty (*why = "no_road_in_view") when no road point within the limits is visible.
std::optional<RoadRoi> deriveRoadRoi(const CameraModel& camera, const Eigen::Matrix3d& R_VtoC,
                                     double height_m, const RoadRoiRule& rule,
                                     const RoadRoiLimits& given, std::string* why);

}  // namespace vcalib

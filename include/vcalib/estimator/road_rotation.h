// Extrinsic rotation R_e and theta = delta_s / h from road correspondences and t_c
// (Miksch et al. 2010 eq. 26-40, as a line fit of disparity against row in the motion-aligned
// frame).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vcalib {

/// Tunables of the road-rotation stage (see docs/estimator.md, "Per-pair stages").
struct RoadRotationOptions {
  int min_features = 8;               ///< fewer valid road features: "too_few_road_features"
  double inlier_threshold_px = 0.75;  ///< disparity residual for an inlier, px
  int ransac_iterations = 150;        ///< two-point hypotheses
  int min_inliers = 8;                ///< fewer inliers: "too_few_road_inliers"
  double min_inlier_fraction = 0.3;   ///< below: "too_few_road_inliers"
  double min_row_spread_px = 8.0;     ///< RMS row spread of the inliers; below: degenerate
  double min_disparity_px = 0.5;      ///< |d| below this: not a moving road point
  double max_row_error_px = 1.5;      ///< |v' - v| above this: off the epipolar line
  uint64_t seed = 0xa1fa;             ///< RANSAC random generator seed (deterministic)

  bool isValid(std::string* why) const;
};

/// Result of estimateRoadRotation().
struct RoadRotationResult {
  bool ok = false;
  std::string rejection;                                 ///< snake_case reason when !ok
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< [r1, r3 x r1, r3]
  double theta = 0.0;                                    ///< delta_s / h
  double residual_px = 0.0;                              ///< RMS disparity residual, inliers
  int features = 0;                                      ///< valid road features used
  int inliers = 0;
  std::vector<bool> inlier;  ///< per input correspondence
};

/// Motion-aligned frame Q = [x, y, z] (camera coordinates): x = r1 = -t_c, z = z_hint made
/// orthogonal to x, y = z x x. Empty if z_hint is (nearly) parallel to t_c.
std::optional<Eigen::Matrix3d> motionAlignedFrame(const Eigen::Vector3d& t_c,
                                                  const Eigen::Vector3d& z_hint);

/// Estimates R_e and theta from road rays ray_prev[i] -> ray_cur[i] (camera frame, any
/// positive scale) given the motion direction t_c. z_hint: roughly towards the road (the
/// virtual optical axis); focal_px scales the normalised residuals to pixels.
RoadRotationResult estimateRoadRotation(const Eigen::Vector3d& t_c, const Eigen::Vector3d& z_hint,
                                        const std::vector<Eigen::Vector3d>& ray_prev,
                                        const std::vector<Eigen::Vector3d>& ray_cur,
                                        double focal_px, const RoadRotationOptions& options);

/// Camera height h = delta_s / theta (eq. 32); empty unless both are positive and finite.
std::optional<double> heightFromTheta(double distance_m, double theta);

}  // namespace vcalib

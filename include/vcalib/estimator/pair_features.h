// PairFeatures: the image evidence of one measured frame pair, for the feature-level filter.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/rectification.h"
#include "vcalib/estimator/road_disparity.h"

namespace vcalib {

/// The inlier tracks and road features a pair's measurement came from, in the form the
/// feature-level filter (estimator/iekf_filter.h) linearises: one epipolar constraint per track,
/// one road-disparity constraint per road feature (docs/estimator.md, "The IEKF filter").
struct PairFeatures {
  /// Derotation of the pair (PairMotionResult::road_R_half): previous-frame rays map to the mid
  /// frame by R_half, current-frame rays by R_half^T.
  Eigen::Matrix3d R_half = Eigen::Matrix3d::Identity();
  double focal_px = 1.0;  ///< source camera focal length (normalised -> px)
  /// Epipolar inliers, undistorted normalised coordinates in the previous / current frame.
  std::vector<Eigen::Vector2d> track_prev, track_cur;
  double track_rms_px = 0.0;    ///< RMS Sampson residual of the inliers, px
  VirtualCamera virt;           ///< the rectified camera the road features live in
  std::vector<RoadMatch> road;  ///< road inliers: previous rectified position and disparity
  double road_rms_px = 0.0;     ///< RMS disparity residual of the road inliers, px
  bool speed_known = false;     ///< distance_m is measured (else the scale is free)
  double distance_m = 0.0;      ///< travelled distance over the pair, m (when speed_known)
  double theta = 0.0;           ///< the pair stage's own delta_s / h (starts the scale when free)

  bool empty() const { return track_prev.empty() && road.empty(); }
};

}  // namespace vcalib

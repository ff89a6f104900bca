// PairMeasurer: one frame pair -> one rotation/height measurement (Miksch et al. 2010 Sec. III).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/diagnostics.h"
#include "vcalib/estimator/feature_tracking.h"
#include "vcalib/estimator/pair_features.h"
#include "vcalib/estimator/pair_motion.h"
#include "vcalib/estimator/rectification.h"
#include "vcalib/estimator/road_disparity.h"
#include "vcalib/estimator/road_rotation.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// One measurement from one frame pair, before filtering.
struct PairMeasurement {
  bool ok = false;
  int64_t t0_ns = 0, t1_ns = 0;  ///< the pair's frames
  /// When !ok: a stable snake_case reason, counted by the calibrator (e.g. "too_few_tracks",
  /// "epipolar_degenerate", "no_motion", "too_few_road_features", "rotation_degenerate").
  std::string rejection;
  Eigen::Vector3d t_c = Eigen::Vector3d::Zero();  ///< unit motion direction, camera (mid) frame
  /// Camera rotation between the frames as the images measured it, M_cur = Exp(omega_c) M_prev +
  /// s t (valid from the epipolar stage on, i.e. also when a later stage rejects the pair; empty
  /// for the pure-translation model: PairMotionResult::omega_seen_c).
  std::optional<Eigen::Vector3d> omega_c;
  /// Body rates about VCS x, y, z (roll, pitch, yaw rate), rad/s, through the prior mounting,
  /// from the rotation of the tracks alone (PairMotionResult::omega_tracks_c, no CAN prior):
  /// what the camera-to-CAN time offset is measured from. Empty where omega_c is, or when that
  /// refinement failed.
  std::optional<Eigen::Vector3d> rate_v_rad_s;
  /// Path curvature yaw rate / speed from the vehicle data, 1/m (empty without a speed).
  std::optional<double> curvature_1_m;
  /// Lateral acceleration speed x yaw rate from the vehicle data, m/s^2, positive in a left curve
  /// (empty without a speed).
  std::optional<double> lateral_accel_m_s2;
  int epipolar_inliers = 0;
  int epipolar_tracks = 0;
  Eigen::Matrix3d R_VtoC = Eigen::Matrix3d::Identity();  ///< measured R_e
  double theta = 0.0;                                    ///< delta_s / h (eq. 32)
  std::optional<double> height_m;  ///< delta_s / theta when the speed is known
  double residual_px = 0.0;        ///< RMS road-homography residual of the inliers, px
  int road_features = 0;
  int road_inliers = 0;
  /// The inlier tracks and road features behind the measurement (filled when ok), for the
  /// feature-level filter.
  PairFeatures features;
};

/// Every tunable of the per-pair stages, with defaults (see docs/estimator.md).
struct MeasurerOptions {
  TrackerOptions tracker;           ///< corners + KLT (epipolar stage input)
  PairMotionOptions motion;         ///< rotation + t_c: derotation, 2-point RANSAC, refinement
  RectifyOptions rectify;           ///< virtual camera, road ROI, map cache
  DisparityOptions disparity;       ///< road features and 1-D SSD disparities
  RoadRotationOptions rotation;     ///< R_e and theta from the road features
  double min_distance_m = 0.05;     ///< known travelled distance below this: "no_motion"
  double max_yaw_rate_rad_s = 0.1;  ///< |known yaw rate| above this: "turning"
  double default_theta = 0.2;  ///< delta_s / h assumed for the first flow prediction (no speed)
  /// Rectify around the pair's own t_c (true) or the prior's motion direction (false).
  bool rectify_with_pair_direction = true;

  bool isValid(std::string* why) const;
};

class PairMeasurer {
 public:
  PairMeasurer(const CameraModel& camera, const MeasurerOptions& options);
  ~PairMeasurer();
  PairMeasurer(const PairMeasurer&) = delete;
  PairMeasurer& operator=(const PairMeasurer&) = delete;

  /// Measures R_e (and h when motion.speed_known) from two consecutive frames.
  /// R_prior_VtoC and height_prior_m (the current estimate) choose the road region of interest
  /// and predict the disparity; they do not bias the result.
  PairMeasurement measure(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          const Eigen::Matrix3d& R_prior_VtoC, double height_prior_m,
                          PairDiagnostics* diag = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vcalib

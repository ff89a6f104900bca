// Rotation-aware motion of a frame pair: the small camera rotation (3 DoF) and the translation
// direction (2 DoF) from tracks, with the CAN yaw rate as prior (docs/estimator.md, section 2).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/translation.h"

namespace vcalib {

/// Tunables of estimatePairMotion (see docs/estimator.md, "Rotation-aware pairs").
struct PairMotionOptions {
  TranslationOptions translation;  ///< 2-point RANSAC on derotated tracks, sign, conditioning
  bool estimate_rotation = true;   ///< false: the pure-translation model of Miksch et al. 2010
  /// false: the motion direction is taken from the tracks derotated by the prior alone (the
  /// vehicle's yaw rate about the up axis), so body pitch and roll stay in it as zero-mean noise;
  /// the rotation the images give is still estimated (PairMotionResult::omega_seen_c), and the
  /// road stage's derotation takes its tilt (PairMotionResult::road_R_half). On KITTI drive 0013
  /// this ends 0.07-0.17 deg from the true motion direction where the refined rotation ends
  /// 0.23-0.27 (docs/BENCHMARKS.md, "Real drives (KITTI raw)").
  bool refine_rotation = false;
  int passes = 2;             ///< derotate -> RANSAC -> joint refinement, repeated
  int refine_iterations = 6;  ///< Gauss-Newton steps per pass
  /// Prior on the rotation about the vehicle's up axis: the CAN yaw rate times the interval,
  /// with this 1-sigma rate error (rad/s, times the interval per pair): yaw-rate noise and a few
  /// tens of ms of time offset in a changing curve.
  double prior_yaw_rate_sigma_rad_s = 0.02;
  /// Zero-mean prior on the rotation about the other two axes (body pitch and roll), as a 1-sigma
  /// rate (rad/s, times the interval): real cars reach ~1 deg/s RMS with bursts to 4 deg/s
  /// (KITTI OXTS), so it only holds back what the tracks cannot tell from a translation.
  double prior_tilt_rate_sigma_rad_s = 0.05;
  double robust_scale_px = 1.0;     ///< Cauchy scale of the Sampson residuals, px
  double max_rotation_rad = 0.035;  ///< a larger rotation between two frames: "rotation_too_large"

  bool isValid(std::string* why) const;
};

/// Result of estimatePairMotion.
struct PairMotionResult {
  bool ok = false;
  std::string rejection;  ///< snake_case reason when !ok
  /// Rotation vector the pair is derotated by: M_cur = Exp(omega_c) M_prev + s t (camera
  /// coordinates).
  Eigen::Vector3d omega_c = Eigen::Vector3d::Zero();
  /// The rotation the tracks give (the refinement's result): omega_c, or with refine_rotation off
  /// the rotation measured beside the prior's; empty for the pure-translation model, or when the
  /// refinement failed where the prior's derotation did not.
  std::optional<Eigen::Vector3d> omega_seen_c;
  /// The rotation of the tracks alone: the same refinement continued from omega_seen_c without
  /// the CAN prior. Its timing is the images' own (omega_seen_c follows the CAN yaw rate's by
  /// ~40%: a 58 ms late yaw rate on KITTI 0013 measured 37 ms with it, 51 ms with this), at a
  /// somewhat larger per-pair scatter; what the camera-to-CAN time offset is measured from.
  /// Empty where omega_seen_c is, or when that refinement fails.
  std::optional<Eigen::Vector3d> omega_tracks_c;
  /// Exp(omega_c / 2): rays of the previous frame map to the mid frame by R_half, rays of the
  /// current frame by R_half^T; between the two derotated frames the motion is a translation.
  Eigen::Matrix3d R_half = Eigen::Matrix3d::Identity();
  /// Unit motion direction in the mid frame (Miksch et al. 2010 eq. 15 sign), inliers and residuals
  /// of the pure-translation fit of the derotated tracks.
  TranslationResult translation;
  /// What the road stage derotates by, and the motion direction under that derotation: R_half and
  /// translation.t_c, or with refine_rotation off Exp(omega_road / 2), omega_road being the tilt
  /// of omega_seen_c with the prior's yaw, and the tracks' direction refitted under it (body pitch
  /// left in the road's disparities would scatter the height by ~3x on KITTI 0013).
  Eigen::Matrix3d road_R_half = Eigen::Matrix3d::Identity();
  Eigen::Vector3d road_t_c = Eigen::Vector3d::Zero();
};

/// Rotation vector `omega` with Exp(omega) = R (for |angle| < pi).
Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R);
/// Exp of a rotation vector (Rodrigues).
Eigen::Matrix3d rotationExp(const Eigen::Vector3d& omega);

/// Sampson distance (normalised units) of m -> m_cur under M_cur = R M + s t, i.e. the essential
/// matrix [t]x R; +inf when degenerate.
double epipolarSampsonError(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                            const Eigen::Vector2d& m, const Eigen::Vector2d& m_cur);

/// Estimates the pair's rotation and translation direction from correspondences m_prev[i] ->
/// m_cur[i] (undistorted normalised coordinates). omega_prior_c: the rotation the CAN yaw rate
/// predicts (camera coordinates); up_c: the vehicle's up axis in the camera (for the prior's
/// yaw/tilt split); dt_s: the pair's interval (scales the prior); t_hint breaks a sign tie as
/// in estimateTranslation.
PairMotionResult estimatePairMotion(const std::vector<Eigen::Vector2d>& m_prev,
                                    const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                    const Eigen::Vector3d& omega_prior_c,
                                    const Eigen::Vector3d& up_c, double dt_s,
                                    const Eigen::Vector3d& t_hint,
                                    const PairMotionOptions& options);

}  // namespace vcalib

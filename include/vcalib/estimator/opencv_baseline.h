// Stock-OpenCV comparison estimator: essential matrix + road homography, accumulated by a median.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "vcalib/estimator/calibrator.h"

namespace vcalib {

/// Tunables of the OpenCV baseline (benchmark only).
struct OpenCvBaselineOptions {
  int max_corners = 400;                    ///< cv::goodFeaturesToTrack
  double corner_quality = 0.01;             ///< cv::goodFeaturesToTrack qualityLevel
  double corner_min_distance_px = 8;        ///< cv::goodFeaturesToTrack minDistance
  int lk_window_px = 21;                    ///< cv::calcOpticalFlowPyrLK window
  int lk_levels = 3;                        ///< pyramid levels
  double essential_threshold_px = 1.0;      ///< cv::findEssentialMat RANSAC threshold
  double homography_threshold_px = 2.0;     ///< cv::findHomography RANSAC threshold
  double road_min_below_horizon_deg = 3.0;  ///< road points: ray this far below the horizon
  double road_max_distance_m = 30.0;        ///< and hitting the road closer than this
  int min_points = 12;                      ///< fewer tracks or road points: rejected

  bool isValid(std::string* why) const;
};

/// The baseline: per pair cv::goodFeaturesToTrack + cv::calcOpticalFlowPyrLK, cv::findEssentialMat
/// + cv::recoverPose for the motion direction, cv::findHomography on the road points (below the
/// horizon of the current estimate) + cv::decomposeHomographyMat (the solution whose normal is
/// closest to the estimate's), R_e from motion direction + road normal; the running per-component
/// median of all measurements is the estimate.
class OpenCvBaseline final : public PairCalibrator {
 public:
  OpenCvBaseline(const CameraModel& camera, const Mounting& nominal,
                 const CalibratorOptions& options, const OpenCvBaselineOptions& baseline = {});

  const Calibration& feed(const Frame& prev, const Frame& cur, const PairMotion& motion,
                          PairDiagnostics* diag = nullptr) override;
  const Calibration& calibration() const override { return calibration_; }
  CalibratorState state() const override;
  /// Not supported by the baseline: always false.
  bool restore(const CalibratorState& state, std::string* why) override;

 private:
  bool measure(const Frame& prev, const Frame& cur, const PairMotion& motion, Eigen::Matrix3d* R,
               double* height_m, std::string* rejection);
  void publish(int64_t t_ns);

  CameraModel camera_;
  Mounting nominal_;
  Eigen::Matrix3d R_nominal_;
  CalibratorOptions options_;
  OpenCvBaselineOptions baseline_;
  std::vector<Eigen::Vector3d> psi_;
  std::vector<double> heights_;
  Calibration calibration_;
};

}  // namespace vcalib

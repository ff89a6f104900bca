// Stock-OpenCV comparison estimator (see opencv_baseline.h); a benchmark baseline only.
#include "vcalib/estimator/opencv_baseline.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vcalib/estimator/calibrator_core.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

Eigen::Vector3d toEigen(const cv::Mat& m) {
  return {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
}

}  // namespace

bool OpenCvBaselineOptions::isValid(std::string* why) const {
  if (max_corners < 8) return fail(why, "baseline max_corners must be >= 8");
  if (!(corner_quality > 0 && corner_quality < 1))
    return fail(why, "baseline corner_quality must be in (0, 1)");
  if (!(corner_min_distance_px >= 1)) return fail(why, "baseline corner_min_distance_px >= 1");
  if (lk_window_px < 5 || lk_levels < 0) return fail(why, "baseline LK window >= 5, levels >= 0");
  if (!(essential_threshold_px > 0 && homography_threshold_px > 0))
    return fail(why, "baseline RANSAC thresholds must be positive");
  if (!(road_min_below_horizon_deg > 0 && road_min_below_horizon_deg < 90 &&
        road_max_distance_m > 0))
    return fail(why, "baseline road region must be below the horizon and bounded");
  if (min_points < 8) return fail(why, "baseline min_points must be >= 8");
  return true;
}

OpenCvBaseline::OpenCvBaseline(const CameraModel& camera, const Mounting& nominal,
                               const CalibratorOptions& options,
                               const OpenCvBaselineOptions& baseline)
    : camera_(camera),
      nominal_(nominal),
      R_nominal_(rotationFromMounting(nominal.angles)),
      options_(options),
      baseline_(baseline) {
  publish(0);
}

bool OpenCvBaseline::measure(const Frame& prev, const Frame& cur, const PairMotion& motion,
                             Eigen::Matrix3d* R_out, double* height_out, std::string* rejection) {
  auto reject = [&](const char* reason) {
    *rejection = reason;
    return false;
  };
  if (prev.gray.empty() || cur.gray.empty() || prev.gray.type() != CV_8UC1 ||
      cur.gray.size() != prev.gray.size())
    return reject("bad_frame");
  std::vector<cv::Point2f> p0, p1;
  cv::goodFeaturesToTrack(prev.gray, p0, baseline_.max_corners, baseline_.corner_quality,
                          baseline_.corner_min_distance_px);
  if (static_cast<int>(p0.size()) < baseline_.min_points) return reject("too_few_tracks");
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(prev.gray, cur.gray, p0, p1, status, err,
                           cv::Size(baseline_.lk_window_px, baseline_.lk_window_px),
                           baseline_.lk_levels);
  std::vector<cv::Point2d> q0, q1;
  for (size_t i = 0; i < p0.size(); ++i)
    if (status[i]) {
      q0.push_back(p0[i]);
      q1.push_back(p1[i]);
    }
  if (static_cast<int>(q0.size()) < baseline_.min_points) return reject("too_few_tracks");
  std::vector<cv::Point2d> n0, n1;
  cv::undistortPoints(q0, n0, camera_.K(), camera_.distCoeffs());
  cv::undistortPoints(q1, n1, camera_.K(), camera_.distCoeffs());

  cv::Mat mask;
  cv::Mat E = cv::findEssentialMat(n0, n1, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999,
                                   baseline_.essential_threshold_px / camera_.fx, mask);
  if (E.rows < 3 || E.cols != 3) return reject("epipolar_degenerate");
  cv::Mat R, t;
  const int good = cv::recoverPose(E.rowRange(0, 3), n0, n1, R, t, 1.0, cv::Point2d(0, 0), mask);
  if (good < baseline_.min_points) return reject("epipolar_degenerate");
  const Eigen::Vector3d t_c = toEigen(t).normalized();  // x1 = R x0 + t: paper eq. 15 sign

  // Road points: epipolar inliers whose ray, under the current estimate, hits the road nearby.
  const Eigen::Vector3d up_C = calibration_.R_VtoC.col(2);
  const double h = calibration_.height_m.value_or(nominal_.height_m);
  const double min_sin = std::sin(baseline_.road_min_below_horizon_deg * kDeg);
  std::vector<cv::Point2d> r0, r1;
  for (size_t i = 0; i < n0.size(); ++i) {
    if (!mask.at<uchar>(static_cast<int>(i))) continue;
    const Eigen::Vector3d ray = Eigen::Vector3d(n0[i].x, n0[i].y, 1.0).normalized();
    const double sin_below = -ray.dot(up_C);
    if (sin_below < min_sin || h / sin_below > baseline_.road_max_distance_m) continue;
    r0.push_back(n0[i]);
    r1.push_back(n1[i]);
  }
  if (static_cast<int>(r0.size()) < baseline_.min_points) return reject("too_few_road_features");
  const cv::Mat H =
      cv::findHomography(r0, r1, cv::RANSAC, baseline_.homography_threshold_px / camera_.fx);
  if (H.empty()) return reject("homography_failed");
  std::vector<cv::Mat> Rs, ts, ns;
  const int solutions = cv::decomposeHomographyMat(H, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns);
  int best = -1;
  double best_dot = -2.0;
  for (int i = 0; i < solutions; ++i) {
    const double d = toEigen(ns[static_cast<size_t>(i)]).normalized().dot(-up_C);
    if (d > best_dot) {
      best_dot = d;
      best = i;
    }
  }
  if (best < 0) return reject("homography_failed");
  const Eigen::Vector3d r1_C = -t_c;
  Eigen::Vector3d r3_C = -toEigen(ns[static_cast<size_t>(best)]).normalized();
  r3_C = r3_C - r3_C.dot(r1_C) * r1_C;
  if (r3_C.norm() < 1e-6) return reject("rotation_degenerate");
  r3_C.normalize();
  Eigen::Matrix3d R_e;
  R_e.col(0) = r1_C;
  R_e.col(1) = r3_C.cross(r1_C);
  R_e.col(2) = r3_C;
  if (!R_e.allFinite()) return reject("rotation_degenerate");
  *R_out = R_e;
  const double theta = toEigen(ts[static_cast<size_t>(best)]).norm();
  *height_out = motion.speed_known && theta > 1e-9 ? motion.distance_m / theta : 0.0;
  return true;
}

const Calibration& OpenCvBaseline::feed(const Frame& prev, const Frame& cur,
                                        const PairMotion& motion, PairDiagnostics* diag) {
  ++calibration_.frame_pairs_fed;
  Eigen::Matrix3d R;
  double height = 0.0;
  std::string rejection;
  bool ok = false;
  try {  // OpenCV errors stay inside the estimator
    ok = measure(prev, cur, motion, &R, &height, &rejection);
  } catch (const cv::Exception&) {
    rejection = "opencv_error";
  }
  if (diag) {
    *diag = PairDiagnostics{};
    diag->measurement_ok = ok;
    diag->rejection = rejection;
  }
  if (ok) {
    psi_.push_back(rotationCorrection(R_nominal_, R, nominal_.angles.yaw_deg));
    if (height > 0.0) heights_.push_back(height);
  } else {
    ++calibration_.rejections[rejection];
  }
  publish(cur.t_ns);
  return calibration_;
}

void OpenCvBaseline::publish(int64_t t_ns) {
  Calibration& c = calibration_;
  c.t_ns = t_ns;
  const auto n = static_cast<int64_t>(psi_.size());
  c.measurements = n;
  c.status = n == 0 ? CalibrationStatus::kUncalibrated
                    : (n < options_.min_measurements ? CalibrationStatus::kCalibrating
                                                     : CalibrationStatus::kCalibrated);
  c.progress_pct = std::min(100.0, 100.0 * static_cast<double>(n) / options_.min_measurements);
  Eigen::Vector3d psi = Eigen::Vector3d::Zero(), mad = Eigen::Vector3d::Zero();
  if (n > 0) {
    std::vector<double> v(psi_.size());
    for (int d = 0; d < 3; ++d) {
      for (size_t i = 0; i < psi_.size(); ++i) v[i] = psi_[i](d);
      psi(d) = median(v);
      for (double& x : v) x = std::abs(x - psi(d));
      mad(d) = 1.4826 * median(v);
    }
  }
  c.R_VtoC = applyRotationCorrection(R_nominal_, psi, nominal_.angles.yaw_deg);
  c.q_VtoC = Eigen::Quaterniond(c.R_VtoC).normalized();
  c.mount = mountingFromRotation(c.R_VtoC);
  c.t_c = -c.R_VtoC.col(0);
  c.spread_deg = Eigen::Vector3d(mad(2), mad(1), mad(0)) / kDeg;
  if (heights_.empty()) {
    c.height_m.reset();
  } else {
    c.height_m = median(heights_);
  }
}

CalibratorState OpenCvBaseline::state() const {
  CalibratorState s;
  s.status = calibration_.status;
  s.measurements = calibration_.measurements;
  s.rotvec_est = rotationCorrection(R_nominal_, calibration_.R_VtoC, nominal_.angles.yaw_deg);
  s.spread_deg = calibration_.spread_deg;
  s.height_known = calibration_.height_m.has_value();
  s.height_est_m = calibration_.height_m.value_or(0.0);
  return s;
}

bool OpenCvBaseline::restore(const CalibratorState&, std::string* why) {
  return fail(why, "the OpenCV baseline does not restore states");
}

std::unique_ptr<PairCalibrator> makeOpenCvBaseline(const CameraModel& camera,
                                                   const Mounting& nominal,
                                                   const CalibratorOptions& options) {
  if (!camera.isValid(nullptr) || !options.isValid(nullptr) || !(nominal.height_m > 0.0))
    return nullptr;
  return std::make_unique<OpenCvBaseline>(camera, nominal, options);
}

}  // namespace vcalib

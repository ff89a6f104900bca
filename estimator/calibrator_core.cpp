// CalibratorCore: filters, drift detection and status of the calibrator (see calibrator_core.h).
#include "vcalib/estimator/calibrator_core.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr size_t kMaxRecent = 4096;    // memory bound of the drift buffer, whatever the frame rate
constexpr size_t kDeviationRing = 64;  // IEKF: latest deviations kept to restart after a drift
constexpr double kCusumClip = 1.5;     // IEKF drift: most one pair adds to a CUSUM, in sigmas
constexpr size_t kDriftConfirmPairs = 20;  // IEKF drift: fewest deviations a decision's median has

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

Eigen::Matrix3d headingFrame(double yaw_deg) {
  return Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

bool isRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

// Spread of psi (x longitudinal, y lateral, z up; rad) as yaw, pitch, roll in degrees.
Eigen::Vector3d spreadYprDeg(const Eigen::VectorXd& psi_spread) {
  return Eigen::Vector3d(psi_spread(2), psi_spread(1), psi_spread(0)) / kDeg;
}

// The body rolls outward in a curve by phi = g a_lat (left side up in a left curve) on its
// suspension: the road-based frame measured is the body's turned by -phi about its forward axis,
// R_meas = R_e Rx(-phi). Undone when the gradient is configured and a_lat known.
Eigen::Matrix3d correctBodyRoll(const Eigen::Matrix3d& R_VtoC,
                                const std::optional<double>& lateral_accel_m_s2,
                                double gradient_deg_per_m_s2) {
  if (gradient_deg_per_m_s2 == 0.0 || !lateral_accel_m_s2 || !std::isfinite(*lateral_accel_m_s2))
    return R_VtoC;
  const double phi = gradient_deg_per_m_s2 * kDeg * *lateral_accel_m_s2;
  return R_VtoC * Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

// Covariance of (yaw, pitch, roll (deg), h (m)) of the published mounting from the filter's
// covariance of (psi (rad), h), through the numeric Jacobian of the mounting angles.
Eigen::Matrix4d mountCovariance(const Eigen::Matrix3d& R_nominal, double nominal_yaw_deg,
                                const Eigen::Vector3d& psi, const Eigen::Matrix4d& P) {
  auto angles = [&](const Eigen::Vector3d& p) {
    const MountingAngles a =
        mountingFromRotation(applyRotationCorrection(R_nominal, p, nominal_yaw_deg));
    return Eigen::Vector3d(a.yaw_deg, a.pitch_deg, a.roll_deg);
  };
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  constexpr double eps = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = eps;
    J.block<3, 1>(0, k) = (angles(psi + d) - angles(psi - d)) / (2.0 * eps);
  }
  J(3, 3) = 1.0;
  return J * P * J.transpose();
}

}  // namespace

bool validateCalibratorTunables(const CalibratorOptions& o, std::string* why) {
  if (!(o.max_rotation_from_nominal_deg > 0.0 && o.max_rotation_from_nominal_deg < 90.0))
    return fail(why, "max_rotation_from_nominal_deg must be in (0, 90)");
  if (!(o.max_height_error_frac > 0.0 && o.max_height_error_frac < 1.0))
    return fail(why, "max_height_error_frac must be in (0, 1)");
  if (!(o.invalid_hysteresis_deg >= 0.0 &&
        o.invalid_hysteresis_deg < o.max_rotation_from_nominal_deg))
    return fail(why, "invalid_hysteresis_deg must be in [0, max_rotation_from_nominal_deg)");
  if (!(o.invalid_height_hysteresis_frac >= 0.0 &&
        o.invalid_height_hysteresis_frac < o.max_height_error_frac))
    return fail(why, "invalid_height_hysteresis_frac must be in [0, max_height_error_frac)");
  if (o.min_measurements < 1) return fail(why, "min_measurements must be >= 1");
  if (!(o.max_spread_deg > 0.0)) return fail(why, "max_spread_deg must be positive");
  if (!(o.drift_threshold_deg > 0.0)) return fail(why, "drift_threshold_deg must be positive");
  if (!(o.drift_min_duration_s >= 0.0 && o.drift_min_duration_s < 3600.0))
    return fail(why, "drift_min_duration_s must be in [0, 3600)");
  if (!(o.drift_window_s > 0.0 && o.drift_window_s < 3600.0))
    return fail(why, "drift_window_s must be in (0, 3600)");
  if (o.drift_min_samples < 1) return fail(why, "drift_min_samples must be >= 1");
  if (!(o.drift_height_threshold_frac > 0.0))
    return fail(why, "drift_height_threshold_frac must be positive");
  if (o.recalibration_min_measurements < 1)
    return fail(why, "recalibration_min_measurements must be >= 1");
  if (!(o.rotation_window_min_deg > 0.0 && o.rotation_window_max_deg >= o.rotation_window_min_deg &&
        o.rotation_window_max_deg <= 45.0))
    return fail(why, "rotation_window_min_deg/max_deg must satisfy 0 < min <= max <= 45");
  if (!(o.height_window_min_frac > 0.0 && o.height_window_max_frac >= o.height_window_min_frac &&
        o.height_window_max_frac <= 1.0))
    return fail(why, "height_window_min_frac/max_frac must satisfy 0 < min <= max <= 1");
  if (!std::isnan(o.nominal_lever_arm_x_m) && !(std::abs(o.nominal_lever_arm_x_m) <= 10.0))
    return fail(why, "nominal_lever_arm_x_m must be in [-10, 10] m (or NaN: unknown)");
  if (!(std::abs(o.roll_gradient_deg_per_m_s2) <= 5.0))
    return fail(why, "roll_gradient_deg_per_m_s2 must be in [-5, 5] deg per m/s^2");
  if (!(o.roll_gradient_std_deg_per_m_s2 >= 0.0 && o.roll_gradient_std_deg_per_m_s2 <= 5.0))
    return fail(why, "roll_gradient_std_deg_per_m_s2 must be in [0, 5] deg per m/s^2");
  if (!(o.calibrated_bound_deg > 0.0 && o.calibrated_height_bound_frac > 0.0))
    return fail(why, "calibrated_bound_deg and calibrated_height_bound_frac must be positive");
  if (!(o.drift_cusum_threshold > 0.0)) return fail(why, "drift_cusum_threshold must be positive");
  std::string inner;
  if (!o.iekf.isValid(&inner)) return fail(why, inner);
  if (!rotationFilterOptions(o).isValid(&inner)) return fail(why, "filter_*: " + inner);
  if (!o.lever_arm.isValid(&inner)) return fail(why, "lever_arm: " + inner);
  return true;
}

RobustFilterOptions rotationFilterOptions(const CalibratorOptions& o) {
  RobustFilterOptions f;
  f.accept_fraction = o.filter_accept_fraction;
  f.window_gain = o.filter_window_gain;
  f.min_gain = o.filter_min_gain;
  f.average_window_scale = o.filter_average_window_scale;
  f.bootstrap_count = o.filter_bootstrap_count;
  f.min_window = o.rotation_window_min_deg * kDeg;
  f.max_window = o.rotation_window_max_deg * kDeg;
  return f;
}

RobustFilterOptions heightFilterOptions(const CalibratorOptions& o, double nominal_height_m) {
  RobustFilterOptions f = rotationFilterOptions(o);
  f.min_window = o.height_window_min_frac * nominal_height_m;
  f.max_window = o.height_window_max_frac * nominal_height_m;
  return f;
}

Eigen::Vector3d rotationCorrection(const Eigen::Matrix3d& R_nominal_VtoC,
                                   const Eigen::Matrix3d& R_VtoC, double nominal_yaw_deg) {
  // Camera axes in VCS are R^T: Exp(H psi) = R^T R_nominal.
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(R_VtoC.transpose() * R_nominal_VtoC));
  return headingFrame(nominal_yaw_deg).transpose() * (aa.angle() * aa.axis());
}

Eigen::Matrix3d applyRotationCorrection(const Eigen::Matrix3d& R_nominal_VtoC,
                                        const Eigen::Vector3d& psi, double nominal_yaw_deg) {
  const Eigen::Vector3d phi = headingFrame(nominal_yaw_deg) * psi;
  const double angle = phi.norm();
  const Eigen::Matrix3d E = angle > 0.0 ? Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix()
                                        : Eigen::Matrix3d::Identity();
  return R_nominal_VtoC * E.transpose();
}

CalibratorCore::CalibratorCore(const Mounting& nominal, const CalibratorOptions& options)
    : nominal_(nominal),
      R_nominal_(rotationFromMounting(nominal.angles)),
      options_(options),
      rotation_filter_(3, rotationFilterOptions(options)),
      height_filter_(1, heightFilterOptions(options, nominal.height_m)),
      lever_arm_(options.lever_arm),
      use_iekf_(options.filter == CalibratorOptions::Filter::kIekf),
      iekf_(options.iekf, R_nominal_, nominal.angles.yaw_deg, nominal.height_m) {
  deviations_.reserve(kDeviationRing);
  scratch_.reserve(kDeviationRing);
  publish(0);
}

void CalibratorCore::feedLeverArm(const PairMeasurement& m) {
  if (!m.curvature_1_m || !std::isfinite(*m.curvature_1_m)) return;
  // The measured motion direction in the nominal vehicle frame, and its yaw.
  const Eigen::Vector3d v = R_nominal_.transpose() * m.R_VtoC.col(0);
  lever_arm_.update({*m.curvature_1_m, std::atan2(v.y(), v.x())});
  calibration_.lever_arm = lever_arm_.estimate();
}

Eigen::Matrix3d CalibratorCore::correctLeverArm(const PairMeasurement& m) const {
  if (!m.curvature_1_m || !std::isfinite(*m.curvature_1_m)) return m.R_VtoC;
  const double k = *m.curvature_1_m;
  const double x = calibration_.lever_arm.status == ObservedStatus::kKnown
                       ? calibration_.lever_arm.x_m
                       : options_.nominal_lever_arm_x_m;
  if (!std::isfinite(x)) return m.R_VtoC;
  // The measured frame is the vehicle's turned by phi about its up axis: R_meas = R_e Rz(phi).
  const double phi = std::atan(x * k);
  return m.R_VtoC * Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double CalibratorCore::leverArmStdM() const {
  // The fit's once known; else 0.5 m for a configured one, 2 m for none (curves uncorrected).
  const LeverArmEstimate& a = calibration_.lever_arm;
  if (a.status == ObservedStatus::kKnown) return a.std_m;
  return std::isfinite(options_.nominal_lever_arm_x_m) ? 0.5 : 2.0;
}

double CalibratorCore::heightPrior() const {
  if (use_iekf_)
    return iekf_.initialized() && iekf_.heightKnown() ? iekf_.heightM() : nominal_.height_m;
  return height_filter_.initialized() ? height_filter_.estimate()(0) : nominal_.height_m;
}

const Calibration& CalibratorCore::reject(int64_t t_ns, const std::string& reason) {
  ++calibration_.frame_pairs_fed;
  ++calibration_.rejections[reason.empty() ? "unspecified" : reason];
  publish(t_ns);
  return calibration_;
}

void CalibratorCore::setPairRotation(const PairMeasurement& m) {
  // The pair's rotation is known from the epipolar stage on, also when a later stage failed.
  PairRotation& pr = calibration_.pair_rotation;
  pr.valid = m.rate_v_rad_s && m.rate_v_rad_s->allFinite();
  pr.t0_ns = m.t0_ns;
  pr.t1_ns = m.t1_ns;
  pr.rate_v_rad_s = pr.valid ? *m.rate_v_rad_s : Eigen::Vector3d::Zero();
}

const Calibration& CalibratorCore::observeCurve(const PairMeasurement& m) {
  setPairRotation(m);
  if (m.ok && isRotation(m.R_VtoC)) feedLeverArm(m);
  return calibration_;
}

const Calibration& CalibratorCore::update(int64_t t_ns, const PairMeasurement& m) {
  setPairRotation(m);
  if (!m.ok) return reject(t_ns, m.rejection);
  if (!isRotation(m.R_VtoC)) return reject(t_ns, "invalid_measurement");
  ++calibration_.frame_pairs_fed;

  feedLeverArm(m);
  const Eigen::Matrix3d R_e = correctBodyRoll(correctLeverArm(m), m.lateral_accel_m_s2,
                                              options_.roll_gradient_deg_per_m_s2);
  const Eigen::Vector3d psi = rotationCorrection(R_nominal_, R_e, nominal_.angles.yaw_deg);
  if (use_iekf_) {
    updateIekf(t_ns, m, psi, R_e);
    return calibration_;
  }
  Recent recent{t_ns, psi, std::nullopt,
                rotation_filter_.initialized() ? Eigen::Vector3d(rotation_filter_.estimate()) : psi,
                height_filter_.initialized() ? std::optional<double>(height_filter_.estimate()(0))
                                             : std::nullopt};
  std::vector<RobustFilter::Verdict> verdicts;
  rotation_filter_.update(psi, &verdicts);
  if (std::find(verdicts.begin(), verdicts.end(), RobustFilter::Verdict::kRejected) !=
      verdicts.end())
    ++calibration_.rejections["outside_filter_window"];

  if (m.height_m) {
    if (std::isfinite(*m.height_m) && *m.height_m > 0.0) {
      recent.height_m = *m.height_m;
      height_filter_.update(Eigen::VectorXd::Constant(1, *m.height_m), &verdicts);
      if (verdicts[0] == RobustFilter::Verdict::kRejected)
        ++calibration_.rejections["height_outside_filter_window"];
    } else {
      ++calibration_.rejections["invalid_height"];
    }
  }
  if (phase_ == Phase::kUncalibrated) phase_ = Phase::kCalibrating;
  addRecent(recent);
  detectDrift(t_ns);
  updatePhase();
  updateInvalid();
  publish(t_ns);
  return calibration_;
}

void CalibratorCore::updateIekf(int64_t t_ns, const PairMeasurement& m, const Eigen::Vector3d& psi,
                                const Eigen::Matrix3d& R_e) {
  IekfPair pair;
  pair.t_ns = t_ns;
  pair.psi = psi;
  if (m.height_m) {
    if (std::isfinite(*m.height_m) && *m.height_m > 0.0)
      pair.height_m = *m.height_m;
    else
      ++calibration_.rejections["invalid_height"];
  }
  pair.R_corr = R_e.transpose() * m.R_VtoC;  // R_meas = R_e R_corr: lever arm, body roll
  // Their 1-sigma errors in psi: the yaw's k times the lever arm's, about the up axis; the roll's
  // a_lat times the roll gradient's, about the vehicle's forward axis (in the heading frame).
  Eigen::Vector3d e_lever = Eigen::Vector3d::Zero(), e_roll = Eigen::Vector3d::Zero();
  if (m.curvature_1_m && std::isfinite(*m.curvature_1_m))
    e_lever(2) = *m.curvature_1_m * leverArmStdM();
  if (m.lateral_accel_m_s2 && std::isfinite(*m.lateral_accel_m_s2))
    e_roll = *m.lateral_accel_m_s2 * options_.roll_gradient_std_deg_per_m_s2 * kDeg *
             headingFrame(nominal_.angles.yaw_deg).transpose().col(0);
  pair.corr_cov = e_lever * e_lever.transpose() + e_roll * e_roll.transpose();
  pair.features = &m.features;
  const bool was_running = iekf_.initialized();
  const Eigen::Matrix3d P_before = iekf_.covariance().topLeftCorner<3, 3>();
  const IekfFilter::Result r = iekf_.update(pair);
  // One lever arm and one roll gradient turn every curve pair alike: their error in the estimate
  // is the gain-weighted sum of the pairs' (a Schmidt consider term, s+ = (I - K) s- + K e with
  // I - K = P+ P-^-1 for psi), not an average that shrinks. Published on top of P (publish()).
  if (r.verdict == IekfFilter::Verdict::kAccepted && was_running) {
    const Eigen::LDLT<Eigen::Matrix3d> prior(P_before);
    if (prior.info() == Eigen::Success) {
      const Eigen::Matrix3d keep =
          iekf_.covariance().topLeftCorner<3, 3>() * prior.solve(Eigen::Matrix3d::Identity());
      const Eigen::Matrix3d gain = Eigen::Matrix3d::Identity() - keep;
      consider_lever_ = keep * consider_lever_ + gain * e_lever;
      consider_roll_ = keep * consider_roll_ + gain * e_roll;
    }
  } else if (!iekf_.initialized()) {
    consider_lever_.setZero();
    consider_roll_.setZero();
  }
  switch (r.verdict) {
    case IekfFilter::Verdict::kBootstrapping:
      if (iekf_.initialized()) iekf_accepted_ = options_.iekf.bootstrap_count;
      break;
    case IekfFilter::Verdict::kAccepted:
      ++iekf_accepted_;
      break;
    case IekfFilter::Verdict::kRejected:
      ++calibration_.rejections[r.reason];
      break;
    case IekfFilter::Verdict::kReset:  // the filter broke (numerics): start over, say so
      ++calibration_.rejections[r.reason];
      iekf_accepted_ = 0;
      accepted_at_reinit_ = 0;
      phase_ = Phase::kUncalibrated;
      break;
  }
  if (phase_ == Phase::kUncalibrated && r.verdict != IekfFilter::Verdict::kReset)
    phase_ = Phase::kCalibrating;
  // The deviation's sigma includes the curve corrections' uncertainty (corr_cov).
  if (r.verdict == IekfFilter::Verdict::kAccepted || r.reason == "filter_innovation_gate")
    detectDriftIekf(r);
  updatePhase();
  updateInvalid();
  publish(t_ns);
}

void CalibratorCore::detectDriftIekf(const IekfFilter::Result& r) {
  if (deviations_.size() < kDeviationRing)
    deviations_.push_back(r.deviation);
  else
    deviations_[deviations_next_++ % kDeviationRing] = r.deviation;
  const std::optional<int64_t> last = last_deviation_t_ns_;
  last_deviation_t_ns_ = calibration_.t_ns;
  if (phase_ != Phase::kCalibrated) {
    cusum_hi_.setZero();
    cusum_lo_.setZero();
    return;
  }
  // Consecutive pairs share the body nuisance (correlation rho): the CUSUM's sigma is that of
  // the AR(1) mean, sigma sqrt((1 + rho) / (1 - rho)).
  const double dt = last ? 1e-9 * static_cast<double>(calibration_.t_ns - *last) : 1e3;
  const Eigen::Vector4d tau = iekf_.bodyTimeConstantS();
  Eigen::Vector4d half_threshold;  // half the drift threshold per axis (rad, and a fraction)
  half_threshold << Eigen::Vector3d::Constant(0.5 * options_.drift_threshold_deg * kDeg),
      0.5 * options_.drift_height_threshold_frac;
  std::array<bool, 4> alarm{};
  int window = 0;
  for (int k = 0; k < 4; ++k) {
    if (k == 3 && !r.height_observed) continue;
    const double rho = tau(k) > 0.0 && dt > 0.0 ? std::min(std::exp(-dt / tau(k)), 0.99) : 0.0;
    const double sigma = r.deviation_sigma(k) * std::sqrt((1.0 + rho) / (1.0 - rho));
    const double kappa = half_threshold(k) / sigma;
    // One outlier adds at most kCusumClip (a decision needs threshold / clip of them).
    const double u = std::clamp(r.deviation(k) / sigma, -kappa - kCusumClip, kappa + kCusumClip);
    cusum_hi_(k) = std::max(0.0, cusum_hi_(k) + u - kappa);
    cusum_lo_(k) = std::max(0.0, cusum_lo_(k) - u - kappa);
    cusum_hi_n_(k) = cusum_hi_(k) > 0.0 ? cusum_hi_n_(k) + 1 : 0;
    cusum_lo_n_(k) = cusum_lo_(k) > 0.0 ? cusum_lo_n_(k) + 1 : 0;
    for (const auto& [sum, n] :
         {std::pair(cusum_hi_(k), cusum_hi_n_(k)), std::pair(cusum_lo_(k), cusum_lo_n_(k))}) {
      if (sum <= options_.drift_cusum_threshold) continue;
      alarm[static_cast<size_t>(k)] = true;
      window = std::max(window, n);
    }
  }
  if (std::none_of(alarm.begin(), alarm.end(), [](bool a) { return a; })) return;
  // The median of the newest deviations (robust: a run of outliers moves the CUSUM, not it).
  auto newestMedian = [&](size_t count) {
    const size_t size = deviations_.size(), n = std::min(std::max<size_t>(count, 1), size);
    const size_t newest = (deviations_next_ + size - 1) % size;
    Eigen::Vector4d med;
    for (int k = 0; k < 4; ++k) {
      scratch_.clear();
      for (size_t i = 0; i < n; ++i) scratch_.push_back(deviations_[(newest + size - i) % size](k));
      med(k) = median(scratch_);
    }
    return med;
  };
  // Confirmed only when the median of at least kDriftConfirmPairs newest deviations is beyond half
  // the threshold on an alarming axis: a CUSUM driven up by a run of outliers falls back to zero.
  const Eigen::Vector4d confirm =
      newestMedian(std::max<size_t>(static_cast<size_t>(window), kDriftConfirmPairs));
  bool confirmed = false;
  for (int k = 0; k < 4; ++k)
    confirmed =
        confirmed || (alarm[static_cast<size_t>(k)] && std::abs(confirm(k)) >= half_threshold(k));
  if (!confirmed) {
    for (int k = 0; k < 4; ++k)
      if (alarm[static_cast<size_t>(k)]) cusum_hi_(k) = cusum_lo_(k) = 0.0;
    return;
  }
  // Restart at the median of the deviations since the CUSUM started rising.
  const Eigen::Vector4d med = newestMedian(static_cast<size_t>(window));
  const double h = iekf_.heightM() * (iekf_.heightKnown() ? 1.0 + med(3) : 1.0);
  iekf_.restartAt(iekf_.psi() + med.head<3>(), h);
  lever_arm_.reset();  // a remount moves the fit's yaw offset
  calibration_.lever_arm = lever_arm_.estimate();
  accepted_at_reinit_ = iekf_accepted_;
  ++calibration_.rejections["drift_detected"];
  phase_ = Phase::kRecalibrating;
  cusum_hi_.setZero();
  cusum_lo_.setZero();
}

void CalibratorCore::addRecent(const Recent& r) {
  if (!recent_.empty() && r.t_ns < recent_.back().t_ns) {  // clock went back: start over
    recent_.clear();
    drift_since_ns_.reset();
  }
  recent_.push_back(r);
  // The window spans drift_window_s but holds at least drift_min_samples measurements, so that a
  // slow computer or heavy gating (a few measurements per second) still gets drift decisions.
  const auto window_ns = static_cast<int64_t>(options_.drift_window_s * 1e9);
  const auto min_samples = static_cast<size_t>(options_.drift_min_samples);
  while (recent_.size() > kMaxRecent ||
         (recent_.size() > min_samples && recent_.front().t_ns < r.t_ns - window_ns))
    recent_.pop_front();
}

void CalibratorCore::detectDrift(int64_t t_ns) {
  if (phase_ != Phase::kCalibrated ||
      static_cast<int>(recent_.size()) < options_.drift_min_samples) {
    drift_since_ns_.reset();
    return;
  }
  std::vector<double> values;
  values.reserve(recent_.size());
  Eigen::Vector3d recent_psi;
  for (int d = 0; d < 3; ++d) {
    values.clear();
    for (const Recent& r : recent_) values.push_back(r.psi(d));
    recent_psi(d) = median(values);
  }
  values.clear();
  for (const Recent& r : recent_)
    if (r.height_m) values.push_back(*r.height_m);
  std::optional<double> recent_height;
  if (static_cast<int>(values.size()) >= options_.drift_min_samples) recent_height = median(values);

  // Compare with the estimate from before the window (held from the start of the disagreement
  // on): the median turns only when half the window has seen a step, and by then the filter may
  // already have followed most of it.
  const Eigen::Vector3d reference_psi =
      drift_since_ns_ ? drift_reference_psi_ : recent_.front().estimate_psi;
  const std::optional<double> reference_height =
      drift_since_ns_ ? drift_reference_height_m_ : recent_.front().estimate_height_m;
  const bool rotation_drift =
      (recent_psi - reference_psi).norm() > options_.drift_threshold_deg * kDeg;
  const bool height_drift = recent_height && reference_height &&
                            std::abs(*recent_height - *reference_height) >
                                options_.drift_height_threshold_frac * *reference_height;
  if (!rotation_drift && !height_drift) {
    drift_since_ns_.reset();
    return;
  }
  if (!drift_since_ns_) {
    drift_since_ns_ = t_ns;
    drift_since_count_ = 0;
    drift_reference_psi_ = reference_psi;
    drift_reference_height_m_ = reference_height;
  }
  // Confirmed when the disagreement has lasted drift_min_duration_s and drift_min_samples
  // measurements (at low rates a few unlucky outliers can turn a small window's median).
  ++drift_since_count_;
  if (static_cast<double>(t_ns - *drift_since_ns_) < options_.drift_min_duration_s * 1e9 ||
      drift_since_count_ < options_.drift_min_samples)
    return;

  // Drift confirmed: re-initialise from the recent measurements (fast re-convergence).
  std::vector<Eigen::VectorXd> psis, heights;
  for (const Recent& r : recent_) {
    psis.emplace_back(r.psi);
    if (r.height_m) heights.emplace_back(Eigen::VectorXd::Constant(1, *r.height_m));
  }
  rotation_filter_.bootstrapFrom(psis);
  if (!heights.empty()) height_filter_.bootstrapFrom(heights);
  lever_arm_.reset();  // a remount moves the fit's yaw offset
  calibration_.lever_arm = lever_arm_.estimate();
  accepted_at_reinit_ = rotation_filter_.accepted();
  ++calibration_.rejections["drift_detected"];
  phase_ = Phase::kRecalibrating;
  drift_since_ns_.reset();
}

void CalibratorCore::updatePhase() {
  bool spread_ok = false;
  int64_t n = 0;
  if (use_iekf_) {
    // The 95% bound of every rotation axis and of the height (when observed).
    if (!iekf_.initialized()) return;
    const Eigen::Matrix4d C =
        mountCovariance(R_nominal_, nominal_.angles.yaw_deg, iekf_.psi(), iekf_.covariance());
    spread_ok =
        1.96 * C.diagonal().head<3>().cwiseSqrt().maxCoeff() <= options_.calibrated_bound_deg &&
        (!iekf_.heightKnown() ||
         1.96 * std::sqrt(C(3, 3)) <= options_.calibrated_height_bound_frac * iekf_.heightM());
    n = iekf_accepted_;
  } else {
    if (!rotation_filter_.initialized()) return;
    spread_ok = rotation_filter_.spread().maxCoeff() <= options_.max_spread_deg * kDeg;
    n = rotation_filter_.accepted();
  }
  const bool converged =
      spread_ok && ((phase_ == Phase::kCalibrating && n >= options_.min_measurements) ||
                    (phase_ == Phase::kRecalibrating &&
                     n - accepted_at_reinit_ >= options_.recalibration_min_measurements));
  if (!converged) return;
  phase_ = Phase::kCalibrated;
  // The drift window starts afresh: its measurements were compared with a converging estimate,
  // which is no reference for drift.
  recent_.clear();
}

void CalibratorCore::updateInvalid() {
  if (use_iekf_ ? !iekf_.initialized() : !rotation_filter_.initialized()) {
    invalid_ = false;
    return;
  }
  const double angle_deg =
      (use_iekf_ ? iekf_.psi() : Eigen::Vector3d(rotation_filter_.estimate())).norm() / kDeg;
  const std::optional<double> height =
      use_iekf_ ? (iekf_.heightKnown() ? std::optional<double>(iekf_.heightM()) : std::nullopt)
      : height_filter_.initialized() ? std::optional<double>(height_filter_.estimate()(0))
                                     : std::nullopt;
  const double height_err =
      height ? std::abs(*height - nominal_.height_m) / nominal_.height_m : 0.0;
  if (!invalid_) {
    invalid_ = angle_deg > options_.max_rotation_from_nominal_deg ||
               height_err > options_.max_height_error_frac;
  } else {
    invalid_ =
        !(angle_deg < options_.max_rotation_from_nominal_deg - options_.invalid_hysteresis_deg &&
          height_err < options_.max_height_error_frac - options_.invalid_height_hysteresis_frac);
  }
}

void CalibratorCore::publish(int64_t t_ns) {
  Calibration& c = calibration_;
  c.t_ns = t_ns;
  switch (phase_) {
    case Phase::kUncalibrated:
      c.status = CalibrationStatus::kUncalibrated;
      break;
    case Phase::kCalibrating:
      c.status = CalibrationStatus::kCalibrating;
      break;
    case Phase::kCalibrated:
      c.status = CalibrationStatus::kCalibrated;
      break;
    case Phase::kRecalibrating:
      c.status = CalibrationStatus::kRecalibrating;
      break;
  }
  if (invalid_) c.status = CalibrationStatus::kInvalid;

  const bool init = use_iekf_ ? iekf_.initialized() : rotation_filter_.initialized();
  const int64_t n = !init ? 0 : use_iekf_ ? iekf_accepted_ : rotation_filter_.accepted();
  const bool recal = phase_ == Phase::kRecalibrating;
  const int64_t needed =
      recal ? options_.recalibration_min_measurements : options_.min_measurements;
  const int64_t have = recal ? n - accepted_at_reinit_ : n;
  if (phase_ == Phase::kCalibrated) {
    c.progress_pct = 100.0;
  } else if (phase_ == Phase::kUncalibrated) {
    c.progress_pct = 0.0;
  } else {  // not yet there: below 100 even when only the spread is missing
    c.progress_pct =
        std::min(99.0, 100.0 * static_cast<double>(have) / static_cast<double>(needed));
  }
  const Eigen::Vector3d psi = !init       ? Eigen::Vector3d::Zero()
                              : use_iekf_ ? iekf_.psi()
                                          : Eigen::Vector3d(rotation_filter_.estimate());
  c.R_VtoC = applyRotationCorrection(R_nominal_, psi, nominal_.angles.yaw_deg);
  c.q_VtoC = Eigen::Quaterniond(c.R_VtoC).normalized();
  c.mount = mountingFromRotation(c.R_VtoC);
  c.t_c = -c.R_VtoC.col(0);  // paper eq. 15 sign: forward motion seen from the camera
  c.measurements = n;
  c.std_deg.setConstant(std::nan(""));
  c.height_std_m = std::nan("");
  c.covariance.setConstant(std::nan(""));
  if (use_iekf_) {
    // The per-pair body scatter stands in for the spread; the uncertainty is the filter's.
    c.spread_deg = init ? spreadYprDeg(iekf_.bodySigma().head<3>()) : Eigen::Vector3d::Zero();
    c.height_m.reset();
    c.height_spread_m = 0.0;
    if (!init) return;
    Eigen::Matrix4d P = iekf_.covariance();
    P.topLeftCorner<3, 3>() +=
        consider_lever_ * consider_lever_.transpose() + consider_roll_ * consider_roll_.transpose();
    Eigen::Matrix4d C = mountCovariance(R_nominal_, nominal_.angles.yaw_deg, psi, P);
    if (iekf_.heightKnown()) {
      c.height_m = iekf_.heightM();
      c.height_spread_m = iekf_.bodySigma()(3) * iekf_.heightM();
      // The speed's scale error, which the images cannot see, is in the published height's
      // uncertainty (not in the filter's, which decides "calibrated": more pairs do not help).
      C(3, 3) += std::pow(options_.iekf.speed_scale_std_frac * iekf_.heightM(), 2);
      c.height_std_m = std::sqrt(C(3, 3));
    } else {  // no height estimate: no height uncertainty either
      C.row(3).setConstant(std::nan(""));
      C.col(3).setConstant(std::nan(""));
    }
    c.covariance = C;
    c.std_deg = C.diagonal().head<3>().cwiseSqrt();
    return;
  }
  c.spread_deg = init ? spreadYprDeg(rotation_filter_.spread()) : Eigen::Vector3d::Zero();
  if (height_filter_.initialized()) {
    c.height_m = height_filter_.estimate()(0);
    c.height_spread_m = height_filter_.spread()(0);
  } else {
    c.height_m.reset();
    c.height_spread_m = 0.0;
  }
}

CalibratorState CalibratorCore::state() const {
  CalibratorState s;
  s.status = calibration_.status;
  if (use_iekf_) {
    s.version = 2;
    s.filter = "iekf";
    if (!iekf_.initialized()) return s;
    s.rotvec_est = iekf_.psi();
    s.measurements = iekf_accepted_;
    s.spread_deg = calibration_.spread_deg;
    s.height_known = iekf_.heightKnown();
    s.height_est_m = iekf_.heightM();
    s.height_spread_m = calibration_.height_spread_m;
    s.covariance = iekf_.covariance();
    return s;
  }
  if (rotation_filter_.initialized()) {
    s.rotvec_est = rotation_filter_.estimate();
    s.rotvec_window = rotation_filter_.window();
    s.measurements = rotation_filter_.accepted();
    s.spread_deg = calibration_.spread_deg;
  }
  if (height_filter_.initialized()) {
    s.height_known = true;
    s.height_est_m = height_filter_.estimate()(0);
    s.height_window_m = height_filter_.window()(0);
    s.height_spread_m = height_filter_.spread()(0);
  }
  return s;
}

bool CalibratorCore::checkState(const CalibratorState& s, Phase* phase, std::string* why) const {
  const int status = static_cast<int>(s.status);
  if (status < static_cast<int>(CalibrationStatus::kUncalibrated) ||
      status > static_cast<int>(CalibrationStatus::kInvalid))
    return fail(why, "state status " + std::to_string(status) + " is unknown");
  if (s.measurements < 0) return fail(why, "state measurements is negative");
  *phase = Phase::kUncalibrated;
  if (s.measurements == 0) {
    if (s.status != CalibrationStatus::kUncalibrated && s.status != CalibrationStatus::kCalibrating)
      return fail(why, std::string("state status ") + toString(s.status) +
                           " with no accepted measurements");
    return true;
  }
  if (!s.rotvec_est.allFinite()) return fail(why, "state rotation is not finite");
  if (s.rotvec_est.norm() / kDeg > 2.0 * options_.max_rotation_from_nominal_deg)
    return fail(why, "state rotation is " + std::to_string(s.rotvec_est.norm() / kDeg) +
                         " deg from the nominal mounting (implausible)");
  if (s.height_known) {
    const double err = std::abs(s.height_est_m - nominal_.height_m) / nominal_.height_m;
    if (!(std::isfinite(s.height_est_m) && s.height_est_m > 0.0 &&
          err <= 2.0 * options_.max_height_error_frac))
      return fail(why, "state height " + std::to_string(s.height_est_m) +
                           " m is implausible for the nominal " +
                           std::to_string(nominal_.height_m) + " m");
  }
  switch (s.status) {
    case CalibrationStatus::kUncalibrated:
    case CalibrationStatus::kCalibrating:
      *phase = Phase::kCalibrating;
      break;
    case CalibrationStatus::kCalibrated:
      *phase = Phase::kCalibrated;
      break;
    case CalibrationStatus::kRecalibrating:
      *phase = Phase::kRecalibrating;
      break;
    case CalibrationStatus::kInvalid:
      *phase =
          s.measurements >= options_.min_measurements ? Phase::kCalibrated : Phase::kCalibrating;
      break;
  }
  return true;
}

bool CalibratorCore::restore(const CalibratorState& s, std::string* why) {
  if (use_iekf_) return restoreIekf(s, why);
  if (s.version != 1 || s.filter != "paper003")
    return fail(why, "state version " + std::to_string(s.version) + " (filter " + s.filter +
                         ") is not the paper003 filter's (version 1)");
  Phase phase;
  if (!checkState(s, &phase, why)) return false;
  RobustFilter rotation(3, rotationFilterOptions(options_));
  RobustFilter height(1, heightFilterOptions(options_, nominal_.height_m));
  if (s.measurements > 0) {
    if (!s.spread_deg.allFinite()) return fail(why, "state spread is not finite");
    const Eigen::Vector3d spread_psi =
        Eigen::Vector3d(s.spread_deg(2), s.spread_deg(1), s.spread_deg(0)) * kDeg;
    std::string inner;
    if (!rotation.restore(s.rotvec_est, s.rotvec_window, spread_psi, s.measurements, &inner))
      return fail(why, "state rotation filter: " + inner);
    if (s.height_known &&
        !height.restore(Eigen::VectorXd::Constant(1, s.height_est_m),
                        Eigen::VectorXd::Constant(1, s.height_window_m),
                        Eigen::VectorXd::Constant(1, s.height_spread_m), s.measurements, &inner))
      return fail(why, "state height filter: " + inner);
  }
  rotation_filter_ = rotation;
  height_filter_ = height;
  phase_ = phase;
  invalid_ = s.status == CalibrationStatus::kInvalid;
  accepted_at_reinit_ = 0;
  recent_.clear();
  drift_since_ns_.reset();
  calibration_.rejections.clear();
  calibration_.frame_pairs_fed = 0;
  updateInvalid();
  publish(calibration_.t_ns);
  return true;
}

bool CalibratorCore::restoreIekf(const CalibratorState& s, std::string* why) {
  if (s.version != 2 || s.filter != "iekf")
    return fail(why, "state version " + std::to_string(s.version) + " was written by the " +
                         s.filter + " filter; the iekf filter reads only its own (version 2)");
  Phase phase;
  if (!checkState(s, &phase, why)) return false;
  IekfFilter filter(options_.iekf, R_nominal_, nominal_.angles.yaw_deg, nominal_.height_m);
  std::string inner;
  if (s.measurements > 0 &&
      !filter.restore(s.rotvec_est, s.height_known ? s.height_est_m : nominal_.height_m,
                      s.covariance, s.height_known, &inner))
    return fail(why, "state " + inner);
  iekf_ = filter;
  consider_lever_.setZero();  // not persisted: rebuilt by the next curve pairs
  consider_roll_.setZero();
  iekf_accepted_ = s.measurements;
  accepted_at_reinit_ = 0;
  phase_ = phase;
  invalid_ = s.status == CalibrationStatus::kInvalid;
  cusum_hi_.setZero();
  cusum_lo_.setZero();
  deviations_.clear();
  last_deviation_t_ns_.reset();
  calibration_.rejections.clear();
  calibration_.frame_pairs_fed = 0;
  updateInvalid();
  publish(calibration_.t_ns);
  return true;
}

}  // namespace vcalib

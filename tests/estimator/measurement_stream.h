// MeasurementStream: synthetic per-pair measurements (truth + Gaussian angle noise + gross
// outliers) for the calibrator's tests and the drift-detection benchmark.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Geometry>

#include "vcalib/estimator/pair_measurer.h"

namespace vcalib {

/// Truth with Gaussian angle noise (sigma_deg per axis), plus gross outliers (uniform +-6 deg per
/// axis) with probability outlier_fraction; heights with a relative noise of half the angle
/// noise in radians.
class MeasurementStream {
 public:
  MeasurementStream(uint64_t seed, double sigma_deg, double outlier_fraction)
      : rng_(seed),
        noise_(0.0, sigma_deg * M_PI / 180.0),
        outlier_(outlier_fraction),
        wild_(-6, 6) {}

  PairMeasurement next(const Eigen::Matrix3d& R_true, double height_true_m) {
    PairMeasurement m;
    m.ok = true;
    Eigen::Vector3d e;
    if (outlier_(rng_)) {
      e = Eigen::Vector3d(wild_(rng_), wild_(rng_), wild_(rng_)) * (M_PI / 180.0);
    } else {
      e = Eigen::Vector3d(noise_(rng_), noise_(rng_), noise_(rng_));
    }
    m.R_VtoC = R_true * Eigen::AngleAxisd(e.norm(), e.normalized()).toRotationMatrix();
    m.height_m = height_true_m * (1.0 + 0.5 * noise_(rng_));
    m.t_c = -m.R_VtoC.col(0);
    return m;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::bernoulli_distribution outlier_;
  std::uniform_real_distribution<double> wild_;
};

}  // namespace vcalib

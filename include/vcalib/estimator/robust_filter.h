// Miksch et al. 2010 Sec. IV recursive filter: per component, an adaptive window around the
// estimate and a recursive average of the measurements inside it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vcalib {

/// Tunables of RobustFilter. Window limits are in the units of the filtered components.
struct RobustFilterOptions {
  double accept_fraction =
      0.5;                    ///< target fraction of measurements inside the window (paper: ~50%)
  double window_gain = 0.05;  ///< log-step of the window half width per measurement
  double min_gain = 0.01;     ///< floor of the recursive-average gain (1/n until 1/n < min_gain)
  /// Measurements within average_window_scale x window update the average (1: paper-literal).
  /// A 50% window is only +-0.67 sigma wide for Gaussian noise, and an average over it, centred
  /// on the estimate, is pulled back by only 14% of an offset per sample; twice the window
  /// (82% of Gaussian inliers) restores 48% and stays robust to gross outliers.
  double average_window_scale = 2.0;
  int bootstrap_count = 9;   ///< measurements whose median and MAD initialise the filter
  double min_window = 1e-5;  ///< smallest window half width
  double max_window = 1.0;   ///< largest window half width

  bool isValid(std::string* why) const;
};

/// Robust recursive filter of a fixed-size vector, each component filtered independently
/// (Miksch et al. 2010 Sec. IV). The first bootstrap_count measurements initialise it: estimate =
/// median, window half width = median absolute deviation (so about half of them are inside). After
/// that, the window shrinks for a measurement component inside [estimate - window, estimate +
/// window] and grows for one outside, with steps such that in steady state accept_fraction of the
/// measurements fall inside (a stochastic-approximation quantile tracker of |z - estimate|).
/// A component within average_window_scale x window is accepted: it updates the estimate by a
/// recursive average (gain 1/n, floored at min_gain so a real change is followed); one beyond is
/// rejected and ignored.
class RobustFilter {
 public:
  /// Result of one update for one component.
  enum class Verdict { kBootstrapping, kAccepted, kRejected };

  RobustFilter(int dims, const RobustFilterOptions& options);

  /// Feeds one measurement (size dims(), all finite; non-finite input is ignored and returns
  /// false). Fills verdicts (one per component) when given.
  bool update(const Eigen::VectorXd& z, std::vector<Verdict>* verdicts = nullptr);
  /// Forgets everything: the next bootstrap_count measurements initialise the filter again.
  void reset();
  /// Re-initialises from given samples (median, MAD), e.g. the recent measurements after a
  /// detected change; with fewer than one sample it is the same as reset().
  void bootstrapFrom(const std::vector<Eigen::VectorXd>& samples);
  /// Sets a persisted state. accepted = accepted measurements per component so far.
  /// False (and *why) when the values are not finite, the window is outside the limits or the
  /// sizes do not match.
  bool restore(const Eigen::VectorXd& estimate, const Eigen::VectorXd& window,
               const Eigen::VectorXd& spread, int64_t accepted, std::string* why);

  int dims() const { return static_cast<int>(estimate_.size()); }
  /// True once the bootstrap is complete (estimate, window and spread are meaningful).
  bool initialized() const { return initialized_; }
  const Eigen::VectorXd& estimate() const { return estimate_; }
  /// Current window half widths.
  const Eigen::VectorXd& window() const { return window_; }
  /// Standard deviation of the accepted measurements (recursive, with the estimate's gain).
  Eigen::VectorXd spread() const { return variance_.cwiseSqrt(); }
  /// Accepted measurements per component since the last (re-)initialisation, bootstrap included.
  const Eigen::Matrix<int64_t, Eigen::Dynamic, 1>& acceptedPerComponent() const {
    return accepted_;
  }
  /// Smallest per-component accepted count.
  int64_t accepted() const;
  /// Measurements buffered for the bootstrap.
  int bootstrapSize() const { return static_cast<int>(bootstrap_.size()); }
  const RobustFilterOptions& options() const { return options_; }

 private:
  RobustFilterOptions options_;
  bool initialized_ = false;
  Eigen::VectorXd estimate_, window_, variance_;
  Eigen::Matrix<int64_t, Eigen::Dynamic, 1> accepted_;
  std::vector<Eigen::VectorXd> bootstrap_;
};

}  // namespace vcalib

// --viz drawing helpers shared by the pair overlay and the convergence plot: fixed-point points.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vcalib::viz_draw {

inline constexpr int kShift = 4;  // sub-pixel bits for cv drawing
inline constexpr double kShiftScale = 1 << kShift;
inline constexpr double kZ95 = 1.959964;  // two-sided 95% quantile of the normal distribution

inline bool finite(const Eigen::Vector2d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y());
}

// A fixed-point point for sub-pixel drawing; callers keep coordinates within a few image sizes.
inline cv::Point fixedPoint(const Eigen::Vector2d& p) {
  const double lim = 1e6;
  if (!finite(p)) return {0, 0};
  return {static_cast<int>(std::lround(std::clamp(p.x(), -lim, lim) * kShiftScale)),
          static_cast<int>(std::lround(std::clamp(p.y(), -lim, lim) * kShiftScale))};
}

}  // namespace vcalib::viz_draw

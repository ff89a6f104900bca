// The road of a simulated drive: its height profile and the centreline its lanes and walls follow.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "drivers/sim/motion_profile.h"
#include "drivers/sim/simulator.h"

namespace vcalib::sim {

/// The road surface z = height(x) (a sum of two seeded waves along world x whose peak vertical
/// curvature is road_vertical_curvature_1_m; 0 when that is 0) and the centreline y = centre(x)
/// (the camera's path when road_follows_path, else y = 0). The renderer reads both from tables
/// of kStepM (linear interpolation: height error < 1e-5 m at the curvatures the scenario
/// allows); the vehicle's pose uses the exact height().
class RoadShape {
 public:
  static constexpr double kStepM = 0.5;  ///< table spacing along world x
  /// The tables cover the path's x range extended by margin_m at both ends.
  RoadShape(const Scenario& scenario, const MotionProfile& profile, double margin_m);

  bool curvedHeight() const { return !waves_.empty(); }
  bool curvedPlan() const { return curved_plan_; }
  /// Exact height of the road at world x, m, and its slope dz/dx.
  double height(double x_m) const;
  double slope(double x_m) const;
  double curvature(double x_m) const;  ///< d2z/dx2, 1/m

  /// Table lookups for the renderer: linear interpolation at table index i (float), clamped to
  /// the table; *slope_out (per table step) when not null.
  float heightAt(float i, float* slope_out = nullptr) const {
    return lookup(height_, i, slope_out);
  }
  float centreAt(float i, float* slope_out = nullptr) const {
    return lookup(centre_, i, slope_out);
  }
  /// Largest |d2y/dx2| of the centreline table, 1/m (bounds its distance from any chord).
  double maxCentreCurvature() const { return max_centre_curvature_; }
  /// Length of the tables along world x, m (from the table's origin, index 0).
  double lengthM() const { return static_cast<double>(height_.size() - 1) * kStepM; }
  /// Table index (float, may be outside the table) of world x.
  double index(double x_m) const { return (x_m - x0_m_) / kStepM; }

 private:
  struct Wave {
    double amplitude_m, k_rad_m, phase_rad;
  };
  static float lookup(const std::vector<float>& t, float i, float* slope_out) {
    const float c = std::clamp(i, 0.0f, static_cast<float>(t.size() - 2));
    const size_t j = static_cast<size_t>(c);
    const float d = t[j + 1] - t[j];
    if (slope_out) *slope_out = d;
    return t[j] + (c - static_cast<float>(j)) * d;
  }

  std::vector<Wave> waves_;
  bool curved_plan_ = false;
  double x0_m_ = 0.0;
  double max_centre_curvature_ = 0.0;
  std::vector<float> height_, centre_;
};

}  // namespace vcalib::sim

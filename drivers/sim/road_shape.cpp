// RoadShape: seeded height waves along world x and the centreline taken from the driven path.
#include "drivers/sim/road_shape.h"

#include <algorithm>
#include <cmath>

#include "drivers/sim/random.h"

namespace vcalib::sim {
namespace {
// Wavelengths of the road's height waves (m); each gives half of the peak curvature.
constexpr double kHeightWavelengthsM[2] = {190.0, 330.0};
constexpr double kPathSampleS = 0.01;
}  // namespace

RoadShape::RoadShape(const Scenario& scenario, const MotionProfile& profile, double margin_m)
    : curved_plan_(scenario.road_follows_path) {
  if (scenario.road_vertical_curvature_1_m > 0.0) {
    Rng rng(streamSeed(scenario.seed, 6, 0));
    for (double wavelength : kHeightWavelengthsM) {
      const double k = 2.0 * M_PI / wavelength;
      waves_.push_back(
          Wave{0.5 * scenario.road_vertical_curvature_1_m / (k * k), k, rng.uniform(0, 2 * M_PI)});
    }
  }
  // The camera's path as y(x): samples with increasing x (a standstill adds none).
  std::vector<double> px, py;
  for (double t = 0.0;; t += kPathSampleS) {
    const VehicleState s = profile.at(std::min(t, profile.durationS()));
    if (px.empty() || s.x_m > px.back() + 1e-6) {
      px.push_back(s.x_m);
      py.push_back(s.y_m);
    }
    if (t >= profile.durationS()) break;
  }
  const double slope_start = std::tan(profile.at(0.0).heading_rad);
  const double slope_end = std::tan(profile.at(profile.durationS()).heading_rad);
  x0_m_ = px.front() - margin_m;
  const size_t n = static_cast<size_t>(std::ceil((px.back() + margin_m - x0_m_) / kStepM)) + 1;
  height_.resize(n);
  centre_.resize(n);
  size_t k = 0;  // path segment [k, k + 1] holding x
  for (size_t i = 0; i < n; ++i) {
    const double x = x0_m_ + static_cast<double>(i) * kStepM;
    height_[i] = static_cast<float>(height(x));
    if (!curved_plan_) continue;
    double y;
    if (x <= px.front()) {
      y = py.front() + (x - px.front()) * slope_start;
    } else if (x >= px.back()) {
      y = py.back() + (x - px.back()) * slope_end;
    } else {
      while (px[k + 1] < x) ++k;
      y = py[k] + (py[k + 1] - py[k]) * (x - px[k]) / (px[k + 1] - px[k]);
    }
    centre_[i] = static_cast<float>(y);
  }
  for (size_t i = 1; i + 1 < centre_.size(); ++i)
    max_centre_curvature_ =
        std::max(max_centre_curvature_,
                 std::abs(static_cast<double>(centre_[i + 1]) - 2.0 * centre_[i] + centre_[i - 1]) /
                     (kStepM * kStepM));
}

double RoadShape::height(double x_m) const {
  double z = 0.0;
  for (const Wave& w : waves_) z += w.amplitude_m * std::sin(w.k_rad_m * x_m + w.phase_rad);
  return z;
}

double RoadShape::slope(double x_m) const {
  double d = 0.0;
  for (const Wave& w : waves_)
    d += w.amplitude_m * w.k_rad_m * std::cos(w.k_rad_m * x_m + w.phase_rad);
  return d;
}

double RoadShape::curvature(double x_m) const {
  double c = 0.0;
  for (const Wave& w : waves_)
    c -= w.amplitude_m * w.k_rad_m * w.k_rad_m * std::sin(w.k_rad_m * x_m + w.phase_rad);
  return c;
}

}  // namespace vcalib::sim

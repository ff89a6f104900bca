// Road ROI derivation: near limit from visibility, far limit from the resolution along the road.
#include "vcalib/estimator/road_roi.h"

#include <algorithm>
#include <cmath>

namespace vcalib {

namespace {
constexpr int kAzimuths = 90;        // polar grid around the camera foot: every 4 degrees
constexpr double kCoarseStep = 1.1;  // near-limit search: 10% steps in distance, then
constexpr double kFineStep = 1.01;   // 1% steps
constexpr int kLateralRanges = 24;   // lateral limit: distances sampled between near and far
}  // namespace

bool RoadRoiRule::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(edge_margin_frac >= 0 && edge_margin_frac < 0.5))
    return fail("roi_rule.edge_margin_frac must be in [0, 0.5)");
  if (!(max_resolution_ratio > 1)) return fail("roi_rule.max_resolution_ratio must be > 1");
  if (!(max_range_m > 0) || !std::isfinite(max_range_m))
    return fail("roi_rule.max_range_m must be > 0");
  if (!(max_lateral_m > 0) || !std::isfinite(max_lateral_m))
    return fail("roi_rule.max_lateral_m must be > 0");
  return true;
}

double maxUndistortedRadius(const CameraModel& c) {
  double r = 0;
  const double w = c.width - 1, h = c.height - 1;
  const double xs[] = {0, w / 2, w, w, w, w / 2, 0, 0};
  const double ys[] = {0, 0, 0, h / 2, h, h, h, h / 2};
  for (int k = 0; k < 8; ++k) r = std::max(r, c.normalize(Eigen::Vector2d(xs[k], ys[k])).norm());
  return 1.05 * r;
}

std::optional<Eigen::Vector2d> pixelInImage(const CameraModel& c, const Eigen::Vector3d& p_C,
                                            double margin_px, double max_radius) {
  if (!(p_C.z() > 1e-3)) return std::nullopt;
  const Eigen::Vector2d nrm = p_C.head<2>() / p_C.z();
  if (nrm.norm() > max_radius) return std::nullopt;
  const Eigen::Vector2d px = c.project(nrm);
  if (!(px.x() >= margin_px && px.y() >= margin_px && px.x() <= c.width - 1 - margin_px &&
        px.y() <= c.height - 1 - margin_px))
    return std::nullopt;
  return px;
}

std::optional<RoadRoi> deriveRoadRoi(const CameraModel& camera, const Eigen::Matrix3d& R_VtoC,
                                     double height_m, const RoadRoiRule& rule,
                                     const RoadRoiLimits& given, std::string* why) {
  auto fail = [&](const char* reason) -> std::optional<RoadRoi> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!(height_m > 0) || !R_VtoC.allFinite()) return fail("bad_prior");
  const double lateral_cap = given.max_lateral_m.value_or(rule.max_lateral_m);
  const double range_cap = given.max_range_m.value_or(rule.max_range_m);
  const double margin_px = rule.edge_margin_frac * camera.height;
  const double r_max = maxUndistortedRadius(camera);
  // |y| of the road point at distance rho and azimuth k when it is visible and |y| <= cap (else
  // negative).
  auto visibleLateral = [&](double rho, int k, double cap) {
    const double az = 2 * M_PI * k / kAzimuths;
    const Eigen::Vector3d M_v(rho * std::cos(az), rho * std::sin(az), 0.0);
    if (std::abs(M_v.y()) > cap) return -1.0;
    const Eigen::Vector3d M_c = R_VtoC * (M_v - Eigen::Vector3d(0, 0, height_m));
    return pixelInImage(camera, M_c, margin_px, r_max) ? std::abs(M_v.y()) : -1.0;
  };

  auto anyVisible = [&](double rho) {
    for (int k = 0; k < kAzimuths; ++k)
      if (visibleLateral(rho, k, lateral_cap) >= 0) return true;
    return false;
  };

  // Near: the nearest visible road point (from the given near limit on), in 10% steps, then in
  // 1% steps within the last one.
  std::optional<double> near;
  const double start = std::max(given.min_range_m.value_or(0.0), 0.02 * height_m);
  for (double prev = start, rho = start; !near; prev = rho, rho *= kCoarseStep) {
    rho = std::min(rho, range_cap);
    if (anyVisible(rho)) {
      for (double r = prev; !near; r *= kFineStep)
        if (r >= rho || anyVisible(r)) near = std::min(r, rho);
    } else if (rho >= range_cap) {
      break;
    }
  }
  if (!near) return fail("no_road_in_view");

  RoadRoi roi;
  roi.min_range_m = given.min_range_m.value_or(*near);
  // Far: metres per pixel along the road grow with the squared slant distance rho^2 + h^2.
  const double h2 = height_m * height_m;
  const double far =
      std::sqrt(std::max(0.0, rule.max_resolution_ratio * (*near * *near + h2) - h2));
  roi.max_range_m = given.max_range_m.value_or(std::min(far, rule.max_range_m));
  if (!(roi.max_range_m > roi.min_range_m)) return fail("no_road_in_view");

  // Lateral: the largest visible |y| between the two (on the grid, without the cap), capped.
  if (given.max_lateral_m) {
    roi.max_lateral_m = *given.max_lateral_m;
  } else {
    const double lo = std::max(roi.min_range_m, *near);
    for (int i = 0; i < kLateralRanges; ++i) {
      const double rho = lo + (roi.max_range_m - lo) * i / (kLateralRanges - 1.0);
      for (int k = 0; k < kAzimuths; ++k)
        roi.max_lateral_m = std::max(roi.max_lateral_m, visibleLateral(rho, k, INFINITY));
    }
    roi.max_lateral_m = std::min(roi.max_lateral_m, lateral_cap);
    if (!(roi.max_lateral_m > 0)) return fail("no_road_in_view");
  }
  return roi;
}

}  // namespace vcalib

// Road-plane rotation: disparity d = A v + B in the motion-aligned frame, RANSAC + LS fit.
#include "vcalib/estimator/road_rotation.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace vcalib {

bool RoadRotationOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (min_features < 2) return fail("rotation.min_features must be >= 2");
  if (!(inlier_threshold_px > 0)) return fail("rotation.inlier_threshold_px must be > 0");
  if (ransac_iterations < 1) return fail("rotation.ransac_iterations must be >= 1");
  if (min_inliers < 2) return fail("rotation.min_inliers must be >= 2");
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    return fail("rotation.min_inlier_fraction must be in [0, 1]");
  if (!(min_row_spread_px > 0)) return fail("rotation.min_row_spread_px must be > 0");
  if (!(min_disparity_px >= 0)) return fail("rotation.min_disparity_px must be >= 0");
  if (!(max_row_error_px > 0)) return fail("rotation.max_row_error_px must be > 0");
  return true;
}

std::optional<Eigen::Matrix3d> motionAlignedFrame(const Eigen::Vector3d& t_c,
                                                  const Eigen::Vector3d& z_hint) {
  if (!(t_c.norm() > 0) || !t_c.allFinite() || !z_hint.allFinite()) return std::nullopt;
  const Eigen::Vector3d x = -t_c.normalized();
  Eigen::Vector3d z = z_hint - z_hint.dot(x) * x;
  if (!(z.norm() > 1e-6 * z_hint.norm())) return std::nullopt;
  z.normalize();
  Eigen::Matrix3d Q;
  Q.col(0) = x;
  Q.col(1) = z.cross(x);
  Q.col(2) = z;
  return Q;
}

namespace {

struct Sample {
  double v = 0, d = 0;  // row and disparity, normalised units
  int index = 0;        // input index
};

// Weighted least-squares line d = a v + b through samples idx; false if degenerate.
bool fitLine(const std::vector<Sample>& s, const std::vector<int>& idx, double* a, double* b) {
  const double n = static_cast<double>(idx.size());
  if (n < 2) return false;
  double mv = 0, md = 0;
  for (int i : idx) mv += s[i].v, md += s[i].d;
  mv /= n, md /= n;
  double svv = 0, svd = 0;
  for (int i : idx) {
    svv += (s[i].v - mv) * (s[i].v - mv);
    svd += (s[i].v - mv) * (s[i].d - md);
  }
  if (!(svv > 0)) return false;
  *a = svd / svv;
  *b = md - *a * mv;
  return true;
}

}  // namespace

RoadRotationResult estimateRoadRotation(const Eigen::Vector3d& t_c, const Eigen::Vector3d& z_hint,
                                        const std::vector<Eigen::Vector3d>& ray_prev,
                                        const std::vector<Eigen::Vector3d>& ray_cur,
                                        double focal_px, const RoadRotationOptions& o) {
  RoadRotationResult res;
  const int n = static_cast<int>(std::min(ray_prev.size(), ray_cur.size()));
  res.inlier.assign(n, false);
  const auto Q = motionAlignedFrame(t_c, z_hint);
  if (!Q) {
    res.rejection = "rotation_degenerate";
    return res;
  }
  // In the motion-aligned frame a point moves along its row: p' = p - delta_s e1, and on the
  // road d = u' - u = theta (n . (u, v, 1)) with n_x = 0 (docs/estimator.md).
  std::vector<Sample> s;
  s.reserve(n);
  const double min_d = o.min_disparity_px / focal_px, max_dv = o.max_row_error_px / focal_px;
  int behind = 0;  // rays the virtual camera (looking at the road) cannot see
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = Q->transpose() * ray_prev[i];
    const Eigen::Vector3d q = Q->transpose() * ray_cur[i];
    if (!p.allFinite() || !q.allFinite()) continue;
    if (!(p.z() > 1e-9) || !(q.z() > 1e-9)) {
      ++behind;
      continue;
    }
    const double u0 = p.x() / p.z(), v0 = p.y() / p.z();
    const double u1 = q.x() / q.z(), v1 = q.y() / q.z();
    const double d = u1 - u0;
    if (!(d < -min_d)) continue;  // forward motion moves road points towards -u
    if (!(std::abs(v1 - v0) <= max_dv)) continue;
    s.push_back({0.5 * (v0 + v1), d, i});
  }
  res.features = static_cast<int>(s.size());
  if (res.features < o.min_features) {
    res.rejection = behind > res.features ? "road_above_horizon" : "too_few_road_features";
    return res;
  }
  const int m = res.features;
  const double thr = o.inlier_threshold_px / focal_px;
  const double min_dv = o.min_row_spread_px / focal_px;
  auto inliersOf = [&](double a, double b, std::vector<int>* idx) {
    idx->clear();
    for (int i = 0; i < m; ++i)
      if (std::abs(s[i].d - (a * s[i].v + b)) < thr) idx->push_back(i);
  };

  // Two-point hypotheses (the analytic solution of eq. 37-40 is the line through two samples).
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, m - 1);
  std::vector<int> best, cur;
  double best_cost = 0;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (!(std::abs(s[i].v - s[j].v) > 0.25 * min_dv)) continue;
    const double a = (s[j].d - s[i].d) / (s[j].v - s[i].v);
    const double b = s[i].d - a * s[i].v;
    inliersOf(a, b, &cur);
    double cost = 0;  // MSAC: truncated quadratic
    for (int k = 0; k < m; ++k) cost += std::min(std::pow(s[k].d - (a * s[k].v + b), 2), thr * thr);
    if (best.empty() || cost < best_cost) {
      best_cost = cost;
      best.swap(cur);
    }
  }
  double a = 0, b = 0;
  for (int pass = 0; pass < 3; ++pass) {
    if (!fitLine(s, best, &a, &b)) {
      res.rejection = "rotation_degenerate";
      return res;
    }
    inliersOf(a, b, &best);
  }
  if (static_cast<int>(best.size()) < o.min_inliers || best.size() < o.min_inlier_fraction * m) {
    res.rejection = "too_few_road_inliers";
    return res;
  }
  if (!fitLine(s, best, &a, &b)) {
    res.rejection = "rotation_degenerate";
    return res;
  }
  double mv = 0;
  for (int i : best) mv += s[i].v;
  mv /= best.size();
  double svv = 0, r2 = 0;
  for (int i : best) {
    svv += (s[i].v - mv) * (s[i].v - mv);
    r2 += std::pow(s[i].d - (a * s[i].v + b), 2);
  }
  if (!(std::sqrt(svv / best.size()) >= min_dv)) {
    res.rejection = "rotation_degenerate";
    return res;
  }
  const double theta = std::hypot(a, b);
  if (!(theta > 0) || !std::isfinite(theta)) {
    res.rejection = "no_motion";
    return res;
  }
  // n = (0, a, b) / theta; road points satisfy n . p = d / theta < 0 (in front of the plane).
  const Eigen::Vector3d r1 = Q->col(0);
  const Eigen::Vector3d r3 = (*Q * Eigen::Vector3d(0, a, b) / theta).normalized();
  if (!(r3.dot(Q->col(2)) < 0)) {  // the virtual camera looks down at the road, not up
    res.rejection = "road_above_horizon";
    return res;
  }
  res.R_VtoC.col(0) = r1;
  res.R_VtoC.col(1) = r3.cross(r1);
  res.R_VtoC.col(2) = r3;
  res.theta = theta;
  res.inliers = static_cast<int>(best.size());
  res.residual_px = std::sqrt(r2 / best.size()) * focal_px;
  for (int i : best) res.inlier[s[i].index] = true;
  res.ok = true;
  return res;
}

std::optional<double> heightFromTheta(double distance_m, double theta) {
  if (!(distance_m > 0) || !(theta > 0) || !std::isfinite(distance_m) || !std::isfinite(theta))
    return std::nullopt;
  const double h = distance_m / theta;
  if (!std::isfinite(h)) return std::nullopt;
  return h;
}

}  // namespace vcalib

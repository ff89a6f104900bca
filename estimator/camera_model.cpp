// Pinhole + OpenCV distortion model: projection and iterative undistortion.
#include "vcalib/estimator/camera_model.h"

#include <cmath>

#include <Eigen/LU>

namespace vcalib {

bool CameraModel::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (width <= 0 || height <= 0) return fail("image width and height must be positive");
  if (!(fx > 0) || !(fy > 0)) return fail("focal lengths fx, fy must be positive");
  if (!std::isfinite(cx) || !std::isfinite(cy)) return fail("principal point must be finite");
  for (double k : {k1, k2, p1, p2, k3})
    if (!std::isfinite(k)) return fail("distortion coefficients must be finite");
  return true;
}

namespace {
// Distorts undistorted normalised coordinates (x, y); optionally returns the Jacobian.
Eigen::Vector2d distort(const CameraModel& c, const Eigen::Vector2d& p, Eigen::Matrix2d* J) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3));
  const double xd = x * radial + 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
  if (J) {
    const double dradial_dr2 = c.k1 + r2 * (2 * c.k2 + 3 * r2 * c.k3);
    const double drad_dx = dradial_dr2 * 2 * x, drad_dy = dradial_dr2 * 2 * y;
    (*J)(0, 0) = radial + x * drad_dx + 2 * c.p1 * y + 6 * c.p2 * x;
    (*J)(0, 1) = x * drad_dy + 2 * c.p1 * x + 2 * c.p2 * y;
    (*J)(1, 0) = y * drad_dx + 2 * c.p1 * x + 2 * c.p2 * y;
    (*J)(1, 1) = radial + y * drad_dy + 6 * c.p1 * y + 2 * c.p2 * x;
  }
  return {xd, yd};
}
}  // namespace

Eigen::Vector2d CameraModel::project(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = hasDistortion() ? distort(*this, normalized, nullptr) : normalized;
  return {fx * d.x() + cx, fy * d.y() + cy};
}

bool CameraModel::projectPoint(const Eigen::Vector3d& p_C, Eigen::Vector2d* pixel) const {
  if (!(p_C.z() > 1e-9)) return false;
  *pixel = project(p_C.head<2>() / p_C.z());
  return true;
}

Eigen::Vector2d CameraModel::normalize(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (!hasDistortion()) return d;
  // Gauss-Newton on distort(p) = d, starting from the distorted point.
  Eigen::Vector2d p = d;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = distort(*this, p, &J) - d;
    const Eigen::Vector2d step = J.partialPivLu().solve(r);
    p -= step;
    if (step.squaredNorm() < 1e-30) break;
  }
  return p;
}

}  // namespace vcalib

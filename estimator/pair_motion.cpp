// Rotation-aware pair motion: derotate by the prior, 2-point RANSAC, robust Gauss-Newton over
// rotation and translation direction with the prior, repeated; t_c in the mid frame.
#include "vcalib/estimator/pair_motion.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace vcalib {

bool PairMotionOptions::isValid(std::string* why) const {
  if (!translation.isValid(why)) return false;
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (passes < 1) return fail("pair_motion.passes must be >= 1");
  if (refine_iterations < 1) return fail("pair_motion.refine_iterations must be >= 1");
  if (!(prior_yaw_rate_sigma_rad_s > 0) || !std::isfinite(prior_yaw_rate_sigma_rad_s))
    return fail("pair_motion.prior_yaw_rate_sigma_rad_s must be > 0");
  if (!(prior_tilt_rate_sigma_rad_s > 0) || !std::isfinite(prior_tilt_rate_sigma_rad_s))
    return fail("pair_motion.prior_tilt_rate_sigma_rad_s must be > 0");
  if (!(robust_scale_px > 0)) return fail("pair_motion.robust_scale_px must be > 0");
  if (!(max_rotation_rad > 0)) return fail("pair_motion.max_rotation_rad must be > 0");
  return true;
}

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d rotationExp(const Eigen::Vector3d& omega) {
  const double angle = omega.norm();
  if (!(angle > 0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
}

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Signed Sampson residual of x1^T E x0 (normalised units); NaN when degenerate.
double signedSampson(const Eigen::Matrix3d& E, const Eigen::Vector2d& m,
                     const Eigen::Vector2d& m1) {
  const Eigen::Vector3d x0(m.x(), m.y(), 1.0), x1(m1.x(), m1.y(), 1.0);
  const Eigen::Vector3d Ex0 = E * x0, Etx1 = E.transpose() * x1;
  const double den = Ex0.head<2>().squaredNorm() + Etx1.head<2>().squaredNorm();
  if (!(den > 0)) return std::numeric_limits<double>::quiet_NaN();
  return x1.dot(Ex0) / std::sqrt(den);
}

// Two unit vectors orthogonal to t (and to each other).
Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& t) {
  const Eigen::Vector3d a =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = t.cross(a).normalized();
  B.col(1) = t.cross(B.col(0));
  return B;
}

// Robust Gauss-Newton over (omega, t) minimising the squared Sampson distances (px) of the
// tracks in `use` plus the prior on omega; the track set is re-selected each step (Sampson
// below `gate` normalised units). omega and t (current-frame coordinates) are updated in place.
// Residual r = x1^T [t]x R x0 / sqrt(den) with its analytic Jacobian by a left perturbation of R,
// R <- Exp(d) R, and a step of t in its tangent plane.
void refineJoint(const std::vector<Eigen::Vector2d>& m0, const std::vector<Eigen::Vector2d>& m1,
                 std::vector<int> use, double focal_px, const Eigen::Vector3d& omega_prior,
                 const Eigen::Matrix3d& prior_info, double gate, const PairMotionOptions& o,
                 Eigen::Vector3d* omega, Eigen::Vector3d* t) {
  const double c2 = o.robust_scale_px * o.robust_scale_px;
  const int n = static_cast<int>(m0.size());
  for (int it = 0; it < o.refine_iterations; ++it) {
    const Eigen::Matrix3d R = rotationExp(*omega);
    const Eigen::Matrix3d E = skew(*t) * R;
    const Eigen::Matrix<double, 3, 2> B = tangentBasis(*t);
    if (it > 0) {
      use.clear();
      for (int i = 0; i < n; ++i)
        if (std::abs(signedSampson(E, m0[i], m1[i])) < gate) use.push_back(i);
    }
    if (use.size() < 5) return;
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    for (int i : use) {
      const Eigen::Vector3d x1(m1[i].x(), m1[i].y(), 1.0);
      const Eigen::Vector3d y = R * Eigen::Vector3d(m0[i].x(), m0[i].y(), 1.0);
      const Eigen::Vector3d c = x1.cross(*t);
      const Eigen::Vector3d a = t->cross(y), b = R.transpose() * c;  // E x0, E^T x1
      const double den = a.head<2>().squaredNorm() + b.head<2>().squaredNorm();
      if (!(den > 0)) continue;
      const Eigen::Vector3d yx1 = y.cross(x1);
      const double num = t->dot(yx1);  // x1^T E x0
      // Derivatives by the left rotation d (y <- y + d x y, R^T <- R^T (I - [d]x)) and by the
      // tangent step of t (t <- t + B s).
      Eigen::Matrix<double, 1, 5> d_num;
      d_num.head<3>() = (t->dot(y) * x1 - y.dot(x1) * *t).transpose();
      d_num.tail<2>() = yx1.transpose() * B;
      Eigen::Matrix<double, 3, 5> d_a, d_b;
      d_a.leftCols<3>() = t->dot(y) * Eigen::Matrix3d::Identity() - y * t->transpose();
      d_a.rightCols<2>() = -skew(y) * B;
      d_b.leftCols<3>() = R.transpose() * skew(c);
      d_b.rightCols<2>() = R.transpose() * skew(x1) * B;
      const Eigen::Matrix<double, 1, 5> d_den = 2.0 * (a.head<2>().transpose() * d_a.topRows<2>() +
                                                       b.head<2>().transpose() * d_b.topRows<2>());
      const double inv_sqrt_den = 1.0 / std::sqrt(den);
      const double r = num * inv_sqrt_den * focal_px;
      const Eigen::Matrix<double, 5, 1> J =
          ((d_num - 0.5 * num / den * d_den) * inv_sqrt_den * focal_px).transpose();
      if (!std::isfinite(r) || !J.allFinite()) continue;
      const double w = 1.0 / (1.0 + r * r / c2);  // Cauchy (IRLS)
      H += w * J * J.transpose();
      g += w * J * r;
    }
    // The prior on omega, its Jacobian taken as the identity (|omega| < 0.035 rad: < 2% off).
    H.topLeftCorner<3, 3>() += prior_info;
    g.head<3>() += prior_info * (*omega - omega_prior);
    const Eigen::Matrix<double, 5, 1> dx = H.ldlt().solve(-g);
    if (!dx.allFinite()) return;
    *omega = rotationLog(rotationExp(dx.head<3>()) * R);
    *t = (*t + B * dx.tail<2>()).normalized();
    if (dx.norm() < 1e-9) return;
  }
}

}  // namespace

double epipolarSampsonError(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                            const Eigen::Vector2d& m, const Eigen::Vector2d& m_cur) {
  const double e = signedSampson(skew(t) * R, m, m_cur);
  return std::isfinite(e) ? std::abs(e) : std::numeric_limits<double>::infinity();
}

PairMotionResult estimatePairMotion(const std::vector<Eigen::Vector2d>& m_prev,
                                    const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                    const Eigen::Vector3d& omega_prior_c,
                                    const Eigen::Vector3d& up_c, double dt_s,
                                    const Eigen::Vector3d& t_hint, const PairMotionOptions& o) {
  PairMotionResult res;
  const size_t n = std::min(m_prev.size(), m_cur.size());
  const Eigen::Vector3d u = up_c.normalized();
  // Per-pair sigmas from the rate sigmas; a missing interval counts as 0.1 s (10 Hz).
  const double dt = dt_s > 0 && std::isfinite(dt_s) ? dt_s : 0.1;
  const double s_yaw = o.prior_yaw_rate_sigma_rad_s * dt,
               s_tilt = o.prior_tilt_rate_sigma_rad_s * dt;
  const Eigen::Matrix3d prior_info =
      u * u.transpose() / (s_yaw * s_yaw) +
      (Eigen::Matrix3d::Identity() - u * u.transpose()) / (s_tilt * s_tilt);
  const double gate = 2.0 * o.translation.inlier_threshold_px / focal_px;
  auto inliers = [n](const TranslationResult& tr) {
    std::vector<int> use;
    for (size_t i = 0; i < n; ++i)
      if (tr.inlier[i]) use.push_back(static_cast<int>(i));
    return use;
  };
  Eigen::Vector3d omega = o.estimate_rotation ? omega_prior_c : Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> a(n), b(n);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  // current-frame coordinates, after a refinement
  const int passes = o.estimate_rotation ? o.passes : 0;
  // Without refine_rotation the result is the first pass (derotated by the prior), the later
  // passes only measure the rotation, and the last one derotates by the measured tilt with the
  // prior's yaw for the road stage; one of them failing leaves the rotation unmeasured.
  PairMotionResult first;
  const bool keep_first = !o.refine_rotation;
  for (int pass = 0; pass <= passes; ++pass) {
    if (!omega.allFinite() || omega.norm() > o.max_rotation_rad) {
      if (pass > 0 && keep_first) return first;
      res.rejection = "rotation_too_large";
      return res;
    }
    const Eigen::Vector3d omega_pass =
        keep_first && pass > 0 && pass == passes
            ? Eigen::Vector3d(omega - u * u.dot(omega - omega_prior_c))
            : omega;
    // Derotate both frames halfway: between a and b the motion is a pure translation.
    const Eigen::Matrix3d R_half = rotationExp(0.5 * omega_pass);
    const Eigen::Matrix3d R_half_t = R_half.transpose();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = R_half * Eigen::Vector3d(m_prev[i].x(), m_prev[i].y(), 1.0);
      const Eigen::Vector3d q = R_half_t * Eigen::Vector3d(m_cur[i].x(), m_cur[i].y(), 1.0);
      a[i] = p.head<2>() / p.z();
      b[i] = q.head<2>() / q.z();
    }
    // The first pass searches (RANSAC); later ones start from the refined direction.
    res.translation = pass == 0
                          ? estimateTranslation(a, b, focal_px, t_hint, o.translation)
                          : refineTranslation(a, b, focal_px, R_half_t * t, t_hint, o.translation);
    res.omega_c = omega_pass;
    res.R_half = R_half;
    res.road_R_half = R_half;
    res.road_t_c = res.translation.t_c;
    if (!res.translation.ok) {
      if (pass > 0 && keep_first) return first;
      res.rejection = res.translation.rejection;
      return res;
    }
    if (pass == 0 && keep_first) {
      first = res;
      first.ok = true;
    }
    if (pass == passes) break;
    t = R_half * res.translation.t_c;
    refineJoint(m_prev, m_cur, inliers(res.translation), focal_px, omega_prior_c, prior_info, gate,
                o, &omega, &t);
  }
  if (o.estimate_rotation) {
    res.omega_seen_c = omega;
    // The same refinement from there without the prior: the rotation of the tracks alone (two
    // Gauss-Newton steps: it starts next to its minimum).
    PairMotionOptions two_steps = o;
    two_steps.refine_iterations = 2;
    Eigen::Vector3d tracks = omega, t_tracks = res.R_half * res.translation.t_c;
    refineJoint(m_prev, m_cur, inliers(res.translation), focal_px, Eigen::Vector3d::Zero(),
                Eigen::Matrix3d::Zero(), gate, two_steps, &tracks, &t_tracks);
    if (tracks.allFinite() && tracks.norm() <= o.max_rotation_rad) res.omega_tracks_c = tracks;
  }
  if (keep_first) {
    first.omega_seen_c = res.omega_seen_c;
    first.omega_tracks_c = res.omega_tracks_c;
    first.road_R_half = res.road_R_half;
    first.road_t_c = res.road_t_c;
    return first;
  }
  res.ok = true;
  return res;
}

}  // namespace vcalib

// Pure-translation epipolar geometry: 2-point RANSAC, Sampson refinement and sign of t_c.
#include "vcalib/estimator/translation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vcalib {

bool TranslationOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (min_tracks < 2) return fail("translation.min_tracks must be >= 2");
  if (!(inlier_threshold_px > 0)) return fail("translation.inlier_threshold_px must be > 0");
  if (ransac_iterations < 1) return fail("translation.ransac_iterations must be >= 1");
  if (min_inliers < 2) return fail("translation.min_inliers must be >= 2");
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    return fail("translation.min_inlier_fraction must be in [0, 1]");
  if (!(min_median_flow_px >= 0)) return fail("translation.min_median_flow_px must be >= 0");
  if (!(min_spread >= 0 && min_spread < 1)) return fail("translation.min_spread must be in [0, 1)");
  if (refine_iterations < 0) return fail("translation.refine_iterations must be >= 0");
  return true;
}

namespace {

Eigen::Vector3d homog(const Eigen::Vector2d& m) {
  return {m.x(), m.y(), 1.0};
}

// Unit normal of the plane spanned by the constraint vectors c_i = m_i x m'_i (weights w_i):
// the eigenvector of the smallest eigenvalue of sum w_i c_i c_i^T. *spread = lambda_1 / lambda_2.
Eigen::Vector3d smallestDirection(const std::vector<Eigen::Vector3d>& c,
                                  const std::vector<double>& w, const std::vector<int>& idx,
                                  double* spread) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int i : idx) S += w[i] * c[i] * c[i].transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  const Eigen::Vector3d ev = es.eigenvalues();
  if (spread) *spread = ev(2) > 0 ? ev(1) / ev(2) : 0.0;
  return es.eigenvectors().col(0);
}
}  // namespace

double translationSampsonError(const Eigen::Vector3d& t, const Eigen::Vector2d& m,
                               const Eigen::Vector2d& m_cur) {
  const Eigen::Vector3d a = homog(m), b = homog(m_cur);
  const double r = t.dot(a.cross(b));
  const Eigen::Vector3d g_prev = b.cross(t);  // d r / d a
  const Eigen::Vector3d g_cur = t.cross(a);   // d r / d b
  const double den = g_prev.head<2>().squaredNorm() + g_cur.head<2>().squaredNorm();
  if (!(den > 0)) return std::numeric_limits<double>::infinity();
  return std::abs(r) / std::sqrt(den);
}

namespace {

// The checks every estimate starts with: enough finite tracks that move. Fills c (the constraint
// vectors m x m') and res.inlier; false with res.rejection set when the tracks are unusable.
bool prepareTracks(const std::vector<Eigen::Vector2d>& m_prev,
                   const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                   const TranslationOptions& o, std::vector<Eigen::Vector3d>* c,
                   TranslationResult* res) {
  const int n = static_cast<int>(std::min(m_prev.size(), m_cur.size()));
  res->inlier.assign(n, false);
  if (n < o.min_tracks) {
    res->rejection = "too_few_tracks";
    return false;
  }
  c->resize(n);
  std::vector<double> flow(n);
  for (int i = 0; i < n; ++i) {
    (*c)[i] = homog(m_prev[i]).cross(homog(m_cur[i]));
    flow[i] = (m_cur[i] - m_prev[i]).norm() * focal_px;
    if (!(*c)[i].allFinite() || !std::isfinite(flow[i])) {
      res->rejection = "invalid_tracks";
      return false;
    }
  }
  std::nth_element(flow.begin(), flow.begin() + n / 2, flow.end());
  if (flow[n / 2] < o.min_median_flow_px) {
    res->rejection = "no_motion";
    return false;
  }
  return true;
}

// Indices of the tracks within the inlier threshold of t.
void selectInliers(const std::vector<Eigen::Vector2d>& m_prev,
                   const std::vector<Eigen::Vector2d>& m_cur, const Eigen::Vector3d& t, double thr,
                   std::vector<int>* idx) {
  idx->clear();
  const int n = static_cast<int>(std::min(m_prev.size(), m_cur.size()));
  for (int i = 0; i < n; ++i)
    if (translationSampsonError(t, m_prev[i], m_cur[i]) < thr) idx->push_back(i);
}

bool enoughInliers(size_t inliers, int n, const TranslationOptions& o) {
  return static_cast<int>(inliers) >= std::max(o.min_inliers, 2) &&
         inliers >= o.min_inlier_fraction * n;
}

// From an initial inlier set: refinement, conditioning, sign and residuals.
void finishTranslation(const std::vector<Eigen::Vector2d>& m_prev,
                       const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                       const Eigen::Vector3d& t_hint, const TranslationOptions& o,
                       const std::vector<Eigen::Vector3d>& c, std::vector<int> best,
                       TranslationResult* res) {
  const int n = static_cast<int>(c.size());
  if (!enoughInliers(best.size(), n, o)) {
    res->rejection = "too_few_epipolar_inliers";
    return;
  }
  // Refinement: minimise the sum of squared Sampson distances over the inliers by reweighted
  // linear least squares (weights 1 / Sampson denominator at the current estimate), then
  // re-select the inliers with the refined t and repeat.
  const double thr = o.inlier_threshold_px / focal_px;
  std::vector<double> w(n, 1.0);
  double spread = 0.0;
  Eigen::Vector3d t = smallestDirection(c, w, best, &spread);
  for (int it = 0; it < o.refine_iterations; ++it) {
    for (int i : best) {
      const Eigen::Vector3d a = homog(m_prev[i]), b = homog(m_cur[i]);
      const double den = b.cross(t).head<2>().squaredNorm() + t.cross(a).head<2>().squaredNorm();
      w[i] = den > 1e-300 ? 1.0 / den : 0.0;
    }
    t = smallestDirection(c, w, best, &spread);
    if (it + 1 < o.refine_iterations) selectInliers(m_prev, m_cur, t, thr, &best);
    if (static_cast<int>(best.size()) < 2) break;
  }
  if (!enoughInliers(best.size(), n, o)) {
    res->rejection = "too_few_epipolar_inliers";
    return;
  }
  // Conditioning: all inliers on one epipolar line leave t undetermined in that plane.
  std::vector<double> unit_w(n, 0.0);
  for (int i : best) unit_w[i] = 1.0 / std::max(c[i].squaredNorm(), 1e-300);
  smallestDirection(c, unit_w, best, &spread);
  if (!(spread > o.min_spread) || !t.allFinite()) {
    res->rejection = "epipolar_degenerate";
    return;
  }

  // Sign: lambda m - lambda' m' = -t with positive depths lambda, lambda' (M' = M + s t).
  double vote = 0.0;
  for (int i : best) {
    Eigen::Matrix<double, 3, 2> A;
    A.col(0) = homog(m_prev[i]);
    A.col(1) = -homog(m_cur[i]);
    const Eigen::Vector2d lam = (A.transpose() * A).ldlt().solve(A.transpose() * -t);
    if (lam(0) > 0 && lam(1) > 0) vote += 1;
    if (lam(0) < 0 && lam(1) < 0) vote -= 1;
  }
  if (std::abs(vote) < 0.2 * best.size()) {
    if (t.dot(t_hint) < 0) t = -t;
  } else if (vote < 0) {
    t = -t;
  }

  double sum2 = 0.0;
  for (int i : best) {
    res->inlier[i] = true;
    const double e = translationSampsonError(t, m_prev[i], m_cur[i]) * focal_px;
    sum2 += e * e;
  }
  res->inliers = static_cast<int>(best.size());
  res->rms_px = std::sqrt(sum2 / best.size());
  res->t_c = t.normalized();
  res->ok = true;
}

}  // namespace

TranslationResult estimateTranslation(const std::vector<Eigen::Vector2d>& m_prev,
                                      const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                      const Eigen::Vector3d& t_hint, const TranslationOptions& o) {
  TranslationResult res;
  std::vector<Eigen::Vector3d> c;
  if (!prepareTracks(m_prev, m_cur, focal_px, o, &c, &res)) return res;
  const int n = static_cast<int>(c.size());
  const double thr = o.inlier_threshold_px / focal_px;

  // 2-point RANSAC: t is orthogonal to both constraint vectors.
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best, cur;
  bool any_hypothesis = false;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    const int a = pick(rng);
    int b = pick(rng);
    if (b == a) b = (a + 1) % n;
    const Eigen::Vector3d t = c[a].cross(c[b]);
    const double norm = t.norm();
    if (!(norm > 1e-12 * c[a].norm() * c[b].norm()) || !(norm > 0)) continue;
    any_hypothesis = true;
    selectInliers(m_prev, m_cur, t / norm, thr, &cur);
    if (cur.size() > best.size()) best.swap(cur);
  }
  if (!any_hypothesis) {  // every pair of constraints parallel: one epipolar plane
    res.rejection = "epipolar_degenerate";
    return res;
  }
  finishTranslation(m_prev, m_cur, focal_px, t_hint, o, c, std::move(best), &res);
  return res;
}

TranslationResult refineTranslation(const std::vector<Eigen::Vector2d>& m_prev,
                                    const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                    const Eigen::Vector3d& t_init, const Eigen::Vector3d& t_hint,
                                    const TranslationOptions& o) {
  TranslationResult res;
  std::vector<Eigen::Vector3d> c;
  if (!prepareTracks(m_prev, m_cur, focal_px, o, &c, &res)) return res;
  std::vector<int> inliers;
  selectInliers(m_prev, m_cur, t_init.normalized(), o.inlier_threshold_px / focal_px, &inliers);
  finishTranslation(m_prev, m_cur, focal_px, t_hint, o, c, std::move(inliers), &res);
  return res;
}

}  // namespace vcalib

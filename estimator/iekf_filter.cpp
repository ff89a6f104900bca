// IekfFilter: prediction, feature-level iterated update, gates and covariance checks (see header).
#include "vcalib/estimator/iekf_filter.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "vcalib/estimator/calibrator_core.h"

namespace vcalib {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kPsi = 0, kH = 3, kNu = 4, kNuH = 7, kS = 8;

// The pair's curve-correction covariance (IekfPair::corr_cov); none when it is not one.
Eigen::Matrix3d corrCov(const IekfPair& pair) {
  const Eigen::Matrix3d& C = pair.corr_cov;
  const bool ok = C.allFinite() && (C - C.transpose()).cwiseAbs().maxCoeff() <= 1e-12 &&
                  (C.diagonal().array() >= 0.0).all();
  return ok ? C : Eigen::Matrix3d::Zero();
}

bool fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

// Standard normal quantile by bisection on erfc (called once per filter).
double normalQuantile(double p) {
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Chi-square quantile (Wilson-Hilferty; within 1% for the probabilities used here).
double chiSquareQuantile(int dof, double z) {
  const double k = dof, a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

double median(std::vector<double>* v) {
  const auto mid = v->begin() + static_cast<std::ptrdiff_t>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

}  // namespace

bool IekfOptions::isValid(std::string* why) const {
  if (!(track_sigma_px >= 0 && road_sigma_px >= 0 && min_pixel_sigma_px > 0))
    return fail(why, "iekf.track_sigma_px/road_sigma_px must be >= 0, min_pixel_sigma_px > 0");
  if (!(rotation_random_walk_deg_per_sqrt_s >= 0 && height_random_walk_frac_per_sqrt_s >= 0))
    return fail(why,
                "iekf.rotation_random_walk_deg_per_sqrt_s and height_random_walk_frac_per_sqrt_s "
                "must be >= 0");
  if (!(body_min_sigma_deg > 0 && body_min_height_sigma_frac > 0 && body_time_constant_s >= 0))
    return fail(why,
                "iekf.body_min_sigma_deg, body_min_height_sigma_frac must be > 0, "
                "body_time_constant_s >= 0");
  if (body_window < 20) return fail(why, "iekf.body_window must be >= 20");
  if (!(initial_sigma_deg > 0 && initial_sigma_deg <= 30 && initial_height_sigma_frac > 0 &&
        initial_height_sigma_frac <= 1))
    return fail(why, "iekf.initial_sigma_deg must be in (0, 30], initial_height_sigma_frac (0, 1]");
  if (bootstrap_count < 1) return fail(why, "iekf.bootstrap_count must be >= 1");
  if (iterations < 1 || iterations > 20) return fail(why, "iekf.iterations must be in [1, 20]");
  if (!(feature_gate_sigma > 0)) return fail(why, "iekf.feature_gate_sigma must be > 0");
  if (!(pair_gate_probability > 0.5 && pair_gate_probability < 1))
    return fail(why, "iekf.pair_gate_probability must be in (0.5, 1)");
  if (max_gated_in_row < 1) return fail(why, "iekf.max_gated_in_row must be >= 1");
  if (!(pair_sigma_deg > 0 && pair_height_sigma_frac > 0))
    return fail(why, "iekf.pair_sigma_deg and pair_height_sigma_frac must be > 0");
  if (!(speed_scale_std_frac >= 0 && speed_scale_std_frac <= 0.2))
    return fail(why, "iekf.speed_scale_std_frac must be in [0, 0.2]");
  return true;
}

IekfFilter::IekfFilter(const IekfOptions& options, const Eigen::Matrix3d& R_nominal_VtoC,
                       double nominal_yaw_deg, double nominal_height_m)
    : options_(options),
      R_nominal_(R_nominal_VtoC),
      nominal_yaw_deg_(nominal_yaw_deg),
      nominal_height_m_(nominal_height_m),
      pair_gate_z_(normalQuantile(options.pair_gate_probability)) {
  for (auto& ring : body_ring_) ring.reserve(static_cast<size_t>(options.body_window));
  scratch_.reserve(static_cast<size_t>(options.body_window));
  reset();
}

void IekfFilter::reset() {
  initialized_ = false;
  height_known_ = false;
  x_ = Vector::Zero();
  x_(kH) = nominal_height_m_;
  P_ = Matrix::Zero();
  last_t_ns_.reset();
  body_sigma_ << Eigen::Vector3d::Constant(options_.body_min_sigma_deg * kDeg),
      options_.body_min_height_sigma_frac;
  body_tau_s_.setConstant(options_.body_time_constant_s);
  gated_in_row_ = 0;
  bootstrap_.clear();
  bootstrap_features_.clear();
  for (auto& ring : body_ring_) ring.clear();
  body_next_.fill(0);
}

void IekfFilter::restartAt(const Eigen::Vector3d& psi, double height_m) {
  x_ = Vector::Zero();
  x_.head<3>() = psi;
  x_(kH) = height_m;
  P_ = Matrix::Zero();
  P_.diagonal().head<3>().setConstant(std::pow(options_.initial_sigma_deg * kDeg, 2));
  P_(kH, kH) = std::pow(options_.initial_height_sigma_frac * height_m, 2);
  P_.diagonal().segment<3>(kNu) = body_sigma_.head<3>().cwiseAbs2();
  P_(kNuH, kNuH) = std::pow(body_sigma_(3), 2);
  initialized_ = true;
}

bool IekfFilter::restore(const Eigen::Vector3d& psi, double height_m,
                         const Eigen::Matrix4d& covariance, bool height_known, std::string* why) {
  if (!psi.allFinite() || !std::isfinite(height_m) || !(height_m > 0) || !covariance.allFinite())
    return fail(why, "filter state is not finite");
  if ((covariance - covariance.transpose()).norm() > 1e-9 * (1.0 + covariance.norm()))
    return fail(why, "filter covariance is not symmetric");
  if (Eigen::LLT<Eigen::Matrix4d>(covariance).info() != Eigen::Success ||
      covariance.diagonal().minCoeff() <= 0.0)
    return fail(why, "filter covariance is not positive definite");
  reset();
  restartAt(psi, height_m);
  P_.topLeftCorner<4, 4>() = covariance;
  height_known_ = height_known;
  return true;
}

IekfFilter::Geometry IekfFilter::geometry(const Local& z, const IekfPair& pair,
                                          double distance_m) const {
  const Eigen::Vector3d psi = z.segment<3>(kPsi) + z.segment<3>(kNu);
  const Eigen::Matrix3d R =
      applyRotationCorrection(R_nominal_, psi, nominal_yaw_deg_) * pair.R_corr;
  Geometry g;
  g.f = R.col(0);
  g.n = -R.col(2);
  g.theta = distance_m * std::exp(z(kS)) / (z(kH) * (1.0 + z(kNuH)));
  return g;
}

void IekfFilter::predict(int64_t t_ns) {
  const double dt =
      last_t_ns_ && t_ns >= *last_t_ns_ ? 1e-9 * static_cast<double>(t_ns - *last_t_ns_) : 1e3;
  last_t_ns_ = t_ns;
  Matrix F = Matrix::Identity();
  Eigen::Vector4d rho;
  for (int k = 0; k < 4; ++k) {
    const double tau = body_tau_s_(k);
    rho(k) = tau > 0 ? std::exp(-dt / tau) : 0.0;
    F(kNu + k, kNu + k) = rho(k);
    x_(kNu + k) *= rho(k);
  }
  P_ = F * P_ * F.transpose();
  P_.diagonal().head<3>().array() +=
      std::pow(options_.rotation_random_walk_deg_per_sqrt_s * kDeg, 2) * dt;
  P_(kH, kH) += std::pow(options_.height_random_walk_frac_per_sqrt_s * x_(kH), 2) * dt;
  for (int k = 0; k < 4; ++k)
    P_(kNu + k, kNu + k) += (1.0 - rho(k) * rho(k)) * body_sigma_(k) * body_sigma_(k);
}

IekfFilter::Result IekfFilter::update(const IekfPair& pair) {
  Result r;
  if (!pair.psi.allFinite() || !pair.R_corr.allFinite() ||
      (pair.height_m && !(std::isfinite(*pair.height_m) && *pair.height_m > 0))) {
    r.reason = "invalid_measurement";
    return r;
  }
  if (!initialized_) {
    bootstrap_.push_back(pair);
    bootstrap_features_.push_back(pair.features ? *pair.features : PairFeatures{});
    if (static_cast<int>(bootstrap_.size()) < options_.bootstrap_count) {
      r.verdict = Verdict::kBootstrapping;
      return r;
    }
    bootstrap();
    r.verdict = Verdict::kBootstrapping;
    return r;
  }
  predict(pair.t_ns);
  r = updateWithFeatures(pair);
  if (r.verdict == Verdict::kAccepted && !covarianceOk()) {
    const std::string why =
        x_.allFinite() ? "filter_covariance_not_positive_definite" : "filter_state_not_finite";
    reset();
    r = Result{};
    r.verdict = Verdict::kReset;
    r.reason = why;
  }
  return r;
}

void IekfFilter::bootstrap() {
  // Start at the median of the pairs' own values, spread as the initial uncertainty, then feed
  // the same pairs (with their features) through the filter.
  std::vector<double> v;
  Eigen::Vector3d psi, scatter;
  for (int k = 0; k < 3; ++k) {
    v.clear();
    for (const IekfPair& p : bootstrap_) v.push_back(p.psi(k));
    psi(k) = median(&v);
    for (double& e : v) e = std::abs(e - psi(k));
    scatter(k) = std::max(options_.body_min_sigma_deg * kDeg, 1.4826 * median(&v));
    // The robust scatter of a few pairs, doubled: they may have looked calm by chance.
    body_sigma_(k) = 2.0 * scatter(k);
  }
  v.clear();
  for (const IekfPair& p : bootstrap_)
    if (p.height_m) v.push_back(*p.height_m);
  const double h = v.empty() ? nominal_height_m_ : median(&v);
  std::vector<IekfPair> pairs;
  pairs.swap(bootstrap_);
  std::vector<PairFeatures> features;
  features.swap(bootstrap_features_);
  restartAt(psi, h);
  for (size_t i = 0; i < pairs.size(); ++i) {
    // Only the pairs near the median: under the initial uncertainty an outlier would move the
    // estimate most of its way, and the gate would then lock the good pairs out.
    if (((pairs[i].psi - psi).array().abs() > 3.0 * scatter.array()).any()) continue;
    IekfPair p = pairs[i];
    p.features = features[i].empty() ? nullptr : &features[i];
    predict(p.t_ns);
    updateWithFeatures(p);
  }
  if (!covarianceOk()) reset();
}

IekfFilter::Result IekfFilter::updateWithFeatures(const IekfPair& pair) {
  Result r;
  const PairFeatures* pf = pair.features && !pair.features->empty() ? pair.features : nullptr;
  const bool speed_known = pf ? pf->speed_known : pair.height_m.has_value();
  Local z_prior;
  z_prior << x_, 0.0;
  LocalMatrix P_prior = LocalMatrix::Zero();
  P_prior.topLeftCorner<kDim, kDim>() = P_;
  P_prior.block<3, 3>(kNu, kNu) += corrCov(pair);
  // The travelled distance: measured (1% per pair), or free around the pair's own scale.
  double distance_m = 0.0;
  if (pf) distance_m = speed_known ? pf->distance_m : pf->theta * x_(kH);
  P_prior(kS, kS) = speed_known ? 1e-4 : 9.0;
  const Eigen::LDLT<LocalMatrix> prior_ldlt(P_prior);
  const LocalMatrix P_prior_inv = prior_ldlt.solve(LocalMatrix::Identity());

  // Start at the pair's own robust estimate: the body nuisance takes the pair's deviation.
  Local z = z_prior;
  z.segment<3>(kNu) = pair.psi - x_.head<3>();
  if (pair.height_m && speed_known) z(kNuH) = *pair.height_m / x_(kH) - 1.0;

  // Per-feature constants of the pair (the rays in the mid frame), in buffers kept across pairs.
  if (pf) {
    const Eigen::Matrix3d& Rh = pf->R_half;
    const size_t nt = pf->track_prev.size();
    track_a_.resize(nt);
    track_b_.resize(nt);
    for (size_t i = 0; i < nt; ++i) {
      track_a_[i] = Rh * pf->track_prev[i].homogeneous();
      track_b_[i] = Rh.transpose() * pf->track_cur[i].homogeneous();
    }
    road_p_.resize(pf->road.size());
    for (size_t i = 0; i < pf->road.size(); ++i)
      road_p_[i] = Rh * pf->virt.ray(pf->road[i].x, pf->road[i].y);
  }
  const double gate2 = options_.feature_gate_sigma * options_.feature_gate_sigma;
  LocalMatrix H, L;
  Local b, z_lin;
  for (int it = 0; it < options_.iterations; ++it) {
    L.setZero();
    b.setZero();
    z_lin = z;
    int used = 0, gated = 0;
    // gate: leave the constraint out beyond feature_gate_sigma (features; a pair-level
    // measurement is the pair's whole evidence, which only the pair gate judges).
    auto add = [&](const Eigen::Matrix<double, 1, kDim + 1>& A, double g, double var,
                   bool gate = true) {
      if (!(var > 0) || !std::isfinite(g) || !A.allFinite()) {
        ++gated;
        return;
      }
      if (gate && g * g > gate2 * var) {
        ++gated;
        return;
      }
      L.selfadjointView<Eigen::Upper>().rankUpdate(A.transpose(), 1.0 / var);
      b.noalias() += A.transpose() * (g / var);
      ++used;
    };
    if (pf) {
      const Geometry g0 = geometry(z, pair, distance_m);
      // d(f, n, theta) / dz by forward differences (the state is small; 9 evaluations).
      Eigen::Matrix<double, 7, kDim + 1> J;
      for (int k = 0; k <= kDim; ++k) {
        Local zk = z;
        constexpr double eps = 1e-7;
        zk(k) += eps;
        const Geometry gk = geometry(zk, pair, distance_m);
        J.col(k) << (gk.f - g0.f) / eps, (gk.n - g0.n) / eps, (gk.theta - g0.theta) / eps;
      }
      const auto Jf = J.topRows<3>();
      const auto Jn = J.middleRows<3>(3);
      const auto Jt = J.bottomRows<1>();
      const Eigen::Matrix3d& Rh = pf->R_half;
      const double sm =
          std::max(options_.track_sigma_px > 0 ? options_.track_sigma_px : pf->track_rms_px,
                   options_.min_pixel_sigma_px) /
          pf->focal_px;
      for (size_t i = 0; i < track_a_.size(); ++i) {
        const Eigen::Vector3d& a = track_a_[i];
        const Eigen::Vector3d& bb = track_b_[i];
        const Eigen::Vector3d c = a.cross(bb);
        const double var = sm * sm *
                           ((Rh.transpose() * bb.cross(g0.f)).head<2>().squaredNorm() +
                            (Rh * g0.f.cross(a)).head<2>().squaredNorm());
        add(c.transpose() * Jf, c.dot(g0.f), var);
      }
      const VirtualCamera& V = pf->virt;
      const Eigen::Matrix3d M = V.R_T.transpose() * Rh;
      const double sd =
          std::max(options_.road_sigma_px > 0 ? options_.road_sigma_px : pf->road_rms_px,
                   options_.min_pixel_sigma_px);
      for (size_t i = 0; i < road_p_.size(); ++i) {
        const RoadMatch& m = pf->road[i];
        const Eigen::Vector3d& p = road_p_[i];
        const double np = g0.n.dot(p);
        const Eigen::Vector3d q = p - g0.theta * np * g0.f;
        const Eigen::Vector3d w = M * q;
        if (!(w.z() > 1e-9)) {
          ++gated;
          continue;
        }
        const Eigen::RowVector3d dx_dq =
            V.f * Eigen::RowVector3d(1.0 / w.z(), 0.0, -w.x() / (w.z() * w.z())) * M;
        const Eigen::Matrix<double, 1, kDim + 1> A =
            dx_dq * (-g0.theta * np * Jf - g0.theta * g0.f * p.transpose() * Jn - np * g0.f * Jt);
        add(A, V.f * w.x() / w.z() + V.cu - (m.x + m.d), sd * sd);
      }
    } else {
      // Pair-level measurement: psi + nu = psi_pair, h (1 + nu_h) = h_pair.
      const double s = options_.pair_sigma_deg * kDeg;
      for (int k = 0; k < 3; ++k) {
        Eigen::Matrix<double, 1, kDim + 1> A = Eigen::Matrix<double, 1, kDim + 1>::Zero();
        A(kPsi + k) = 1.0;
        A(kNu + k) = 1.0;
        add(A, z(kPsi + k) + z(kNu + k) - pair.psi(k), s * s, false);
      }
      if (pair.height_m) {
        Eigen::Matrix<double, 1, kDim + 1> A = Eigen::Matrix<double, 1, kDim + 1>::Zero();
        A(kH) = 1.0 + z(kNuH);
        A(kNuH) = z(kH);
        const double sh = options_.pair_height_sigma_frac * x_(kH);
        add(A, z(kH) * (1.0 + z(kNuH)) - *pair.height_m, sh * sh, false);
      }
    }
    r.features_used = used;
    r.features_gated = gated;
    L.triangularView<Eigen::StrictlyLower>() = L.transpose();  // rankUpdate fills the upper half
    H = P_prior_inv + L;
    const Eigen::LDLT<LocalMatrix> ldlt(H);
    if (ldlt.info() != Eigen::Success) {
      r.reason = "filter_update_singular";
      return r;
    }
    const Local step = ldlt.solve(-P_prior_inv * (z - z_prior) - b);
    if (!step.allFinite()) {
      r.reason = "filter_update_singular";
      return r;
    }
    z += step;
    if (step.cwiseAbs().maxCoeff() < 1e-8) break;  // ~0.6 mdeg, ~10 um
  }
  if (r.features_used < 3) {
    r.reason = "filter_too_few_features";
    return r;
  }
  const LocalMatrix P_post = H.ldlt().solve(LocalMatrix::Identity());
  // The pair's own (features-only) lumped attitude and its variance, from the last linearisation
  // with the mounting held: what the body-size estimate needs, free of the filter's prior.
  constexpr int kRed = 5;  // nu (4) and s
  Eigen::Matrix<double, kRed, kRed> Lr;
  Eigen::Matrix<double, kRed, 1> br;
  const int idx[kRed] = {kNu, kNu + 1, kNu + 2, kNuH, kS};
  for (int i = 0; i < kRed; ++i) {
    br(i) = b(idx[i]);
    for (int j = 0; j < kRed; ++j) Lr(i, j) = L(idx[i], idx[j]);
  }
  Lr(4, 4) += 1.0 / P_prior(kS, kS);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kRed, kRed>> es(Lr);
  const double emax = std::max(es.eigenvalues().maxCoeff(), 0.0);
  Eigen::Matrix<double, kRed, kRed> Lr_inv = Eigen::Matrix<double, kRed, kRed>::Zero();
  for (int i = 0; i < kRed; ++i) {
    const double l = es.eigenvalues()(i);
    if (l > 1e-9 * emax)
      Lr_inv += es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose() / l;
    else  // a direction the pair does not see: infinite variance
      Lr_inv += es.eigenvectors().col(i) * es.eigenvectors().col(i).transpose() * 1e12;
  }
  const Eigen::Matrix<double, kRed, 1> delta = -Lr_inv * br;
  PairOwn own;
  for (int k = 0; k < 3; ++k) {
    own.lumped(k) = z_lin(kPsi + k) + z_lin(kNu + k) + delta(k);
    own.var(k) = Lr_inv(k, k);
  }
  own.lumped(3) = z_lin(kH) * (1.0 + z_lin(kNuH) + delta(3)) / nominal_height_m_;
  own.var(3) = Lr_inv(3, 3);
  return finish(pair, z, P_post, P_prior, z_prior, own, r);
}

IekfFilter::Result IekfFilter::finish(const IekfPair& pair, const Local& z,
                                      const LocalMatrix& P_post, const LocalMatrix& P_prior,
                                      const Local& z_prior, const PairOwn& own, Result r) {
  // Joint innovation: the state change against its covariance P- - P+ (chi-square, its rank).
  const Local delta = z - z_prior;
  const Eigen::SelfAdjointEigenSolver<LocalMatrix> es(P_prior - P_post);
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 0.0);
  double d2 = 0.0;
  int rank = 0;
  for (int k = 0; k <= kDim; ++k) {
    const double l = es.eigenvalues()(k);
    if (!(l > 1e-9 * lmax)) continue;
    const double proj = es.eigenvectors().col(k).dot(delta);
    d2 += proj * proj / l;
    ++rank;
  }
  const bool height_observed =
      pair.height_m.has_value() &&
      (!pair.features || pair.features->empty() || pair.features->speed_known);
  r.height_observed = height_observed;
  // The pair's own deviation (from its features alone, not shrunk by the filter's prior) from
  // the mounting estimate before it, and its sigma under the model.
  r.deviation.head<3>() = own.lumped.head<3>() - z_prior.segment<3>(kPsi);
  const Eigen::Matrix3d corr_cov = corrCov(pair);
  r.deviation(3) = own.lumped(3) * nominal_height_m_ / z_prior(kH) - 1.0;
  for (int k = 0; k < 3; ++k)
    r.deviation_sigma(k) = std::sqrt(P_prior(kPsi + k, kPsi + k) + body_sigma_(k) * body_sigma_(k) +
                                     own.var(k) + corr_cov(k, k));
  r.deviation_sigma(3) = std::sqrt(P_prior(kH, kH) / (z_prior(kH) * z_prior(kH)) +
                                   body_sigma_(3) * body_sigma_(3) + own.var(3));
  if (rank == 0 || d2 > chiSquareQuantile(rank, pair_gate_z_)) {
    r.verdict = Verdict::kRejected;
    r.reason = "filter_innovation_gate";
    // So many pairs disagree that the estimate, not the pairs, is wrong (it converged too early
    // or too far): give the mounting its initial uncertainty back, keep the value. Accepted pairs
    // count down by two, so that the odd outlier that agrees with a wrong estimate does not
    // keep it locked in.
    if (++gated_in_row_ >= options_.max_gated_in_row) {
      restartAt(x_.head<3>(), x_(kH));
      gated_in_row_ = 0;
      r.reason = "filter_gated_too_long";
    }
    return r;
  }
  gated_in_row_ = std::max(0, gated_in_row_ - 2);
  x_ = z.head<kDim>();
  P_ = 0.5 * (P_post.topLeftCorner<kDim, kDim>() + P_post.topLeftCorner<kDim, kDim>().transpose());
  if (height_observed) height_known_ = true;
  adaptBody(own, pair.t_ns, height_observed);
  r.verdict = Verdict::kAccepted;
  return r;
}

void IekfFilter::adaptBody(const PairOwn& own, int64_t t_ns, bool height_observed) {
  // The body nuisance per axis, from the pairs' own lumped attitude (mounting + body, from their
  // features alone; the mounting is constant over the window) over the latest body_window pairs:
  // - its size: the robust scatter (1.4826 x median absolute deviation) less the pairs' own
  //   variance (median): what the pixels do not explain;
  // - its correlation between consecutive pairs (lag one, pairs under 0.5 s apart, values
  //   clipped at 3 robust sigmas), as a time constant: what repeats from pair to pair.
  // Pairs that barely see an axis (own sigma over 10 body sigmas) are left out of it.
  const auto cap = static_cast<size_t>(options_.body_window);
  for (int k = 0; k < 4; ++k) {
    if (k == 3 && !height_observed) continue;
    if (!(own.var(k) < 100.0 * body_sigma_(k) * body_sigma_(k)) || !std::isfinite(own.lumped(k)))
      continue;
    const auto kk = static_cast<size_t>(k);
    std::vector<BodySample>& ring = body_ring_[kk];
    const BodySample v{own.lumped(k), own.var(k), t_ns};
    size_t newest;
    if (ring.size() < cap) {
      ring.push_back(v);
      newest = ring.size() - 1;
    } else {
      newest = body_next_[kk]++ % cap;
      ring[newest] = v;
    }
    if (ring.size() < 20) continue;
    const size_t n = ring.size();
    scratch_.clear();
    for (const BodySample& x : ring) scratch_.push_back(x.value);
    const double med = median(&scratch_);
    for (double& x : scratch_) x = std::abs(x - med);
    const double mad = 1.4826 * median(&scratch_);
    scratch_.clear();
    for (const BodySample& x : ring) scratch_.push_back(x.var);
    const double own_var = median(&scratch_);
    // Lag-one correlation in ring order (oldest first), consecutive pairs only.
    const double clip = 3.0 * mad;
    double sxy = 0.0, sxx = 0.0, dt_sum = 0.0;
    int lags = 0;
    const size_t oldest = (newest + 1) % n;
    for (size_t i = 1; i < n; ++i) {
      const BodySample& p = ring[(oldest + i - 1) % n];
      const BodySample& c = ring[(oldest + i) % n];
      const double dt = 1e-9 * static_cast<double>(c.t_ns - p.t_ns);
      const double xc = std::clamp(c.value - med, -clip, clip);
      const double xp = std::clamp(p.value - med, -clip, clip);
      sxx += xc * xc;
      if (dt > 0.0 && dt < 0.5) {
        sxy += xc * xp;
        dt_sum += dt;
        ++lags;
      }
    }
    const double var = mad * mad - own_var;
    // The pixels' share is white: the body's own correlation is the pairs' over its share of
    // the scatter; its one-sigma upper bound (sqrt((1 - r^2) / lags)) is used, as for the size.
    double corr = lags > 0 && sxx > 0.0 ? sxy / sxx : 0.0;
    if (var > 0.0) corr *= mad * mad / var;
    corr = std::clamp(corr, 0.0, 0.95);
    if (lags > 0) corr = std::min(0.95, corr + std::sqrt((1.0 - corr * corr) / lags));
    body_tau_s_(k) = corr > 0.0 && lags > 0 ? -(dt_sum / lags) / std::log(corr) : 0.0;
    const double floor =
        k < 3 ? options_.body_min_sigma_deg * kDeg : options_.body_min_height_sigma_frac;
    // A variance estimated from n_eff independent samples is uncertain by sqrt(2 / n_eff): use its
    // one-sigma upper bound, so that a scatter that happened to look small cannot make the
    // filter overconfident (n_eff = n (1 - rho) / (1 + rho) for correlated pairs).
    const double n_eff = std::max(2.0, static_cast<double>(n) * (1.0 - corr) / (1.0 + corr));
    body_sigma_(k) = std::sqrt(std::max(floor * floor, var + mad * mad * std::sqrt(2.0 / n_eff)));
  }
}

bool IekfFilter::covarianceOk() const {
  if (!x_.allFinite() || !P_.allFinite() || !(x_(kH) > 0)) return false;
  if (P_.diagonal().minCoeff() <= 0.0) return false;
  return Eigen::LLT<Matrix>(P_).info() == Eigen::Success;
}

}  // namespace vcalib

// Motion direction t_c of a purely translating camera from normalised correspondences
// (Miksch et al. 2010 eq. 15): 2-point RANSAC, Sampson (pixel) refinement, sign from positive
// depths.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace vcalib {

/// Tunables of the translation stage (see docs/estimator.md, "Per-pair stages").
struct TranslationOptions {
  int min_tracks = 12;               ///< fewer correspondences: "too_few_tracks"
  double inlier_threshold_px = 1.0;  ///< Sampson distance for an inlier, px
  int ransac_iterations = 120;       ///< 2-point hypotheses
  int min_inliers = 10;              ///< fewer inliers: "too_few_epipolar_inliers"
  double min_inlier_fraction = 0.3;  ///< below: "too_few_epipolar_inliers"
  double min_median_flow_px = 0.5;   ///< median image motion below this: "no_motion"
  double min_spread = 1e-4;          ///< conditioning of the inlier constraints (0..1)
  int refine_iterations = 6;         ///< reweighted least-squares passes
  uint64_t seed = 0x5eed;            ///< RANSAC random generator seed (deterministic)

  bool isValid(std::string* why) const;
};

/// Result of estimateTranslation().
struct TranslationResult {
  bool ok = false;
  std::string rejection;                          ///< snake_case reason when !ok
  Eigen::Vector3d t_c = Eigen::Vector3d::Zero();  ///< unit; M_c' = M_c + s t_c, s > 0
  std::vector<bool> inlier;                       ///< per input correspondence
  int inliers = 0;
  double rms_px = 0.0;  ///< RMS Sampson distance of the inliers, px
};

/// Sampson distance (normalised units) of m -> m' from the pure-translation epipolar geometry
/// E = [t]x. Returns +inf for a degenerate configuration.
double translationSampsonError(const Eigen::Vector3d& t, const Eigen::Vector2d& m,
                               const Eigen::Vector2d& m_cur);

/// Estimates t_c from correspondences m_prev[i] -> m_cur[i] (undistorted normalised
/// coordinates). focal_px converts normalised errors to pixels; t_hint (e.g. -R_prior e1)
/// breaks the sign tie only when the depths do not decide it.
TranslationResult estimateTranslation(const std::vector<Eigen::Vector2d>& m_prev,
                                      const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                      const Eigen::Vector3d& t_hint,
                                      const TranslationOptions& options);

/// The same without the RANSAC: the inliers of t_init start the refinement (for tracks whose
/// motion direction is already known closely, e.g. re-derotated by a refined rotation).
TranslationResult refineTranslation(const std::vector<Eigen::Vector2d>& m_prev,
                                    const std::vector<Eigen::Vector2d>& m_cur, double focal_px,
                                    const Eigen::Vector3d& t_init, const Eigen::Vector3d& t_hint,
                                    const TranslationOptions& options);

}  // namespace vcalib

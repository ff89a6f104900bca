// Sparse feature tracking between two frames for the epipolar stage: Shi-Tomasi corners +
// pyramidal KLT with an optional predicted flow (the pyramid of the last frame is cached).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/types.h"

namespace vcalib {

/// Tunables of the tracking stage (see docs/estimator.md, "Per-pair stages").
struct TrackerOptions {
  int max_corners = 250;            ///< Shi-Tomasi corners per frame
  double quality_level = 0.01;      ///< relative to the strongest corner
  double min_distance_px = 14;      ///< between corners, px
  int win_size_px = 15;             ///< KLT window (odd), px
  int pyramid_levels = 3;           ///< KLT pyramid levels above the base
  int max_iterations = 20;          ///< KLT iterations per level
  double epsilon_px = 0.03;         ///< KLT convergence, px
  double max_error = 30.0;          ///< KLT mean absolute residual per pixel, grey levels
  double min_eig_threshold = 1e-3;  ///< KLT minimum eigenvalue (cv::calcOpticalFlowPyrLK)

  bool isValid(std::string* why) const;
};

/// Corresponding points of one frame pair, source pixels.
struct Tracks {
  std::vector<cv::Point2f> prev_px, cur_px;
};

/// Predicts where a previous-frame pixel is in the current frame (false: no prediction).
using FlowPrediction = std::function<bool(const cv::Point2f& prev_px, cv::Point2f* cur_px)>;

/// Tracks corners of `prev` into `cur`; keeps the pyramid of `cur` for the next pair.
class FeatureTracker {
 public:
  explicit FeatureTracker(const TrackerOptions& options);

  /// Detects corners in prev and tracks them into cur (KLT seeded with `predict` if given).
  Tracks track(const Frame& prev, const Frame& cur, const FlowPrediction& predict);

 private:
  const std::vector<cv::Mat>& pyramid(const Frame& f, std::vector<cv::Mat>* storage);

  TrackerOptions options_;
  std::vector<cv::Mat> pyr_last_, pyr_tmp_, pyr_cur_;
  int64_t last_t_ns_ = -1;
  uint64_t last_seq_ = 0;
  const uchar* last_data_ = nullptr;
};

}  // namespace vcalib

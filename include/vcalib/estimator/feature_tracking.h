// Sparse feature tracking between two frames for the epipolar stage: FAST corners spread over a
// grid + pyramidal KLT with an optional predicted flow (the pyramid of the last frame is cached).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vcalib/estimator/block_matcher.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// Tunables of the tracking stage (see docs/estimator.md, "Per-pair stages").
struct TrackerOptions {
  int max_corners = 200;            ///< corners per frame (at most one per grid cell)
  int grid_cols = 16;               ///< corners are spread over grid_cols x grid_rows cells;
  int grid_rows = 12;               ///< the strongest FAST response of each cell is kept
  int fast_threshold = 12;          ///< FAST intensity threshold, grey levels
  int detect_level = 2;             ///< pyramid level the corners are detected on (0: full size)
  int border_px = 8;                ///< corners this close to the image border are ignored
  int win_size_px = 13;             ///< KLT window (odd), px
  int pyramid_levels = 2;           ///< KLT pyramid levels above the base
  int max_iterations = 10;          ///< KLT iterations per level
  double epsilon_px = 0.03;         ///< KLT convergence, px
  double max_error = 30.0;          ///< KLT mean absolute residual per pixel, grey levels
  double min_eig_threshold = 1e-3;  ///< KLT minimum eigenvalue (cv::calcOpticalFlowPyrLK)
  /// kKlt: FAST + pyramidal KLT (the fields above); kBlockMatching: Shi-Tomasi + SAD
  /// (block_matching; shares max_corners, grid_cols, grid_rows, border_px).
  enum class Method { kKlt, kBlockMatching };
  Method method = Method::kKlt;
  BlockMatchOptions block_matching;  ///< used by Method::kBlockMatching only

  bool isValid(std::string* why) const;
};

/// Corresponding points of one frame pair, source pixels.
struct Tracks {
  std::vector<cv::Point2f> prev_px, cur_px;
};

/// Predicts where a previous-frame pixel is in the current frame (false: no prediction).
using FlowPrediction = std::function<bool(const cv::Point2f& prev_px, cv::Point2f* cur_px)>;

/// FAST corners of `gray`, the strongest of each grid cell (at most options.max_corners).
std::vector<cv::Point2f> detectCorners(const cv::Mat& gray, const TrackerOptions& options);

/// Tracks corners of `prev` into `cur`; keeps the pyramid of `cur` for the next pair.
class FeatureTracker {
 public:
  explicit FeatureTracker(const TrackerOptions& options);

  /// Detects corners in prev and tracks them into cur (KLT seeded with `predict` if given).
  Tracks track(const Frame& prev, const Frame& cur, const FlowPrediction& predict);

 private:
  const std::vector<cv::Mat>& pyramid(const Frame& f, std::vector<cv::Mat>* storage);

  TrackerOptions options_;
  BlockMatcher block_matcher_;  // Method::kBlockMatching
  std::vector<cv::Mat> pyr_last_, pyr_tmp_, pyr_cur_;
  int64_t last_t_ns_ = -1;
  uint64_t last_seq_ = 0;
  const uchar* last_data_ = nullptr;
};

}  // namespace vcalib

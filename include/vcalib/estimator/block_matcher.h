// Miksch et al.'s (2010) sparse matching for the epipolar stage: Shi-Tomasi corners spread over a
// grid and 16 x 16 SAD block matching around a predicted position, sub-pixel, uniqueness and L-R
// checks.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vcalib/estimator/types.h"

namespace vcalib {

/// Tunables of the block-matching tracker (TrackerOptions::Method::kBlockMatching; see
/// docs/estimator.md, "1. Tracking"). The block is the paper's 16 x 16 pixels.
struct BlockMatchOptions {
  enum class Subpixel {
    kParabola,     ///< parabola through the SAD minimum and its neighbours (per axis)
    kEquiangular,  ///< symmetric V (equal slopes) through the same three values (per axis)
  };

  int detect_level = 1;           ///< pyramid level of the corner detector (0: full size)
  double min_eig_quality = 0.01;  ///< corner: min eigenvalue >= quality * the image's maximum
  int search_radius_px = 10;      ///< search window +- px around the predicted position
  int search_radius_no_prediction_px = 16;  ///< +- px around the same position (no prediction),
                                            ///< searched at half size then refined +- 2 px
  double uniqueness_ratio = 0.92;           ///< best SAD < ratio * best SAD at >= 2 px from it
  int lr_radius_px = 3;                     ///< backward search +- px around the corner
  double max_lr_error_px = 0.5;             ///< forward vs backward sub-pixel flow, px
  double max_mean_abs_diff = 24.0;          ///< best SAD / 256, grey levels
  Subpixel subpixel = Subpixel::kEquiangular;
  int refine_iterations = 0;  ///< > 0: then Gauss-Newton steps of the SSD of the block (bilinear)
  double max_refine_shift_px = 1.0;  ///< refinement moving further than this from SAD: dropped

  bool isValid(std::string* why) const;
};

/// Counts of one pair's corners and why they were dropped.
struct BlockMatchStats {
  int corners = 0;
  int no_prediction = 0;    ///< searched around the same position (larger window)
  int out_of_window = 0;    ///< best on the window border, or the window leaves the image
  int not_unique = 0;       ///< uniqueness ratio
  int lr_inconsistent = 0;  ///< left-right check
  int high_residual = 0;    ///< max_mean_abs_diff
  int refine_failed = 0;    ///< Gauss-Newton refinement singular or moved too far
  int matched = 0;
};

/// Shi-Tomasi corners + SAD block matching between two frames; keeps the half-size image of
/// the current frame for the next pair.
class BlockMatcher {
 public:
  /// Corners: the strongest of each of grid_cols x grid_rows cells, at most max_corners,
  /// at least border_px (and half a block plus the search radius) from the image border.
  BlockMatcher(const BlockMatchOptions& options, int max_corners, int grid_cols, int grid_rows,
               int border_px);

  /// Detects corners in prev and matches them into cur (around predict(p) when it returns true,
  /// else around p with the larger window). Returns pixel correspondences prev -> cur.
  void match(const Frame& prev, const Frame& cur,
             const std::function<bool(const cv::Point2f&, cv::Point2f*)>& predict,
             std::vector<cv::Point2f>* prev_px, std::vector<cv::Point2f>* cur_px);

  /// Counts of the last match() call.
  const BlockMatchStats& stats() const { return stats_; }

 private:
  const cv::Mat& halfSize(const Frame& f, cv::Mat* storage);

  BlockMatchOptions options_;
  int max_corners_, grid_cols_, grid_rows_, border_px_;
  BlockMatchStats stats_;
  cv::Mat half_last_, half_tmp_, half_cur_, eig_;
  int64_t last_t_ns_ = -1;
  uint64_t last_seq_ = 0;
  const uchar* last_data_ = nullptr;
};

/// Shi-Tomasi corners of `gray` (cv::cornerMinEigenVal), the strongest of each grid cell with
/// min eigenvalue >= quality * maximum, at least `border_px` from the border (integer pixels).
std::vector<cv::Point> detectMinEigenCorners(const cv::Mat& gray, double quality, int max_corners,
                                             int grid_cols, int grid_rows, int border_px,
                                             cv::Mat* eig_storage);

}  // namespace vcalib

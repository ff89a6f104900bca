// Road features and their disparities in the rectified pair (Miksch et al. 2010 eq. 18-24):
// horizontal-gradient features, NMS, 1-D SSD search around a predicted disparity, sub-pixel.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace vcalib {

/// Tunables of the road-disparity stage (see docs/estimator.md, "Per-pair stages").
struct DisparityOptions {
  int block_half_width_px = 6;   ///< SSD block half width b (eq. 18), px
  int block_half_height_px = 2;  ///< rows above/below added to the block, px
  int row_step_px = 2;           ///< feature rows are searched every row_step_px
  int nms_radius_px = 4;         ///< non-maximum suppression along the row, px
  double min_gradient = 8.0;     ///< |I(x+1) - I(x-1)| of a feature, grey levels
  double min_texture = 60.0;     ///< mean squared gradient over the block, grey^2
  int max_features = 400;        ///< spread over a grid of cells
  int grid_cols = 8, grid_rows = 6;
  double search_margin_frac = 0.3;  ///< predicted range: d_pred (1 +- frac) +- margin_px
  double search_margin_px = 4.0;
  double max_disparity_frac = 0.5;  ///< unknown speed: search |d| up to this x width
  double min_disparity_px = 1.0;    ///< eq. 22: |d| at least this (static camera, own shadow)
  double uniqueness_ratio = 0.8;    ///< best SSD < ratio * second best (|dd| >= 2)
  double max_lr_error_px = 1.0;     ///< left-right consistency, px
  int subpixel_iterations = 3;      ///< eq. 20 Gauss-Newton steps

  bool isValid(std::string* why) const;
};

/// One road feature: position in the previous rectified image and its disparity (px).
struct RoadMatch {
  double x = 0, y = 0;  ///< previous rectified image, px
  double d = 0;         ///< x' = x + d in the current rectified image, px (< 0 moving forward)
};

/// Counts of the candidate features and why they were dropped.
struct DisparityStats {
  int candidates = 0;
  int low_texture = 0;
  int out_of_range = 0;  ///< best match on the border of the search range or outside the mask
  int not_unique = 0;
  int lr_inconsistent = 0;
  int small_disparity = 0;  ///< eq. 22
  int wrong_direction = 0;  ///< eq. 23 (e.g. overtaking vehicles)
};

/// Affine disparity prediction d(y) = a y + b (px, rectified rows), from speed and the prior.
struct DisparityPrediction {
  double a = 0, b = 0;
};

/// Detects features in rect_prev (inside valid) and finds their disparities in rect_cur.
/// Without a prediction, searches d in [-max_disparity_frac * width, -min_disparity_px].
std::vector<RoadMatch> matchRoadFeatures(const cv::Mat& rect_prev, const cv::Mat& rect_cur,
                                         const cv::Mat& valid,
                                         const std::optional<DisparityPrediction>& prediction,
                                         const DisparityOptions& options, DisparityStats* stats);

}  // namespace vcalib

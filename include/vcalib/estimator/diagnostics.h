// Per-frame-pair diagnostics of the estimator, for visualisation and timing.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace vcalib {

/// Per-frame-pair details for visualisation and diagnostics (filled only when asked for).
struct PairDiagnostics {
  std::vector<Eigen::Vector2d> flow_prev_px, flow_cur_px;  ///< tracked points, original image
  std::vector<bool> flow_inlier;                           ///< epipolar inlier flags
  std::vector<Eigen::Vector2d> road_prev_px, road_cur_px;  ///< road features, original image
  std::vector<bool> road_inlier;                           ///< homography inlier flags
  std::vector<Eigen::Vector2d> road_roi_px;                ///< road ROI polygon, original image
  bool measurement_ok = false;
  std::string rejection;              ///< reason when !measurement_ok
  double stage_ms[4] = {0, 0, 0, 0};  ///< features+tracking, epipolar, rectify+disparity, rotation
};

}  // namespace vcalib

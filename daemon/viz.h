// --viz pictures: frame-pair overlays (tracks, road features, horizon, lanes) and convergence
// plots.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "daemon/timeline.h"
#include "vcalib/estimator/calibration.h"
#include "vcalib/estimator/camera_model.h"
#include "vcalib/estimator/diagnostics.h"
#include "vcalib/estimator/mounting.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

/// Colours of the --viz pictures (BGR), shared by the drawings and their legends.
namespace viz_colours {
inline const cv::Scalar kInlier{0, 200, 0};         ///< epipolar inlier tracks
inline const cv::Scalar kOutlier{0, 0, 230};        ///< epipolar outlier tracks
inline const cv::Scalar kRoadInlier{255, 160, 0};   ///< road features, homography inliers
inline const cv::Scalar kRoadOutlier{200, 0, 200};  ///< road features, outliers
inline const cv::Scalar kRoadRoi{0, 220, 220};      ///< road region polygon
inline const cv::Scalar kHorizon{255, 255, 0};      ///< horizon (vanishing line of the road)
inline const cv::Scalar kLane{0, 140, 255};         ///< lane-direction lines and vanishing point
}  // namespace viz_colours

/// Options of drawPairViz.
struct PairVizOptions {
  /// Lateral offsets (VCS y, m) of the lane-direction lines drawn on the road plane.
  std::vector<double> lane_offsets_m = {-5.25, -1.75, 1.75, 5.25};
  double lane_range_m = 150.0;    ///< lines drawn for VCS x in [-range, range]
  double assumed_height_m = 1.2;  ///< used for the lane lines while the height is unknown
  bool draw_text = true;          ///< the status text box
  int64_t t_origin_ns = 0;        ///< the text box shows the frame time minus this (the start)

  bool isValid(std::string* why) const;
};

/// Colour picture of one frame pair: flow tracks (epipolar inliers green, outliers red), the
/// road ROI polygon, road features (inliers / outliers), the horizon and the lane-direction
/// lines (vanishing point of the VCS x axis, lines y = const on the road) projected with the
/// current estimate, and a text box with status, angles and height. Never throws; an empty
/// frame gives a black image of the camera's size.
cv::Mat drawPairViz(const Frame& cur, const PairDiagnostics& diag, const Calibration& cal,
                    const CameraModel& cam, const PairVizOptions& options = {});

/// Options of drawConvergencePlot.
struct ConvergencePlotOptions {
  int width_px = 1200;
  int height_px = 900;
  std::string title = "vcalib convergence";
  std::optional<Mounting> reference;  ///< nominal or true mounting, drawn dashed when set
  /// Time axis origin on the timeline's clock, s: the axis shows seconds from it (replay: the
  /// recording's first frame). Empty: the first timeline entry.
  std::optional<double> t_origin_s;

  bool isValid(std::string* why) const;
};

/// Yaw, pitch, roll and height (each with its band: the 95% interval where the filter has an
/// uncertainty (IEKF), else the measurements' +-spread) against time in seconds from the
/// start (ConvergencePlotOptions::t_origin_s), one panel each, with axes, ticks, labels, a legend
/// and the status as a coloured strip. Never throws.
cv::Mat drawConvergencePlot(const std::vector<TimelineEntry>& timeline,
                            const ConvergencePlotOptions& options = {});

/// Tick positions for [lo, hi]: multiples of a 1-2-5 step giving about target_count ticks.
std::vector<double> niceTicks(double lo, double hi, int target_count);

/// Writes img as PNG; false (and *why naming the path) on failure.
bool writeVizPng(const std::string& path, const cv::Mat& img, std::string* why);

}  // namespace vcalib

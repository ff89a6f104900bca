// --viz pictures: frame-pair overlays (tracks, road features, horizon, lanes), and the PNG writer.
#include "daemon/viz.h"
#include "daemon/viz_draw.h"
#include "vcalib/drivers/string_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vcalib {

namespace {

using viz_draw::finite;
using viz_draw::fixedPoint;
using viz_draw::kShift;
using viz_draw::kShiftScale;
using viz_draw::kZ95;

// Projects camera-frame points, refusing those behind the camera or so far outside the image
// that the distortion polynomial is no longer meaningful.
class SafeProjector {
 public:
  explicit SafeProjector(const CameraModel& cam) : cam_(cam) {
    ok_ = cam.isValid(nullptr);
    if (!ok_) return;
    const std::array<Eigen::Vector2d, 4> corners = {
        Eigen::Vector2d(0, 0), Eigen::Vector2d(cam.width, 0), Eigen::Vector2d(0, cam.height),
        Eigen::Vector2d(cam.width, cam.height)};
    for (const Eigen::Vector2d& c : corners) {
      const Eigen::Vector2d n = cam.normalize(c);
      if (finite(n)) max_radius_ = std::max(max_radius_, n.norm());
    }
    max_radius_ *= 1.5;
    ok_ = max_radius_ > 0;
  }
  bool ok() const { return ok_; }
  bool project(const Eigen::Vector3d& p_C, Eigen::Vector2d* px) const {
    if (!ok_ || !(p_C.z() > 1e-9)) return false;
    const Eigen::Vector2d n = p_C.head<2>() / p_C.z();
    if (!finite(n) || n.norm() > max_radius_) return false;
    *px = cam_.project(n);
    return finite(*px);
  }

 private:
  const CameraModel& cam_;
  double max_radius_ = 0;
  bool ok_ = false;
};

// Draws the projections of a sampled 3-D curve as polylines, broken where points are invalid.
void drawCurve(cv::Mat& img, const SafeProjector& proj, const std::vector<Eigen::Vector3d>& pts_C,
               const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> run;
  auto flush = [&] {
    if (run.size() >= 2) cv::polylines(img, run, false, colour, thickness, cv::LINE_AA, kShift);
    run.clear();
  };
  for (const Eigen::Vector3d& p : pts_C) {
    Eigen::Vector2d px;
    if (proj.project(p, &px)) {
      run.push_back(fixedPoint(px));
    } else {
      flush();
    }
  }
  flush();
}

void drawHorizonAndLanes(cv::Mat& img, const Calibration& cal, const CameraModel& cam,
                         const PairVizOptions& opt) {
  const SafeProjector proj(cam);
  if (!proj.ok() || !cal.R_VtoC.allFinite()) return;
  const Eigen::Matrix3d& R = cal.R_VtoC;
  const int thick = std::max(1, img.cols / 640);

  // Horizon: directions parallel to the road plane.
  std::vector<Eigen::Vector3d> horizon;
  constexpr int kHorizonSamples = 720;
  for (int i = 0; i <= kHorizonSamples; ++i) {
    const double a = 2 * M_PI * i / kHorizonSamples;
    horizon.push_back(R * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
  }
  drawCurve(img, proj, horizon, viz_colours::kHorizon, thick);

  // Lane-direction lines y = const on the road plane z = 0.
  const double h = cal.height_m.value_or(opt.assumed_height_m);
  constexpr int kLaneSamples = 400;
  for (double y : opt.lane_offsets_m) {
    std::vector<Eigen::Vector3d> line;
    for (int i = 0; i <= kLaneSamples; ++i) {
      const double x = -opt.lane_range_m + 2 * opt.lane_range_m * i / kLaneSamples;
      line.push_back(R * Eigen::Vector3d(x, y, -h));
    }
    drawCurve(img, proj, line, viz_colours::kLane, thick);
  }

  // Vanishing point of the VCS x axis (focus of expansion, or of contraction for a rear camera).
  for (double sign : {1.0, -1.0}) {
    Eigen::Vector2d vp;
    if (!proj.project(R * Eigen::Vector3d(sign, 0, 0), &vp)) continue;
    const int r = 6 * thick;
    const cv::Point c = fixedPoint(vp);
    const int rs = r * static_cast<int>(kShiftScale);
    cv::circle(img, c, rs, viz_colours::kLane, thick, cv::LINE_AA, kShift);
    cv::line(img, c - cv::Point(2 * rs, 0), c + cv::Point(2 * rs, 0), viz_colours::kLane, thick,
             cv::LINE_AA, kShift);
    cv::line(img, c - cv::Point(0, 2 * rs), c + cv::Point(0, 2 * rs), viz_colours::kLane, thick,
             cv::LINE_AA, kShift);
  }
}

void drawTracks(cv::Mat& img, const std::vector<Eigen::Vector2d>& prev,
                const std::vector<Eigen::Vector2d>& cur, const std::vector<bool>& inlier,
                const cv::Scalar& in_colour, const cv::Scalar& out_colour, int radius) {
  const size_t n = std::min(prev.size(), cur.size());
  // Outliers first so that inliers stay visible where they overlap.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < n; ++i) {
      const bool in = i < inlier.size() && inlier[i];
      if (in != (pass == 1)) continue;
      if (!finite(prev[i]) || !finite(cur[i])) continue;
      const cv::Scalar& colour = in ? in_colour : out_colour;
      cv::line(img, fixedPoint(prev[i]), fixedPoint(cur[i]), colour, 1, cv::LINE_AA, kShift);
      cv::circle(img, fixedPoint(cur[i]), radius * static_cast<int>(kShiftScale), colour,
                 cv::FILLED, cv::LINE_AA, kShift);
    }
  }
}

int countTrue(const std::vector<bool>& v, size_t n) {
  int c = 0;
  for (size_t i = 0; i < std::min(n, v.size()); ++i) c += v[i] ? 1 : 0;
  return c;
}

// Draws lines of text in a dark translucent box at the top-left corner; segments of one line may
// have their own colours.
struct TextSegment {
  std::string text;
  cv::Scalar colour;
};
void drawTextBox(cv::Mat& img, const std::vector<std::vector<TextSegment>>& lines) {
  const double scale = std::max(0.4, img.cols / 1800.0);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  int baseline = 0;
  const cv::Size line_size = cv::getTextSize("Ag", font, scale, 1, &baseline);
  const int line_h = line_size.height + baseline + 4;
  int width = 0;
  for (const auto& line : lines) {
    int w = 0;
    for (const TextSegment& s : line) w += cv::getTextSize(s.text, font, scale, 1, &baseline).width;
    width = std::max(width, w);
  }
  const cv::Rect box = cv::Rect(0, 0, width + 16, line_h * static_cast<int>(lines.size()) + 10) &
                       cv::Rect(0, 0, img.cols, img.rows);
  if (box.area() <= 0) return;
  cv::Mat roi = img(box);
  roi.convertTo(roi, -1, 0.35, 0);  // darken
  int y = 5 + line_size.height + 2;
  for (const auto& line : lines) {
    int x = 8;
    for (const TextSegment& s : line) {
      cv::putText(img, s.text, cv::Point(x, y), font, scale, s.colour, 1, cv::LINE_AA);
      x += cv::getTextSize(s.text, font, scale, 1, &baseline).width;
    }
    y += line_h;
  }
}

}  // namespace

bool PairVizOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(lane_range_m > 0) || !std::isfinite(lane_range_m))
    return fail("viz: lane_range_m must be positive");
  if (!(assumed_height_m > 0) || !std::isfinite(assumed_height_m))
    return fail("viz: assumed_height_m must be positive");
  for (double y : lane_offsets_m)
    if (!std::isfinite(y)) return fail("viz: lane_offsets_m must be finite");
  return true;
}

cv::Mat drawPairViz(const Frame& cur, const PairDiagnostics& diag, const Calibration& cal,
                    const CameraModel& cam, const PairVizOptions& options) {
  cv::Mat img;
  try {
    if (cur.gray.empty()) {
      img = cv::Mat(std::max(cam.height, 1), std::max(cam.width, 1), CV_8UC3, cv::Scalar::all(0));
    } else if (cur.gray.channels() == 1) {
      cv::Mat gray8;
      cur.gray.convertTo(gray8, CV_8U);
      cv::cvtColor(gray8, img, cv::COLOR_GRAY2BGR);
    } else {
      cur.gray.convertTo(img, CV_8U);
      if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
      if (img.channels() != 3) img = cv::Mat(img.rows, img.cols, CV_8UC3, cv::Scalar::all(0));
    }
    const PairVizOptions opt = options.isValid(nullptr) ? options : PairVizOptions{};
    drawHorizonAndLanes(img, cal, cam, opt);
    if (diag.road_roi_px.size() >= 3) {
      std::vector<cv::Point> roi;
      for (const Eigen::Vector2d& p : diag.road_roi_px)
        if (finite(p)) roi.push_back(fixedPoint(p));
      if (roi.size() >= 3)
        cv::polylines(img, roi, true, viz_colours::kRoadRoi, std::max(1, img.cols / 640),
                      cv::LINE_AA, kShift);
    }
    drawTracks(img, diag.road_prev_px, diag.road_cur_px, diag.road_inlier, viz_colours::kRoadInlier,
               viz_colours::kRoadOutlier, 3);
    drawTracks(img, diag.flow_prev_px, diag.flow_cur_px, diag.flow_inlier, viz_colours::kInlier,
               viz_colours::kOutlier, 2);

    if (opt.draw_text) {
      const cv::Scalar white(255, 255, 255);
      const size_t nf = std::min(diag.flow_prev_px.size(), diag.flow_cur_px.size());
      const size_t nr = std::min(diag.road_prev_px.size(), diag.road_cur_px.size());
      std::vector<std::vector<TextSegment>> lines;
      lines.push_back({{stringPrintf("t %.3f s  %s  progress %.0f%%",
                                     static_cast<double>(cur.t_ns - opt.t_origin_ns) * 1e-9,
                                     toString(cal.status), cal.progress_pct),
                        white}});
      lines.push_back({{stringPrintf("yaw %+.2f  pitch %+.2f  roll %+.2f deg", cal.mount.yaw_deg,
                                     cal.mount.pitch_deg, cal.mount.roll_deg),
                        white}});
      lines.push_back({{cal.height_m ? stringPrintf("height %.3f m", *cal.height_m)
                                     : stringPrintf("height unknown (lanes drawn for %.2f m)",
                                                    opt.assumed_height_m),
                        white}});
      const bool interval = cal.std_deg.allFinite();
      const Eigen::Vector3d band = interval ? Eigen::Vector3d(kZ95 * cal.std_deg) : cal.spread_deg;
      lines.push_back(
          {{stringPrintf("%s %.2f %.2f %.2f deg  measurements %lld", interval ? "95% +-" : "spread",
                         band.x(), band.y(), band.z(), static_cast<long long>(cal.measurements)),
            white}});
      lines.push_back(
          {{diag.measurement_ok
                ? std::string("pair: measurement accepted")
                : "pair rejected: " + (diag.rejection.empty() ? std::string("-") : diag.rejection),
            diag.measurement_ok ? viz_colours::kInlier : viz_colours::kOutlier}});
      lines.push_back(
          {{stringPrintf("tracks %zu (%d inliers)  road %zu (%d inliers)", nf,
                         countTrue(diag.flow_inlier, nf), nr, countTrue(diag.road_inlier, nr)),
            white}});
      lines.push_back({{"inlier ", viz_colours::kInlier},
                       {"outlier ", viz_colours::kOutlier},
                       {"road ", viz_colours::kRoadInlier},
                       {"road-outlier ", viz_colours::kRoadOutlier},
                       {"roi ", viz_colours::kRoadRoi},
                       {"horizon ", viz_colours::kHorizon},
                       {"lanes", viz_colours::kLane}});
      drawTextBox(img, lines);
    }
  } catch (const cv::Exception&) {
    // Drawing must never take the daemon down; return what was drawn so far.
    if (img.empty()) img = cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(0));
  }
  return img;
}

bool writeVizPng(const std::string& path, const cv::Mat& img, std::string* why) {
  try {
    if (img.empty()) {
      if (why) *why = path + ": nothing to write (empty image)";
      return false;
    }
    if (!cv::imwrite(path, img)) {
      if (why) *why = path + ": cannot write PNG (folder missing or not writable?)";
      return false;
    }
  } catch (const cv::Exception& e) {
    if (why) *why = path + ": " + e.what();
    return false;
  }
  return true;
}

}  // namespace vcalib

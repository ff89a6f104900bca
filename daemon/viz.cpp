// --viz pictures: frame-pair overlays (tracks, road features, horizon, lanes) and convergence
// plots.
#include "daemon/viz.h"
#include "drivers/string_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vcalib {

namespace {

constexpr int kShift = 4;  // sub-pixel bits for cv drawing
constexpr double kShiftScale = 1 << kShift;
constexpr double kZ95 = 1.959964;  // two-sided 95% quantile of the normal distribution

bool finite(const Eigen::Vector2d& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y());
}

// A fixed-point point for sub-pixel drawing; callers keep coordinates within a few image sizes.
cv::Point fixedPoint(const Eigen::Vector2d& p) {
  const double lim = 1e6;
  if (!finite(p)) return {0, 0};
  return {static_cast<int>(std::lround(std::clamp(p.x(), -lim, lim) * kShiftScale)),
          static_cast<int>(std::lround(std::clamp(p.y(), -lim, lim) * kShiftScale))};
}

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

std::vector<double> niceTicks(double lo, double hi, int target_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 0) return {lo};
  const double raw = (hi - lo) / std::max(target_count, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
    if (ticks.size() > 100) break;
  }
  return ticks;
}

bool ConvergencePlotOptions::isValid(std::string* why) const {
  if (width_px < 400 || height_px < 400 || width_px > 10000 || height_px > 10000) {
    if (why) *why = "viz: plot size must be within 400..10000 px";
    return false;
  }
  return true;
}

namespace {

// One panel of the convergence plot: a data rectangle with linear axes.
struct Panel {
  cv::Rect rect;
  double t0 = 0, t1 = 1, v0 = 0, v1 = 1;
  double x(double t) const { return rect.x + (t - t0) / (t1 - t0) * rect.width; }
  double y(double v) const { return rect.y + rect.height - (v - v0) / (v1 - v0) * rect.height; }
  cv::Point at(double t, double v) const { return fixedPoint(Eigen::Vector2d(x(t), y(v))); }
};

cv::Scalar statusColour(CalibrationStatus s) {
  switch (s) {
    case CalibrationStatus::kCalibrating:
      return {0, 200, 255};
    case CalibrationStatus::kCalibrated:
      return {0, 170, 0};
    case CalibrationStatus::kRecalibrating:
      return {0, 120, 255};
    case CalibrationStatus::kInvalid:
      return {0, 0, 220};
    case CalibrationStatus::kUncalibrated:
      break;
  }
  return {170, 170, 170};
}

std::string tickLabel(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  return stringPrintf("%.*f", decimals, v);
}

void dashedLine(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int dashes = std::max(1, static_cast<int>(len / 12));
  for (int i = 0; i < dashes; ++i) {
    const double s0 = static_cast<double>(i) / dashes, s1 = (i + 0.5) / dashes;
    cv::line(img, a + (b - a) * s0, a + (b - a) * s1, colour, 1, cv::LINE_AA);
  }
}

struct Series {
  std::string label;
  cv::Scalar colour;
  std::vector<double> value;   // NaN = no value
  std::vector<double> spread;  // half width of the band (0 = none)
  std::optional<double> reference;
  double min_span;
};

void drawPanel(cv::Mat& img, const Panel& p, const Series& s, const std::vector<double>& t,
               bool x_labels) {
  const cv::Scalar axis(60, 60, 60), grid(225, 225, 225), text(30, 30, 30);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double fs = 0.45;
  cv::rectangle(img, p.rect, cv::Scalar(255, 255, 255), cv::FILLED);
  // Grid and ticks.
  const std::vector<double> yt = niceTicks(p.v0, p.v1, 5);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : std::max(p.v1 - p.v0, 1e-6);
  for (double v : yt) {
    const int y = static_cast<int>(std::lround(p.y(v)));
    cv::line(img, {p.rect.x, y}, {p.rect.x + p.rect.width, y}, grid, 1);
    cv::line(img, {p.rect.x - 5, y}, {p.rect.x, y}, axis, 1);
    const std::string l = tickLabel(v, ystep);
    int base = 0;
    const cv::Size ts = cv::getTextSize(l, font, fs, 1, &base);
    cv::putText(img, l, {p.rect.x - 8 - ts.width, y + ts.height / 2}, font, fs, text, 1,
                cv::LINE_AA);
  }
  const std::vector<double> xt = niceTicks(p.t0, p.t1, 8);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : std::max(p.t1 - p.t0, 1e-6);
  for (double tv : xt) {
    const int x = static_cast<int>(std::lround(p.x(tv)));
    cv::line(img, {x, p.rect.y}, {x, p.rect.y + p.rect.height}, grid, 1);
    cv::line(img, {x, p.rect.y + p.rect.height}, {x, p.rect.y + p.rect.height + 5}, axis, 1);
    if (x_labels) {
      const std::string l = tickLabel(tv, xstep);
      int base = 0;
      const cv::Size ts = cv::getTextSize(l, font, fs, 1, &base);
      cv::putText(img, l, {x - ts.width / 2, p.rect.y + p.rect.height + 8 + ts.height}, font, fs,
                  text, 1, cv::LINE_AA);
    }
  }
  // Spread band first, then the value line on top, each per contiguous run of values.
  const cv::Scalar band = s.colour * 0.35 + cv::Scalar(255, 255, 255) * 0.65;
  std::vector<cv::Point> upper, lower;
  auto flushBand = [&] {
    if (upper.size() >= 2) {
      std::vector<cv::Point> poly = upper;
      poly.insert(poly.end(), lower.rbegin(), lower.rend());
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, band, cv::LINE_AA, kShift);
    }
    upper.clear();
    lower.clear();
  };
  for (size_t i = 0; i < t.size(); ++i) {
    const double v = s.value[i], w = s.spread[i];
    if (!std::isfinite(v) || !std::isfinite(t[i]) || !std::isfinite(w) || !(w > 0)) {
      flushBand();
      continue;
    }
    upper.push_back(p.at(t[i], v + w));
    lower.push_back(p.at(t[i], v - w));
  }
  flushBand();
  std::vector<cv::Point> line;
  auto flushLine = [&] {
    if (line.size() >= 2) {
      cv::polylines(img, line, false, s.colour, 2, cv::LINE_AA, kShift);
    } else if (line.size() == 1) {
      cv::circle(img, line[0], 3 * static_cast<int>(kShiftScale), s.colour, cv::FILLED, cv::LINE_AA,
                 kShift);
    }
    line.clear();
  };
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(s.value[i]) || !std::isfinite(t[i])) {
      flushLine();
      continue;
    }
    line.push_back(p.at(t[i], s.value[i]));
  }
  flushLine();
  if (s.reference && std::isfinite(*s.reference))
    dashedLine(img, {static_cast<double>(p.rect.x), p.y(*s.reference)},
               {static_cast<double>(p.rect.x + p.rect.width), p.y(*s.reference)},
               cv::Scalar(80, 80, 80));
  cv::rectangle(img, p.rect, axis, 1);
  cv::putText(img, s.label, {p.rect.x + 8, p.rect.y + 18}, font, 0.55, s.colour, 1, cv::LINE_AA);
}

}  // namespace

cv::Mat drawConvergencePlot(const std::vector<TimelineEntry>& timeline,
                            const ConvergencePlotOptions& options) {
  const ConvergencePlotOptions opt = options.isValid(nullptr) ? options : ConvergencePlotOptions{};
  cv::Mat img(opt.height_px, opt.width_px, CV_8UC3, cv::Scalar(245, 245, 245));
  try {
    const int font = cv::FONT_HERSHEY_SIMPLEX;
    const cv::Scalar text(30, 30, 30);
    cv::putText(img, opt.title, {20, 28}, font, 0.7, text, 2, cv::LINE_AA);
    // Legend.
    int lx = 20;
    const int ly = 52;
    auto legend = [&](const std::string& label, const cv::Scalar& c, bool block) {
      if (block) {
        cv::rectangle(img, {lx, ly - 10}, {lx + 18, ly + 2}, c, cv::FILLED);
      } else {
        cv::line(img, {lx, ly - 4}, {lx + 18, ly - 4}, c, 2, cv::LINE_AA);
      }
      cv::putText(img, label, {lx + 24, ly}, font, 0.45, text, 1, cv::LINE_AA);
      int base = 0;
      lx += 24 + cv::getTextSize(label, font, 0.45, 1, &base).width + 18;
    };
    legend("estimate", cv::Scalar(0, 0, 0), false);
    // The band: the 95% interval of a filter with an uncertainty (IEKF), else the measurements'
    // spread (paper003).
    const bool intervals =
        std::any_of(timeline.begin(), timeline.end(),
                    [](const TimelineEntry& e) { return e.std_deg.allFinite(); });
    legend(intervals ? "95% interval" : "+- spread", cv::Scalar(200, 200, 200), true);
    if (opt.reference) {
      dashedLine(img, {static_cast<double>(lx), ly - 4.0}, {lx + 18.0, ly - 4.0},
                 cv::Scalar(80, 80, 80));
      cv::putText(img, "reference", {lx + 24, ly}, font, 0.45, text, 1, cv::LINE_AA);
      int base = 0;
      lx += 24 + cv::getTextSize("reference", font, 0.45, 1, &base).width + 18;
    }
    for (CalibrationStatus s : {CalibrationStatus::kUncalibrated, CalibrationStatus::kCalibrating,
                                CalibrationStatus::kCalibrated, CalibrationStatus::kRecalibrating,
                                CalibrationStatus::kInvalid})
      legend(toString(s), statusColour(s), true);

    if (timeline.empty()) {
      cv::putText(img, "no timeline entries (no calibration update was published)",
                  {40, opt.height_px / 2}, font, 0.7, text, 1, cv::LINE_AA);
      return img;
    }

    // Data.
    std::vector<double> t;
    std::array<Series, 4> series = {
        Series{"yaw (deg)", cv::Scalar(200, 90, 0), {}, {}, {}, 0.2},
        Series{"pitch (deg)", cv::Scalar(0, 140, 0), {}, {}, {}, 0.2},
        Series{"roll (deg)", cv::Scalar(30, 30, 200), {}, {}, {}, 0.2},
        Series{"height (m)", cv::Scalar(140, 0, 140), {}, {}, {}, 0.05}};
    // Seconds from the start: the recording's clock may be epoch time (KITTI), whose ticks
    // would read 1317042145.
    double origin = opt.t_origin_s.value_or(NAN);
    for (const TimelineEntry& e : timeline)
      if (!std::isfinite(origin) && std::isfinite(e.t_s)) origin = e.t_s;
    if (!std::isfinite(origin)) origin = 0.0;
    for (const TimelineEntry& e : timeline) {
      t.push_back(e.t_s - origin);
      const double angles[3] = {e.mount.yaw_deg, e.mount.pitch_deg, e.mount.roll_deg};
      const bool interval = e.std_deg.allFinite();
      for (int k = 0; k < 3; ++k) {
        series[k].value.push_back(angles[k]);
        series[k].spread.push_back(interval ? kZ95 * e.std_deg[k] : e.spread_deg[k]);
      }
      series[3].value.push_back(e.height_m ? *e.height_m : std::nan(""));
      series[3].spread.push_back(interval && std::isfinite(e.height_std_m) ? kZ95 * e.height_std_m
                                                                           : 0.0);
    }
    if (opt.reference) {
      series[0].reference = opt.reference->angles.yaw_deg;
      series[1].reference = opt.reference->angles.pitch_deg;
      series[2].reference = opt.reference->angles.roll_deg;
      series[3].reference = opt.reference->height_m;
    }
    double t0 = INFINITY, t1 = -INFINITY;
    for (double v : t)
      if (std::isfinite(v)) t0 = std::min(t0, v), t1 = std::max(t1, v);
    if (!std::isfinite(t0)) t0 = 0, t1 = 1;
    if (t1 - t0 < 1e-6) t0 -= 0.5, t1 += 0.5;

    // Layout: four panels and a status strip.
    const int left = 90, right = 30, top = 75, bottom = 55, gap = 22, strip_h = 14;
    const int panel_h = (opt.height_px - top - bottom - strip_h - 4 * gap) / 4;
    const int panel_w = opt.width_px - left - right;
    for (int k = 0; k < 4; ++k) {
      Series& s = series[k];
      double lo = INFINITY, hi = -INFINITY;
      for (size_t i = 0; i < s.value.size(); ++i) {
        if (!std::isfinite(s.value[i])) continue;
        const double w = std::isfinite(s.spread[i]) ? std::max(0.0, s.spread[i]) : 0.0;
        lo = std::min(lo, s.value[i] - w);
        hi = std::max(hi, s.value[i] + w);
      }
      if (s.reference && std::isfinite(*s.reference)) {
        lo = std::min(lo, *s.reference);
        hi = std::max(hi, *s.reference);
      }
      if (!std::isfinite(lo)) lo = 0, hi = 1;
      const double pad = std::max((hi - lo) * 0.08, 0.0);
      lo -= pad, hi += pad;
      if (hi - lo < s.min_span) {
        const double c = 0.5 * (lo + hi);
        lo = c - 0.5 * s.min_span, hi = c + 0.5 * s.min_span;
      }
      Panel p;
      p.rect = cv::Rect(left, top + k * (panel_h + gap), panel_w, panel_h);
      p.t0 = t0, p.t1 = t1, p.v0 = lo, p.v1 = hi;
      drawPanel(img, p, s, t, false);
      if (k == 3 &&
          std::none_of(s.value.begin(), s.value.end(), [](double v) { return std::isfinite(v); }))
        cv::putText(img, "height unknown (no vehicle speed)",
                    {p.rect.x + p.rect.width / 3, p.rect.y + p.rect.height / 2}, font, 0.55, text,
                    1, cv::LINE_AA);
    }
    // Status strip under the panels, with the time axis labels.
    Panel strip;
    strip.rect = cv::Rect(left, top + 4 * (panel_h + gap), panel_w, strip_h);
    strip.t0 = t0, strip.t1 = t1;
    for (size_t i = 0; i < timeline.size(); ++i) {
      if (!std::isfinite(t[i])) continue;
      const double ta = t[i];
      const double tb = i + 1 < timeline.size() && std::isfinite(t[i + 1]) ? t[i + 1] : t1;
      const int xa = static_cast<int>(std::floor(strip.x(ta)));
      const int xb = std::max(xa + 1, static_cast<int>(std::ceil(strip.x(tb))));
      cv::rectangle(img, cv::Rect(xa, strip.rect.y, xb - xa, strip_h) & strip.rect,
                    statusColour(timeline[i].status), cv::FILLED);
    }
    cv::rectangle(img, strip.rect, cv::Scalar(60, 60, 60), 1);
    const std::vector<double> xt = niceTicks(t0, t1, 8);
    const double xstep = xt.size() > 1 ? xt[1] - xt[0] : std::max(t1 - t0, 1e-6);
    for (double tv : xt) {
      const std::string l = tickLabel(tv, xstep);
      int base = 0;
      const cv::Size ts = cv::getTextSize(l, font, 0.45, 1, &base);
      const int x = static_cast<int>(std::lround(strip.x(tv)));
      cv::putText(img, l, {x - ts.width / 2, strip.rect.y + strip_h + 6 + ts.height}, font, 0.45,
                  text, 1, cv::LINE_AA);
    }
    cv::putText(img, "time from the start (s)", {left + panel_w / 2 - 90, opt.height_px - 12}, font,
                0.5, text, 1, cv::LINE_AA);
  } catch (const cv::Exception&) {
    // Drawing must never take the daemon down; return what was drawn so far.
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

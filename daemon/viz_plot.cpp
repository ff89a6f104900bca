// --viz convergence plots: yaw, pitch, roll and height against time, with 95% or spread bands.
#include "daemon/viz.h"
#include "daemon/viz_draw.h"
#include "vcalib/drivers/string_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

namespace vcalib {

using viz_draw::fixedPoint;
using viz_draw::kShift;
using viz_draw::kShiftScale;
using viz_draw::kZ95;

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

}  // namespace vcalib

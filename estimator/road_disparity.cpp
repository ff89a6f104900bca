// Road feature extraction (gradient + NMS) and 1-D SSD disparity with sub-pixel refinement.
#include "estimator/road_disparity.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace vcalib {

bool DisparityOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (block_half_width_px < 1 || block_half_height_px < 0)
    return fail("disparity.block_half_width_px must be >= 1, block_half_height_px >= 0");
  if (row_step_px < 1) return fail("disparity.row_step_px must be >= 1");
  if (nms_radius_px < 1) return fail("disparity.nms_radius_px must be >= 1");
  if (!(min_gradient >= 0) || !(min_texture >= 0))
    return fail("disparity.min_gradient and min_texture must be >= 0");
  if (max_features < 2) return fail("disparity.max_features must be >= 2");
  if (grid_cols < 1 || grid_rows < 1) return fail("disparity.grid_cols, grid_rows must be >= 1");
  if (!(search_margin_frac >= 0) || !(search_margin_px >= 1))
    return fail("disparity.search_margin_frac must be >= 0 and search_margin_px >= 1");
  if (!(max_disparity_frac > 0 && max_disparity_frac <= 1))
    return fail("disparity.max_disparity_frac must be in (0, 1]");
  if (!(min_disparity_px >= 0)) return fail("disparity.min_disparity_px must be >= 0");
  if (!(uniqueness_ratio > 0 && uniqueness_ratio <= 1))
    return fail("disparity.uniqueness_ratio must be in (0, 1]");
  if (!(max_lr_error_px > 0)) return fail("disparity.max_lr_error_px must be > 0");
  if (subpixel_iterations < 0) return fail("disparity.subpixel_iterations must be >= 0");
  return true;
}

namespace {

struct Candidate {
  int x, y;
  float strength;
};

// SSD between the block of a at (xa, y) and the block of b at (xb, y).
inline int ssd(const cv::Mat& a, const cv::Mat& b, int xa, int xb, int y, int bw, int bh) {
  int s = 0;
  for (int j = -bh; j <= bh; ++j) {
    const uint8_t* pa = a.ptr<uint8_t>(y + j) + xa;
    const uint8_t* pb = b.ptr<uint8_t>(y + j) + xb;
    for (int i = -bw; i <= bw; ++i) {
      const int e = pa[i] - pb[i];
      s += e * e;
    }
  }
  return s;
}

// True if the row segment [x0, x1] of mask rows y-bh..y+bh is entirely valid.
inline bool maskOk(const cv::Mat& valid, int x0, int x1, int y, int bh) {
  if (x0 < 0 || x1 >= valid.cols) return false;
  for (int j = -bh; j <= bh; j += std::max(bh, 1)) {
    const uint8_t* m = valid.ptr<uint8_t>(y + j);
    if (!m[x0] || !m[x1] || !m[(x0 + x1) / 2]) return false;
  }
  return true;
}

inline double sampleRow(const uint8_t* row, double x) {
  const int x0 = static_cast<int>(std::floor(x));
  const double t = x - x0;
  return row[x0] * (1 - t) + row[x0 + 1] * t;
}

// Best integer disparity of block (x, y) of a within [lo, hi] in b; second best at |dd| >= 2.
struct Search {
  int best_d = 0, best = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max();
  bool found = false;
};
Search searchRow(const cv::Mat& a, const cv::Mat& b, const cv::Mat& valid_b, int x, int y, int lo,
                 int hi, int bw, int bh) {
  Search s;
  for (int d = lo; d <= hi; ++d) {
    if (!maskOk(valid_b, x + d - bw - 3, x + d + bw + 3, y, bh)) continue;
    const int v = ssd(a, b, x, x + d, y, bw, bh);
    if (v < s.best) {
      if (s.found && std::abs(d - s.best_d) >= 2) s.second = std::min(s.second, s.best);
      s.best = v;
      s.best_d = d;
      s.found = true;
    } else if (std::abs(d - s.best_d) >= 2) {
      s.second = std::min(s.second, v);
    }
  }
  return s;
}

}  // namespace

std::vector<RoadMatch> matchRoadFeatures(const cv::Mat& prev, const cv::Mat& cur,
                                         const cv::Mat& valid,
                                         const std::optional<DisparityPrediction>& prediction,
                                         const DisparityOptions& o, DisparityStats* stats) {
  DisparityStats local;
  DisparityStats& st = stats ? *stats : local;
  st = DisparityStats{};
  std::vector<RoadMatch> out;
  if (prev.empty() || prev.type() != CV_8UC1 || cur.size() != prev.size() ||
      cur.type() != CV_8UC1 || valid.size() != prev.size())
    return out;
  const int W = prev.cols, H = prev.rows, bw = o.block_half_width_px, bh = o.block_half_height_px;
  const int nms = o.nms_radius_px;

  // 1. Features: local maxima of |horizontal gradient| along rows, spread over grid cells.
  const int cells = o.grid_cols * o.grid_rows;
  std::vector<std::vector<Candidate>> cell(cells);
  std::vector<float> g(W);
  for (int y = bh + 1; y < H - bh - 1; y += o.row_step_px) {
    const uint8_t* r = prev.ptr<uint8_t>(y);
    const uint8_t* m = valid.ptr<uint8_t>(y);
    g[0] = g[W - 1] = 0;
    for (int x = 1; x < W - 1; ++x) g[x] = std::abs(static_cast<float>(r[x + 1]) - r[x - 1]);
    for (int x = bw + nms + 1; x < W - bw - nms - 1; ++x) {
      if (g[x] < o.min_gradient || !m[x - bw - 1] || !m[x + bw + 1]) continue;
      bool is_max = true;
      for (int k = 1; k <= nms && is_max; ++k) is_max = g[x] > g[x - k] && g[x] >= g[x + k];
      if (!is_max) continue;
      const int c = std::min(y * o.grid_rows / H, o.grid_rows - 1) * o.grid_cols +
                    std::min(x * o.grid_cols / W, o.grid_cols - 1);
      cell[c].push_back({x, y, g[x]});
    }
  }
  const size_t per_cell = std::max<size_t>(1, o.max_features / cells);
  std::vector<Candidate> features;
  for (auto& c : cell) {
    std::sort(c.begin(), c.end(),
              [](const Candidate& p, const Candidate& q) { return p.strength > q.strength; });
    for (size_t i = 0; i < std::min(per_cell, c.size()); ++i) features.push_back(c[i]);
  }
  st.candidates = static_cast<int>(features.size());

  const int max_abs_d = std::max(2, static_cast<int>(o.max_disparity_frac * W));
  out.reserve(features.size());
  for (const Candidate& f : features) {
    const int x = f.x, y = f.y;
    if (!maskOk(valid, x - bw - 1, x + bw + 1, y, bh)) continue;
    // Texture strength over the block.
    double tex = 0;
    for (int j = -bh; j <= bh; ++j) {
      const uint8_t* r = prev.ptr<uint8_t>(y + j);
      for (int i = -bw; i <= bw; ++i) tex += std::pow(r[x + i + 1] - r[x + i - 1], 2);
    }
    tex /= (2 * bw + 1) * (2 * bh + 1);
    if (tex < o.min_texture) {
      ++st.low_texture;
      continue;
    }
    // 2. Search range around the prediction (eq. 18).
    int lo, hi;
    const double dp = prediction ? prediction->a * y + prediction->b : 0.0;
    if (prediction && std::isfinite(dp) && std::abs(dp) < W) {
      const double margin = o.search_margin_frac * std::abs(dp) + o.search_margin_px;
      lo = static_cast<int>(std::floor(std::max(dp - margin, -1.0 * W)));
      hi = static_cast<int>(std::ceil(std::min(dp + margin, 1.0 * W)));
    } else {  // no (usable) prediction: the whole forward range
      lo = -max_abs_d;
      hi = 1 + static_cast<int>(std::ceil(o.search_margin_px));
    }
    const Search s = searchRow(prev, cur, valid, x, y, lo, hi, bw, bh);
    if (!s.found || s.best_d <= lo || s.best_d >= hi) {
      ++st.out_of_range;
      continue;
    }
    if (!(s.best < o.uniqueness_ratio * static_cast<double>(s.second))) {
      ++st.not_unique;
      continue;
    }
    // 3. Left-right consistency: the current block matches back to x.
    const int xb = x + s.best_d;
    const int lr = static_cast<int>(std::ceil(o.max_lr_error_px)) + 1;
    const Search back = searchRow(cur, prev, valid, xb, y, -s.best_d - lr, -s.best_d + lr, bw, bh);
    if (!back.found || std::abs(back.best_d + s.best_d) > o.max_lr_error_px) {
      ++st.lr_inconsistent;
      continue;
    }
    // 4. Sub-pixel: parabola through the SSD minimum, then Gauss-Newton on the intensities
    //    (eq. 20, with the central-difference derivative of I2).
    const double sm = ssd(prev, cur, x, xb - 1, y, bw, bh), s0 = s.best;
    const double sp = ssd(prev, cur, x, xb + 1, y, bw, bh);
    const double den = sm - 2 * s0 + sp;
    double d = s.best_d + (den > 0 ? std::clamp(0.5 * (sm - sp) / den, -0.5, 0.5) : 0.0);
    for (int it = 0; it < o.subpixel_iterations; ++it) {
      double num = 0, gg = 0;
      for (int j = -bh; j <= bh; ++j) {
        const uint8_t* r1 = prev.ptr<uint8_t>(y + j);
        const uint8_t* r2 = cur.ptr<uint8_t>(y + j);
        for (int i = -bw; i <= bw; ++i) {
          const double xc = x + i + d;
          const double e = r1[x + i] - sampleRow(r2, xc);
          const double gr = 0.5 * (sampleRow(r2, xc + 1) - sampleRow(r2, xc - 1));
          num += gr * e;
          gg += gr * gr;
        }
      }
      if (!(gg > 0)) break;
      const double step = std::clamp(num / gg, -0.5, 0.5);
      d += step;
      if (std::abs(step) < 1e-3) break;
    }
    if (!(std::abs(d - s.best_d) <= 1.0)) {
      ++st.out_of_range;
      continue;
    }
    // 5. Eq. 22-23.
    if (!(std::abs(d) >= o.min_disparity_px)) {
      ++st.small_disparity;
      continue;
    }
    if (!(d < 0)) {
      ++st.wrong_direction;
      continue;
    }
    out.push_back({static_cast<double>(x), static_cast<double>(y), d});
  }
  return out;
}

}  // namespace vcalib

// Road feature extraction (gradient + NMS) and 1-D SSD disparity with sub-pixel refinement.
#include "vcalib/estimator/road_disparity.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>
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
inline int ssdScalar(const cv::Mat& a, const cv::Mat& b, int xa, int xb, int y, int bw, int bh) {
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

#if CV_SIMD128
// A 16-byte load at kLaneMask + 16 - n has lanes 0 .. n-1 set: the pixels of a block row.
alignas(16) constexpr uint8_t kLaneMask[32] = {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
                                               0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff};
#endif

// The same SSD, 16 pixels of a row at a time when the block is at most 16 wide and the 16-byte
// loads stay inside both rows.
inline int ssd(const cv::Mat& a, const cv::Mat& b, int xa, int xb, int y, int bw, int bh) {
#if CV_SIMD128
  const int n = 2 * bw + 1;
  if (n <= 16 && xa - bw + 16 <= a.cols && xb - bw + 16 <= b.cols) {
    const cv::v_uint8x16 lanes = cv::v_load(kLaneMask + 16 - n);
    cv::v_uint32x4 acc = cv::v_setzero_u32();
    for (int j = -bh; j <= bh; ++j) {
      const cv::v_uint8x16 va = cv::v_load(a.ptr<uint8_t>(y + j) + xa - bw) & lanes;
      const cv::v_uint8x16 vb = cv::v_load(b.ptr<uint8_t>(y + j) + xb - bw) & lanes;
      cv::v_uint16x8 lo, hi;
      cv::v_expand(cv::v_absdiff(va, vb), lo, hi);
      acc += cv::v_reinterpret_as_u32(
          cv::v_dotprod(cv::v_reinterpret_as_s16(lo), cv::v_reinterpret_as_s16(lo)) +
          cv::v_dotprod(cv::v_reinterpret_as_s16(hi), cv::v_reinterpret_as_s16(hi)));
    }
    return static_cast<int>(cv::v_reduce_sum(acc));
  }
#endif
  return ssdScalar(a, b, xa, xb, y, bw, bh);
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

// One Gauss-Newton step of eq. 20 for the disparity d of block (x, y): the step that minimises
// sum (I1(x+i) - I2(x+i+d) - g2 step)^2 with g2 the central-difference derivative of I2. With
// d = k + t (k integer, 0 <= t < 1) every sample of I2 interpolates between the same two
// neighbours. NaN when the block has no gradient.
double gaussNewtonStep(const cv::Mat& a, const cv::Mat& b, int x, int y, double d, int bw, int bh) {
  const int k = static_cast<int>(std::floor(d));
  const float t = static_cast<float>(d - k);
  float num = 0, gg = 0;
  for (int j = -bh; j <= bh; ++j) {
    const uint8_t* r1 = a.ptr<uint8_t>(y + j) + x;
    const uint8_t* r2 = b.ptr<uint8_t>(y + j) + x + k;
    for (int i = -bw; i <= bw; ++i) {
      const float p = r2[i - 1], q = r2[i], r = r2[i + 1], s = r2[i + 2];
      const float i2 = q + t * (r - q);
      const float g2 = 0.5f * ((r - p) + t * ((s - r) - (q - p)));  // (I2(x+1) - I2(x-1)) / 2
      const float e = r1[i] - i2;
      num += g2 * e;
      gg += g2 * g2;
    }
  }
  return gg > 0 ? static_cast<double>(num / gg) : std::numeric_limits<double>::quiet_NaN();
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
  std::vector<uint8_t> g(W);
  // Gradients are integers: g >= min_gradient <=> g >= ceil(min_gradient).
  const int min_g = static_cast<int>(std::ceil(std::min(o.min_gradient, 256.0)));
  for (int y = bh + 1; y < H - bh - 1; y += o.row_step_px) {
    const uint8_t* r = prev.ptr<uint8_t>(y);
    const uint8_t* m = valid.ptr<uint8_t>(y);
    g[0] = g[W - 1] = 0;
    for (int x = 1; x < W - 1; ++x) g[x] = static_cast<uint8_t>(std::abs(r[x + 1] - r[x - 1]));
    for (int x = bw + nms + 1; x < W - bw - nms - 1; ++x) {
      if (g[x] < min_g || !m[x - bw - 1] || !m[x + bw + 1]) continue;
      bool is_max = true;
      for (int k = 1; k <= nms && is_max; ++k) is_max = g[x] > g[x - k] && g[x] >= g[x + k];
      if (!is_max) continue;
      const int c = std::min(y * o.grid_rows / H, o.grid_rows - 1) * o.grid_cols +
                    std::min(x * o.grid_cols / W, o.grid_cols - 1);
      cell[c].push_back({x, y, static_cast<float>(g[x])});
    }
  }
  const size_t per_cell = std::max<size_t>(1, o.max_features / cells);
  std::vector<Candidate> features;
  for (auto& c : cell) {
    const auto keep = c.begin() + static_cast<std::ptrdiff_t>(std::min(per_cell, c.size()));
    std::partial_sort(c.begin(), keep, c.end(), [](const Candidate& p, const Candidate& q) {
      return p.strength > q.strength;
    });
    features.insert(features.end(), c.begin(), keep);
  }
  st.candidates = static_cast<int>(features.size());

  const int max_abs_d = std::max(2, static_cast<int>(o.max_disparity_frac * W));
  out.reserve(features.size());
  for (const Candidate& f : features) {
    const int x = f.x, y = f.y;
    if (!maskOk(valid, x - bw - 1, x + bw + 1, y, bh)) continue;
    // Texture strength over the block.
    int tex_sum = 0;
    for (int j = -bh; j <= bh; ++j) {
      const uint8_t* r = prev.ptr<uint8_t>(y + j) + x;
      for (int i = -bw; i <= bw; ++i) {
        const int gx = r[i + 1] - r[i - 1];
        tex_sum += gx * gx;
      }
    }
    const double tex = static_cast<double>(tex_sum) / ((2 * bw + 1) * (2 * bh + 1));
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
      const double step = gaussNewtonStep(prev, cur, x, y, d, bw, bh);
      if (!std::isfinite(step)) break;
      d += std::clamp(step, -0.5, 0.5);
      // More than a pixel from the integer minimum: a bad match (and the next step would read
      // outside the block the mask check covered).
      if (std::abs(d - s.best_d) > 1.0 || std::abs(step) < 1e-3) break;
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

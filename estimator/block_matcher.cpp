// Shi-Tomasi grid corners, 16 x 16 SAD block matching (Miksch et al. 2010 Sec. III-C: Harris, SAD).
#include "vcalib/estimator/block_matcher.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

namespace vcalib {

namespace {

constexpr int kBlock = 16;      // block side (paper: 16 x 16 SAD)
constexpr int kHalf = 8;        // the block of p spans [p - 8, p + 7] in x and y
constexpr int kFineRadius = 2;  // refinement radius after the half-size search (no prediction)

/// Result of one SAD window search.
struct Search {
  bool ok = false;
  bool on_border = false;  ///< best on the (clipped) window border, or no candidate at all
  cv::Point best;          ///< integer position of the best block in the searched image
  cv::Point2f sub;         ///< sub-pixel offset of the minimum from `best`, each in [-0.5, 0.5]
  int sad = INT_MAX;       ///< best SAD
  int second = INT_MAX;    ///< best SAD at Chebyshev distance >= 2 from `best`
};

bool blockInside(const cv::Mat& img, cv::Point p) {
  return p.x - kHalf >= 0 && p.y - kHalf >= 0 && p.x + kHalf <= img.cols && p.y + kHalf <= img.rows;
}

double subpixel(int sm, int s0, int sp, BlockMatchOptions::Subpixel mode) {
  double d = 0.0;
  if (mode == BlockMatchOptions::Subpixel::kParabola) {
    const double den = 2.0 * (static_cast<double>(sm) - 2.0 * s0 + sp);
    if (den > 0) d = (static_cast<double>(sm) - sp) / den;
  } else {
    const double den = 2.0 * (sp <= sm ? sm - s0 : sp - s0);
    if (den > 0) d = (static_cast<double>(sm) - sp) / den;
  }
  return std::clamp(d, -0.5, 0.5);
}

/// SAD of the block of `a` at pa against the blocks of `b` centred within +-r of `center`
/// (clipped to `b`). `surface` is scratch memory.
Search searchSad(const cv::Mat& a, cv::Point pa, const cv::Mat& b, cv::Point center, int r,
                 BlockMatchOptions::Subpixel mode, std::vector<int>* surface) {
  Search s;
  if (!blockInside(a, pa)) {
    s.on_border = true;
    return s;
  }
  const int x0 = std::max(center.x - r, kHalf), x1 = std::min(center.x + r, b.cols - kHalf);
  const int y0 = std::max(center.y - r, kHalf), y1 = std::min(center.y + r, b.rows - kHalf);
  if (x0 > x1 || y0 > y1) {
    s.on_border = true;
    return s;
  }
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  surface->assign(static_cast<size_t>(w) * h, INT_MAX);
  int* sv = surface->data();
  int bx = 0, by = 0;
#if CV_SIMD128
  cv::v_uint8x16 t[kBlock];
  for (int k = 0; k < kBlock; ++k) t[k] = cv::v_load(a.ptr<uchar>(pa.y - kHalf + k) + pa.x - kHalf);
  for (int y = y0; y <= y1; ++y) {
    const uchar* rows[kBlock];
    for (int k = 0; k < kBlock; ++k) rows[k] = b.ptr<uchar>(y - kHalf + k) - kHalf;
    for (int x = x0; x <= x1; ++x) {
      unsigned sad = 0;
      for (int k = 0; k < kBlock; ++k) sad += cv::v_reduce_sad(t[k], cv::v_load(rows[k] + x));
      const int v = static_cast<int>(sad);
      sv[(y - y0) * w + (x - x0)] = v;
      if (v < s.sad) s.sad = v, bx = x - x0, by = y - y0;
    }
  }
#else
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      int sad = 0;
      for (int k = 0; k < kBlock; ++k) {
        const uchar* pa_row = a.ptr<uchar>(pa.y - kHalf + k) + pa.x - kHalf;
        const uchar* pb_row = b.ptr<uchar>(y - kHalf + k) + x - kHalf;
        for (int j = 0; j < kBlock; ++j) sad += std::abs(pa_row[j] - pb_row[j]);
      }
      sv[(y - y0) * w + (x - x0)] = sad;
      if (sad < s.sad) s.sad = sad, bx = x - x0, by = y - y0;
    }
#endif
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::max(std::abs(x - bx), std::abs(y - by)) >= 2)
        s.second = std::min(s.second, sv[y * w + x]);
  s.best = {x0 + bx, y0 + by};
  if (bx == 0 || by == 0 || bx == w - 1 || by == h - 1) {
    s.on_border = true;
    return s;
  }
  const int s0 = sv[by * w + bx];
  s.sub.x = static_cast<float>(subpixel(sv[by * w + bx - 1], s0, sv[by * w + bx + 1], mode));
  s.sub.y = static_cast<float>(subpixel(sv[(by - 1) * w + bx], s0, sv[(by + 1) * w + bx], mode));
  s.ok = true;
  return s;
}

/// Gauss-Newton (inverse compositional) refinement of the translation q of the block of `a` at
/// integer pa into `b`, minimising the SSD with bilinear interpolation. False if singular.
bool refineTranslation(const cv::Mat& a, cv::Point pa, const cv::Mat& b, int iterations,
                       cv::Point2f* q) {
  if (pa.x - kHalf - 1 < 0 || pa.y - kHalf - 1 < 0 || pa.x + kHalf + 1 > a.cols ||
      pa.y + kHalf + 1 > a.rows)
    return false;
  cv::Mat t;  // template with a 1-px border for the central differences
  a(cv::Rect(pa.x - kHalf - 1, pa.y - kHalf - 1, kBlock + 2, kBlock + 2)).convertTo(t, CV_32F);
  float gx[kBlock][kBlock], gy[kBlock][kBlock];
  double hxx = 0, hxy = 0, hyy = 0;
  for (int y = 0; y < kBlock; ++y)
    for (int x = 0; x < kBlock; ++x) {
      gx[y][x] = 0.5f * (t.at<float>(y + 1, x + 2) - t.at<float>(y + 1, x));
      gy[y][x] = 0.5f * (t.at<float>(y + 2, x + 1) - t.at<float>(y, x + 1));
      hxx += gx[y][x] * gx[y][x];
      hxy += gx[y][x] * gy[y][x];
      hyy += gy[y][x] * gy[y][x];
    }
  const double det = hxx * hyy - hxy * hxy;
  if (!(det > 1e-6 * (hxx + hyy) * (hxx + hyy))) return false;
  cv::Mat w;
  for (int it = 0; it < iterations; ++it) {
    // getRectSubPix centres an even patch between pixels: the block [q - 8, q + 7] -> q - 0.5.
    cv::getRectSubPix(b, cv::Size(kBlock, kBlock), cv::Point2f(q->x - 0.5f, q->y - 0.5f), w,
                      CV_32F);
    double bx = 0, by = 0;
    for (int y = 0; y < kBlock; ++y) {
      const float* wr = w.ptr<float>(y);
      const float* tr = t.ptr<float>(y + 1) + 1;
      for (int x = 0; x < kBlock; ++x) {
        const double e = wr[x] - tr[x];
        bx += gx[y][x] * e;
        by += gy[y][x] * e;
      }
    }
    const double dx = (hyy * bx - hxy * by) / det, dy = (hxx * by - hxy * bx) / det;
    q->x -= static_cast<float>(dx);
    q->y -= static_cast<float>(dy);
    if (dx * dx + dy * dy < 1e-4) break;
  }
  return std::isfinite(q->x) && std::isfinite(q->y);
}

}  // namespace

bool BlockMatchOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (detect_level < 0 || detect_level > 1)
    return fail("tracker.block_matching.detect_level in [0, 1]");
  if (!(min_eig_quality > 0 && min_eig_quality < 1))
    return fail("tracker.block_matching.min_eig_quality in (0, 1)");
  if (search_radius_px < 2 || search_radius_px > 64)
    return fail("tracker.block_matching.search_radius_px in [2, 64]");
  if (search_radius_no_prediction_px < 4 || search_radius_no_prediction_px > 128)
    return fail("tracker.block_matching.search_radius_no_prediction_px in [4, 128]");
  if (!(uniqueness_ratio > 0 && uniqueness_ratio <= 1))
    return fail("tracker.block_matching.uniqueness_ratio in (0, 1]");
  if (lr_radius_px < 1 || lr_radius_px > 16)
    return fail("tracker.block_matching.lr_radius_px in [1, 16]");
  if (!(max_lr_error_px > 0)) return fail("tracker.block_matching.max_lr_error_px must be > 0");
  if (!(max_mean_abs_diff > 0 && max_mean_abs_diff <= 255))
    return fail("tracker.block_matching.max_mean_abs_diff in (0, 255]");
  if (refine_iterations < 0 || refine_iterations > 20)
    return fail("tracker.block_matching.refine_iterations in [0, 20]");
  if (!(max_refine_shift_px > 0))
    return fail("tracker.block_matching.max_refine_shift_px must be > 0");
  if (subpixel != Subpixel::kParabola && subpixel != Subpixel::kEquiangular)
    return fail("tracker.block_matching.subpixel: parabola or equiangular");
  return true;
}

std::vector<cv::Point> detectMinEigenCorners(const cv::Mat& gray, double quality, int max_corners,
                                             int grid_cols, int grid_rows, int border_px,
                                             cv::Mat* eig_storage) {
  std::vector<cv::Point> out;
  if (gray.cols <= 2 * border_px || gray.rows <= 2 * border_px) return out;
  cv::cornerMinEigenVal(gray, *eig_storage, 3, 3);
  const cv::Mat& eig = *eig_storage;
  double max_eig = 0;
  cv::minMaxLoc(eig, nullptr, &max_eig);
  if (!(max_eig > 0)) return out;
  const float threshold = static_cast<float>(quality * max_eig);
  const int cells = grid_cols * grid_rows;
  std::vector<std::pair<float, cv::Point>> best(cells, {0.0f, cv::Point(-1, -1)});
  std::vector<int> cell_of_col(gray.cols);
  for (int x = 0; x < gray.cols; ++x)
    cell_of_col[x] = std::min(x * grid_cols / gray.cols, grid_cols - 1);
  for (int y = border_px; y < gray.rows - border_px; ++y) {
    const float* e = eig.ptr<float>(y);
    const int row_cell = std::min(y * grid_rows / gray.rows, grid_rows - 1) * grid_cols;
    for (int x = border_px; x < gray.cols - border_px; ++x) {
      if (e[x] < threshold) continue;
      auto& b = best[row_cell + cell_of_col[x]];
      if (e[x] > b.first) b = {e[x], cv::Point(x, y)};
    }
  }
  std::vector<std::pair<float, cv::Point>> chosen;
  for (const auto& b : best)
    if (b.second.x >= 0) chosen.push_back(b);
  if (static_cast<int>(chosen.size()) > max_corners) {
    std::nth_element(chosen.begin(), chosen.begin() + max_corners, chosen.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    chosen.resize(max_corners);
  }
  out.reserve(chosen.size());
  for (const auto& c : chosen) out.push_back(c.second);
  return out;
}

BlockMatcher::BlockMatcher(const BlockMatchOptions& options, int max_corners, int grid_cols,
                           int grid_rows, int border_px)
    : options_(options),
      max_corners_(max_corners),
      grid_cols_(grid_cols),
      grid_rows_(grid_rows),
      border_px_(std::max(border_px, kHalf + 1)) {}

const cv::Mat& BlockMatcher::halfSize(const Frame& f, cv::Mat* storage) {
  // The current frame of the last pair is usually the previous frame of this one.
  if (f.t_ns == last_t_ns_ && f.sequence == last_seq_ && f.gray.data == last_data_ &&
      !half_last_.empty())
    return half_last_;
  cv::pyrDown(f.gray, *storage);
  return *storage;
}

void BlockMatcher::match(const Frame& prev, const Frame& cur,
                         const std::function<bool(const cv::Point2f&, cv::Point2f*)>& predict,
                         std::vector<cv::Point2f>* prev_px, std::vector<cv::Point2f>* cur_px) {
  prev_px->clear();
  cur_px->clear();
  stats_ = BlockMatchStats{};
  const BlockMatchOptions& o = options_;
  const cv::Mat& half_prev = halfSize(prev, &half_tmp_);
  cv::pyrDown(cur.gray, half_cur_);
  const int scale = 1 << o.detect_level;
  const std::vector<cv::Point> corners = detectMinEigenCorners(
      o.detect_level == 0 ? prev.gray : half_prev, o.min_eig_quality, max_corners_, grid_cols_,
      grid_rows_, (border_px_ + scale - 1) / scale, &eig_);
  stats_.corners = static_cast<int>(corners.size());
  std::vector<int> surface;
  const float w = static_cast<float>(cur.gray.cols - 1), h = static_cast<float>(cur.gray.rows - 1);
  for (const cv::Point& c : corners) {
    const cv::Point p = c * scale;
    cv::Point2f q_pred;
    cv::Point center;
    int radius = o.search_radius_px;
    if (predict &&
        predict(cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), &q_pred)) {
      if (!(std::abs(q_pred.x) < 1e6f && std::abs(q_pred.y) < 1e6f)) {
        ++stats_.out_of_window;
        continue;
      }
      center = {static_cast<int>(std::lround(q_pred.x)), static_cast<int>(std::lround(q_pred.y))};
    } else {
      // No prediction: search the large window at half size, then refine at full size.
      ++stats_.no_prediction;
      const cv::Point p1(p.x / 2, p.y / 2);
      const Search coarse =
          searchSad(half_prev, p1, half_cur_, p1, (o.search_radius_no_prediction_px + 1) / 2,
                    o.subpixel, &surface);
      if (!coarse.ok) {
        ++stats_.out_of_window;
        continue;
      }
      if (!(coarse.sad < o.uniqueness_ratio * coarse.second)) {
        ++stats_.not_unique;
        continue;
      }
      const cv::Point2f flow1 = cv::Point2f(coarse.best - p1) + coarse.sub;
      center = {p.x + static_cast<int>(std::lround(2 * flow1.x)),
                p.y + static_cast<int>(std::lround(2 * flow1.y))};
      radius = kFineRadius;
    }
    const Search fwd = searchSad(prev.gray, p, cur.gray, center, radius, o.subpixel, &surface);
    if (!fwd.ok) {
      ++stats_.out_of_window;
      continue;
    }
    if (!(fwd.sad < o.uniqueness_ratio * fwd.second)) {
      ++stats_.not_unique;
      continue;
    }
    if (fwd.sad > o.max_mean_abs_diff * kBlock * kBlock) {
      ++stats_.high_residual;
      continue;
    }
    cv::Point2f q = cv::Point2f(fwd.best) + fwd.sub;
    // Left-right: the block at the match, searched back around p, must give the same flow.
    const Search back =
        searchSad(cur.gray, fwd.best, prev.gray, p, o.lr_radius_px, o.subpixel, &surface);
    if (!back.ok) {
      ++stats_.lr_inconsistent;
      continue;
    }
    const cv::Point2f flow_f = q - cv::Point2f(p);
    const cv::Point2f flow_b = cv::Point2f(back.best - fwd.best) + back.sub;
    const cv::Point2f lr = flow_f + flow_b;
    if (!(std::hypot(lr.x, lr.y) <= o.max_lr_error_px)) {
      ++stats_.lr_inconsistent;
      continue;
    }
    if (o.refine_iterations > 0) {
      const cv::Point2f q_sad = q;
      if (!refineTranslation(prev.gray, p, cur.gray, o.refine_iterations, &q) ||
          !(std::hypot(q.x - q_sad.x, q.y - q_sad.y) <= o.max_refine_shift_px)) {
        ++stats_.refine_failed;
        continue;
      }
    }
    if (!(q.x >= 0.5f && q.y >= 0.5f && q.x <= w + 0.5f && q.y <= h + 0.5f)) {
      ++stats_.out_of_window;
      continue;
    }
    // The 16 x 16 block of p is centred at p - 0.5: report the centres. (Reporting p itself
    // shifts both points by half a pixel, which moves the epipole and biased t_c by ~0.05 deg.)
    prev_px->emplace_back(static_cast<float>(p.x) - 0.5f, static_cast<float>(p.y) - 0.5f);
    cur_px->emplace_back(q.x - 0.5f, q.y - 0.5f);
  }
  stats_.matched = static_cast<int>(prev_px->size());
  // Keep the current half-size image for the next pair (swap, no copy).
  std::swap(half_last_, half_cur_);
  last_t_ns_ = cur.t_ns;
  last_seq_ = cur.sequence;
  last_data_ = cur.gray.data;
}

}  // namespace vcalib

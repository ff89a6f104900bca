// FAST corners on a grid and pyramidal KLT tracking with predicted initial flow.
#include "vcalib/estimator/feature_tracking.h"

#include <algorithm>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace vcalib {

bool TrackerOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (max_corners < 2) return fail("tracker.max_corners must be >= 2");
  if (grid_cols < 1 || grid_rows < 1) return fail("tracker.grid_cols, grid_rows must be >= 1");
  if (fast_threshold < 1 || fast_threshold > 255) return fail("tracker.fast_threshold in [1, 255]");
  if (border_px < 0) return fail("tracker.border_px must be >= 0");
  if (detect_level < 0 || detect_level > 2) return fail("tracker.detect_level in [0, 2]");
  if (win_size_px < 5 || win_size_px % 2 == 0) return fail("tracker.win_size_px: odd, >= 5");
  if (pyramid_levels < 0 || pyramid_levels > 6) return fail("tracker.pyramid_levels in [0, 6]");
  if (max_iterations < 1) return fail("tracker.max_iterations must be >= 1");
  if (!(epsilon_px > 0)) return fail("tracker.epsilon_px must be > 0");
  if (!(max_error > 0)) return fail("tracker.max_error must be > 0");
  if (!(min_eig_threshold > 0)) return fail("tracker.min_eig_threshold must be > 0");
  if (method != Method::kKlt && method != Method::kBlockMatching)
    return fail("tracker.method: klt or block_matching");
  if (method == Method::kBlockMatching && !block_matching.isValid(why)) return false;
  return true;
}

std::vector<cv::Point2f> detectCorners(const cv::Mat& gray, const TrackerOptions& o) {
  std::vector<cv::KeyPoint> kp;
  cv::FAST(gray, kp, o.fast_threshold, true);
  const int cells = o.grid_cols * o.grid_rows;
  std::vector<int> best(cells, -1);
  for (int i = 0; i < static_cast<int>(kp.size()); ++i) {
    const cv::Point2f& p = kp[i].pt;
    if (p.x < o.border_px || p.y < o.border_px || p.x > gray.cols - 1 - o.border_px ||
        p.y > gray.rows - 1 - o.border_px)
      continue;
    const int cx = std::min(static_cast<int>(p.x * o.grid_cols / gray.cols), o.grid_cols - 1);
    const int cy = std::min(static_cast<int>(p.y * o.grid_rows / gray.rows), o.grid_rows - 1);
    int& b = best[cy * o.grid_cols + cx];
    if (b < 0 || kp[i].response > kp[b].response) b = i;
  }
  std::vector<std::pair<float, cv::Point2f>> chosen;
  for (int b : best)
    if (b >= 0) chosen.emplace_back(kp[b].response, kp[b].pt);
  if (static_cast<int>(chosen.size()) > o.max_corners) {
    std::nth_element(chosen.begin(), chosen.begin() + o.max_corners, chosen.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    chosen.resize(o.max_corners);
  }
  std::vector<cv::Point2f> out;
  out.reserve(chosen.size());
  for (const auto& c : chosen) out.push_back(c.second);
  return out;
}

FeatureTracker::FeatureTracker(const TrackerOptions& options)
    : options_(options),
      block_matcher_(options.block_matching, options.max_corners, options.grid_cols,
                     options.grid_rows, options.border_px) {}

const std::vector<cv::Mat>& FeatureTracker::pyramid(const Frame& f, std::vector<cv::Mat>* storage) {
  // The current frame of the last pair is usually the previous frame of this one.
  if (f.t_ns == last_t_ns_ && f.sequence == last_seq_ && f.gray.data == last_data_ &&
      !pyr_last_.empty())
    return pyr_last_;
  cv::buildOpticalFlowPyramid(f.gray, *storage,
                              cv::Size(options_.win_size_px, options_.win_size_px),
                              options_.pyramid_levels, true);
  return *storage;
}

Tracks FeatureTracker::track(const Frame& prev, const Frame& cur, const FlowPrediction& predict) {
  Tracks out;
  if (options_.method == TrackerOptions::Method::kBlockMatching) {
    block_matcher_.match(prev, cur, predict, &out.prev_px, &out.cur_px);
    return out;
  }
  const std::vector<cv::Mat>& pyr_prev = pyramid(prev, &pyr_tmp_);
  // Corners on a coarser pyramid level (FAST cost / 4 per level); KLT refines them at full
  // resolution. With derivatives the pyramid interleaves images and derivatives.
  const int level = std::min(options_.detect_level, options_.pyramid_levels);
  const size_t step = pyr_prev.size() > static_cast<size_t>(options_.pyramid_levels + 1) ? 2 : 1;
  std::vector<cv::Point2f> p0 = detectCorners(pyr_prev[level * step], options_);
  for (cv::Point2f& p : p0) p *= static_cast<float>(1 << level);
  cv::buildOpticalFlowPyramid(cur.gray, pyr_cur_,
                              cv::Size(options_.win_size_px, options_.win_size_px),
                              options_.pyramid_levels, true);
  if (!p0.empty()) {
    std::vector<cv::Point2f> p1(p0.size());
    int flags = 0;
    if (predict) {
      for (size_t i = 0; i < p0.size(); ++i)
        if (!predict(p0[i], &p1[i])) p1[i] = p0[i];
      flags = cv::OPTFLOW_USE_INITIAL_FLOW;
    }
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(pyr_prev, pyr_cur_, p0, p1, status, err,
                             cv::Size(options_.win_size_px, options_.win_size_px),
                             options_.pyramid_levels,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                              options_.max_iterations, options_.epsilon_px),
                             flags, options_.min_eig_threshold);
    const float w = static_cast<float>(cur.gray.cols - 1),
                h = static_cast<float>(cur.gray.rows - 1);
    for (size_t i = 0; i < p0.size(); ++i) {
      if (!status[i] || !(err[i] < options_.max_error)) continue;
      if (!(p1[i].x >= 0 && p1[i].y >= 0 && p1[i].x <= w && p1[i].y <= h)) continue;
      out.prev_px.push_back(p0[i]);
      out.cur_px.push_back(p1[i]);
    }
  }
  // Keep the current pyramid for the next pair (swap, no copy).
  pyr_last_.swap(pyr_cur_);
  last_t_ns_ = cur.t_ns;
  last_seq_ = cur.sequence;
  last_data_ = cur.gray.data;
  return out;
}

}  // namespace vcalib

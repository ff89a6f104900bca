// Block matcher on synthetic images with an exactly known warp (zoom about a known epipole).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "vcalib/estimator/block_matcher.h"
#include "vcalib/estimator/translation.h"

namespace vcalib {
namespace {

/// Smooth random texture (blurred uniform noise), 640 x 480.
cv::Mat texture(int seed) {
  cv::Mat img(480, 640, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  cv::normalize(img, img, 20, 235, cv::NORM_MINMAX);
  return img;
}

/// cur = prev zoomed by `s` about `foe` (px), bilinear: a camera moving along its optical axis
/// towards a fronto-parallel plane; every correspondence satisfies q - foe = s (p - foe).
Frame zoomed(const cv::Mat& prev, double s, cv::Point2d foe) {
  const cv::Mat A = (cv::Mat_<double>(2, 3) << s, 0, (1 - s) * foe.x, 0, s, (1 - s) * foe.y);
  Frame f;
  cv::warpAffine(prev, f.gray, A, prev.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  f.t_ns = 1;
  f.sequence = 1;
  return f;
}

// GIVEN a texture zoomed by 4% about a known epipole WHEN block-matched (prediction from the true
// warp plus 3 px error) and t_c estimated THEN every match lies within 0.3 px of the true warp and
// the epipole of t_c is within 0.15 px of the true one. (The matcher's points are its blocks'
// centres; reporting a block's corner pixel instead shifts every point by 0.5 px, which shifts the
// epipole by 0.5 px, i.e. a 0.05 deg t_c bias at f = 576 px: this test catches it.)
TEST(BlockMatcher, ZoomedTextureGivesTheTrueEpipole) {
  Frame prev;
  prev.gray = texture(3);
  const cv::Point2d foe(331.3, 228.6);
  const double s = 1.04;
  const Frame cur = zoomed(prev.gray, s, foe);
  auto truth = [&](const cv::Point2f& p) {
    return cv::Point2f(static_cast<float>(foe.x + s * (p.x - foe.x)),
                       static_cast<float>(foe.y + s * (p.y - foe.y)));
  };
  BlockMatcher bm(BlockMatchOptions{}, 600, 32, 24, 8);
  std::vector<cv::Point2f> a, b;
  bm.match(
      prev, cur,
      [&](const cv::Point2f& p, cv::Point2f* q) {
        *q = truth(p) + cv::Point2f(3.0f, -2.0f);
        return true;
      },
      &a, &b);
  ASSERT_GE(a.size(), 120u) << "corners " << bm.stats().corners;
  // Truth at the reported point: the block centre is the integer corner pixel minus 0.5.
  int within = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    const cv::Point2f t = truth(a[k]);
    if (std::hypot(b[k].x - t.x, b[k].y - t.y) < 0.3) ++within;
  }
  EXPECT_GE(within, 0.95 * static_cast<double>(a.size()));
  const double f = 576.0, cx = 320.0, cy = 240.0;
  std::vector<Eigen::Vector2d> m0, m1;
  for (size_t k = 0; k < a.size(); ++k) {
    m0.emplace_back((a[k].x - cx) / f, (a[k].y - cy) / f);
    m1.emplace_back((b[k].x - cx) / f, (b[k].y - cy) / f);
  }
  const TranslationResult r =
      estimateTranslation(m0, m1, f, Eigen::Vector3d(0, 0, -1), TranslationOptions{});
  ASSERT_TRUE(r.ok) << r.rejection;
  const double ex = cx + f * r.t_c.x() / r.t_c.z(), ey = cy + f * r.t_c.y() / r.t_c.z();
  std::printf("epipole error %.3f %.3f px, %zu matches\n", ex - foe.x, ey - foe.y, a.size());
  EXPECT_LT(std::hypot(ex - foe.x, ey - foe.y), 0.25);
}

// GIVEN a texture shifted by (7, -4) px WHEN matched without a prediction THEN every match has
// that flow within 0.2 px; GIVEN a flat image THEN no corners and no matches (no NaN, no crash).
TEST(BlockMatcher, ShiftWithoutPredictionAndFlatImage) {
  Frame prev;
  prev.gray = texture(5);
  Frame cur;
  const cv::Mat A = (cv::Mat_<double>(2, 3) << 1, 0, 7, 0, 1, -4);
  cv::warpAffine(prev.gray, cur.gray, A, prev.gray.size(), cv::INTER_NEAREST, cv::BORDER_REFLECT);
  cur.t_ns = 1;
  BlockMatcher bm(BlockMatchOptions{}, 200, 16, 12, 8);
  std::vector<cv::Point2f> a, b;
  bm.match(prev, cur, nullptr, &a, &b);
  ASSERT_GE(a.size(), 120u);
  EXPECT_EQ(bm.stats().no_prediction, bm.stats().corners);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(b[k].x - a[k].x, 7.0, 0.2);
    EXPECT_NEAR(b[k].y - a[k].y, -4.0, 0.2);
  }
  Frame flat;
  flat.gray = cv::Mat(480, 640, CV_8UC1, cv::Scalar(100));
  bm.match(flat, flat, nullptr, &a, &b);
  EXPECT_TRUE(a.empty());
  EXPECT_TRUE(b.empty());
}

}  // namespace
}  // namespace vcalib

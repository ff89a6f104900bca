// Tests of road features and 1-D SSD disparities on synthetic rectified pairs (known shift).
#include "vcalib/estimator/road_disparity.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

// A band-limited random texture, evaluated exactly at any position, shifted by d(y) per row.
struct Texture {
  std::vector<double> amp, wx, wy, phase;
  explicit Texture(uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> w(-0.7, 0.7), ph(0, 2 * M_PI), a(4, 14);
    for (int k = 0; k < 40; ++k) {
      amp.push_back(a(rng)), wx.push_back(w(rng)), wy.push_back(w(rng) * 0.5);
      phase.push_back(ph(rng));
    }
  }
  double operator()(double x, double y) const {
    double s = 128;
    for (size_t k = 0; k < amp.size(); ++k)
      s += amp[k] * std::sin(wx[k] * x + wy[k] * y + phase[k]);
    return s;
  }
};

cv::Mat render(const Texture& t, int w, int h, double a, double b, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, noise);
  cv::Mat img(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(t(x - (a * y + b), y) + n(rng));
  return img;
}

// GIVEN a rectified pair with disparity d = a y + b WHEN matched with the prediction THEN the
// sub-pixel disparities agree with the truth (RMS < 0.1 px with grey noise sigma 2).
TEST(RoadDisparity, SubPixelDisparitiesMatchTheKnownShift) {
  const Texture tex(31);
  const double a = -0.04, b = -9.3;
  const cv::Mat I1 = render(tex, 320, 200, 0, 0, 2.0, 1), I2 = render(tex, 320, 200, a, b, 2.0, 2);
  const cv::Mat valid(200, 320, CV_8UC1, cv::Scalar(255));
  DisparityStats st;
  const auto m = matchRoadFeatures(I1, I2, valid, DisparityPrediction{a * 1.1, b * 0.9},
                                   DisparityOptions{}, &st);
  ASSERT_GT(m.size(), 100u) << "candidates " << st.candidates;
  double sum2 = 0;
  for (const RoadMatch& r : m) sum2 += std::pow(r.d - (a * r.y + b), 2);
  const double rms = std::sqrt(sum2 / m.size());
  EXPECT_LT(rms, 0.1);
  EXPECT_GT(rms, 1e-4);  // noise makes it imperfect: the test can fail
}

// GIVEN the same pair WHEN matched with narrow, 16-pixel-wide (vectorised SSD) and wider
// (scalar SSD) blocks THEN every block size finds the known shift.
TEST(RoadDisparity, EveryBlockWidthFindsTheKnownShift) {
  const Texture tex(31);
  const double a = -0.04, b = -9.3;
  const cv::Mat I1 = render(tex, 320, 200, 0, 0, 2.0, 1), I2 = render(tex, 320, 200, a, b, 2.0, 2);
  const cv::Mat valid(200, 320, CV_8UC1, cv::Scalar(255));
  for (int bw : {3, 7, 8, 11}) {
    DisparityOptions o;
    o.block_half_width_px = bw;
    const auto m =
        matchRoadFeatures(I1, I2, valid, DisparityPrediction{a * 1.1, b * 0.9}, o, nullptr);
    ASSERT_GT(m.size(), 50u) << "block half width " << bw;
    double sum2 = 0;
    for (const RoadMatch& r : m) sum2 += std::pow(r.d - (a * r.y + b), 2);
    EXPECT_LT(std::sqrt(sum2 / m.size()), 0.15) << "block half width " << bw;
  }
}

// GIVEN no prediction (speed unknown) WHEN matched THEN the full range finds the same shift.
TEST(RoadDisparity, FullRangeSearchWithoutPrediction) {
  const Texture tex(32);
  const double a = 0.0, b = -22.6;
  const cv::Mat I1 = render(tex, 320, 120, 0, 0, 2.0, 3), I2 = render(tex, 320, 120, a, b, 2.0, 4);
  const cv::Mat valid(120, 320, CV_8UC1, cv::Scalar(255));
  const auto m = matchRoadFeatures(I1, I2, valid, std::nullopt, DisparityOptions{}, nullptr);
  ASSERT_GT(m.size(), 50u);
  int good = 0;
  for (const RoadMatch& r : m) good += std::abs(r.d - b) < 0.3;
  EXPECT_GT(good, 0.9 * m.size());
}

// GIVEN an image moving forward (positive disparity, an overtaking vehicle) or a static camera
// WHEN matched THEN the features are rejected (eq. 22-23), never accepted.
TEST(RoadDisparity, WrongDirectionAndStaticAreRejected) {
  const Texture tex(33);
  const cv::Mat valid(120, 320, CV_8UC1, cv::Scalar(255));
  const cv::Mat I1 = render(tex, 320, 120, 0, 0, 1.0, 5);
  DisparityStats st;
  auto m = matchRoadFeatures(I1, render(tex, 320, 120, 0, 0, 1.0, 6), valid,
                             DisparityPrediction{0, 0}, DisparityOptions{}, &st);
  EXPECT_LT(m.size(), 3u);
  EXPECT_GT(st.small_disparity + st.wrong_direction, 20);
  m = matchRoadFeatures(I1, render(tex, 320, 120, 0, 3, 1.0, 7), valid, DisparityPrediction{0, 3},
                        DisparityOptions{}, &st);
  EXPECT_LT(m.size(), 3u);
  EXPECT_GT(st.wrong_direction, 20);
}

// GIVEN a non-finite or absurd prediction WHEN matched THEN the full range is searched instead
// (no undefined conversions, same result as without a prediction).
TEST(RoadDisparity, UnusablePredictionFallsBackToFullRange) {
  const Texture tex(34);
  const cv::Mat I1 = render(tex, 320, 120, 0, 0, 1.0, 8),
                I2 = render(tex, 320, 120, 0, -12.4, 1.0, 9);
  const cv::Mat valid(120, 320, CV_8UC1, cv::Scalar(255));
  for (const DisparityPrediction p :
       {DisparityPrediction{std::nan(""), 0}, DisparityPrediction{0, -1e12}}) {
    const auto m = matchRoadFeatures(I1, I2, valid, p, DisparityOptions{}, nullptr);
    ASSERT_GT(m.size(), 50u);
    int good = 0;
    for (const RoadMatch& r : m) good += std::abs(r.d + 12.4) < 0.3;
    EXPECT_GT(good, 0.9 * m.size());
  }
}

// GIVEN a textureless image WHEN matched THEN nothing is returned.
TEST(RoadDisparity, TexturelessImageGivesNoFeatures) {
  const cv::Mat flat(120, 320, CV_8UC1, cv::Scalar(90)), valid(120, 320, CV_8UC1, cv::Scalar(255));
  DisparityStats st;
  EXPECT_TRUE(
      matchRoadFeatures(flat, flat, valid, DisparityPrediction{0, -8}, DisparityOptions{}, &st)
          .empty());
  EXPECT_EQ(st.candidates, 0);
}

}  // namespace
}  // namespace vcalib

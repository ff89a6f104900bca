// Tests of pixel-format names and the conversions of every capture format to grey.
#include "vcalib/drivers/camera/pixel_format.h"

#include <linux/videodev2.h>

#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace vcalib {
namespace {

// A grey pattern with structure in both directions (so a transposed or shifted copy fails).
cv::Mat pattern(int w, int h) {
  cv::Mat g(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) g.at<uint8_t>(y, x) = static_cast<uint8_t>((x * 7 + y * 13) & 0xff);
  return g;
}

double maxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(PixelFormat, NamesAndFourccsRoundTrip) {
  for (PixelFormat f : {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kUyvy,
                        PixelFormat::kNv12, PixelFormat::kMjpeg}) {
    PixelFormat parsed;
    ASSERT_TRUE(parsePixelFormat(toString(f), &parsed));
    EXPECT_EQ(parsed, f);
    ASSERT_TRUE(fromFourcc(toFourcc(f), &parsed));
    EXPECT_EQ(parsed, f);
    EXPECT_EQ(fourccToString(toFourcc(f)), toString(f));
  }
  PixelFormat f;
  EXPECT_TRUE(parsePixelFormat("mjpeg", &f));
  EXPECT_EQ(f, PixelFormat::kMjpeg);
  EXPECT_TRUE(parsePixelFormat("yuyv", &f));
  EXPECT_EQ(f, PixelFormat::kYuyv);
  EXPECT_FALSE(parsePixelFormat("RGB3", &f));
  EXPECT_FALSE(fromFourcc(V4L2_PIX_FMT_RGB24, &f));
  EXPECT_EQ(toFourcc(PixelFormat::kYuyv), V4L2_PIX_FMT_YUYV);
}

TEST(PixelFormat, GreyWithPaddedStrideCopiesTheImage) {
  const int w = 33, h = 7, stride = 40;
  const cv::Mat g = pattern(w, h);
  std::vector<uint8_t> buf(static_cast<size_t>(stride * h), 0xEE);
  for (int y = 0; y < h; ++y) std::memcpy(&buf[static_cast<size_t>(y * stride)], g.ptr(y), w);
  cv::Mat out;
  std::string why;
  ASSERT_EQ(convertToGray(PixelFormat::kGrey, buf.data(), buf.size(), {w, h, stride}, &out, &why),
            ConvertResult::kOk)
      << why;
  ASSERT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(maxAbsDiff(out, g), 0.0);
  // The result owns its memory.
  buf.assign(buf.size(), 0);
  EXPECT_EQ(maxAbsDiff(out, g), 0.0);
}

TEST(PixelFormat, YuyvAndUyvyTakeTheLumaBytes) {
  const int w = 16, h = 5;
  const cv::Mat g = pattern(w, h);
  std::vector<uint8_t> yuyv(static_cast<size_t>(2 * w * h)), uyvy(yuyv.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(2 * (y * w + x));
      yuyv[i] = g.at<uint8_t>(y, x);
      yuyv[i + 1] = static_cast<uint8_t>(200 - x);  // chroma must be ignored
      uyvy[i] = static_cast<uint8_t>(50 + x);
      uyvy[i + 1] = g.at<uint8_t>(y, x);
    }
  cv::Mat out;
  ASSERT_EQ(
      convertToGray(PixelFormat::kYuyv, yuyv.data(), yuyv.size(), {w, h, 2 * w}, &out, nullptr),
      ConvertResult::kOk);
  EXPECT_EQ(maxAbsDiff(out, g), 0.0);
  ASSERT_EQ(
      convertToGray(PixelFormat::kUyvy, uyvy.data(), uyvy.size(), {w, h, 2 * w}, &out, nullptr),
      ConvertResult::kOk);
  EXPECT_EQ(maxAbsDiff(out, g), 0.0);
}

TEST(PixelFormat, Nv12UsesTheYPlane) {
  const int w = 8, h = 6;
  const cv::Mat g = pattern(w, h);
  std::vector<uint8_t> nv12(static_cast<size_t>(w * h * 3 / 2), 128);
  std::memcpy(nv12.data(), g.data, static_cast<size_t>(w * h));
  cv::Mat out;
  ASSERT_EQ(convertToGray(PixelFormat::kNv12, nv12.data(), nv12.size(), {w, h, w}, &out, nullptr),
            ConvertResult::kOk);
  EXPECT_EQ(maxAbsDiff(out, g), 0.0);
}

TEST(PixelFormat, ShortRawBufferIsAFormatMismatch) {
  std::vector<uint8_t> buf(100);
  cv::Mat out;
  std::string why;
  EXPECT_EQ(convertToGray(PixelFormat::kYuyv, buf.data(), buf.size(), {10, 10, 20}, &out, &why),
            ConvertResult::kFormatMismatch);
  EXPECT_NE(why.find("200"), std::string::npos) << why;  // the bytes needed
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(requiredBytes(PixelFormat::kGrey, {10, 3, 16}), 16u * 2 + 10);
}

std::vector<uint8_t> jpegOf(const cv::Mat& img) {
  std::vector<uint8_t> jpeg;
  EXPECT_TRUE(cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 98}));
  return jpeg;
}

// Decodes `jpeg` as a frame of expected's size and checks that it is `expected`.
void expectMjpegDecodesTo(const std::vector<uint8_t>& jpeg, const cv::Mat& expected) {
  cv::Mat out;
  std::string why;
  ASSERT_EQ(convertToGray(PixelFormat::kMjpeg, jpeg.data(), jpeg.size(),
                          {expected.cols, expected.rows, 0}, &out, &why),
            ConvertResult::kOk)
      << why;
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), expected.size());
  cv::Mat diff;
  cv::absdiff(out, expected, diff);
  EXPECT_LT(cv::mean(diff)[0], 3.0);  // JPEG at quality 98 is close, not exact
}

TEST(PixelFormat, MjpegDecodesToGreyAndRejectsGarbageAndOtherSizes) {
  const int w = 64, h = 48;
  const cv::Mat g = pattern(w, h);
  const std::vector<uint8_t> jpeg = jpegOf(g);
  expectMjpegDecodesTo(jpeg, g);

  cv::Mat out;
  std::string why;
  EXPECT_EQ(convertToGray(PixelFormat::kMjpeg, jpeg.data(), jpeg.size(), {w * 2, h, 0}, &out, &why),
            ConvertResult::kFormatMismatch);
  const std::vector<uint8_t> garbage(500, 0x5A);
  EXPECT_EQ(
      convertToGray(PixelFormat::kMjpeg, garbage.data(), garbage.size(), {w, h, 0}, &out, &why),
      ConvertResult::kCorrupt);
  EXPECT_TRUE(out.empty());
}

// What USB cameras send: colour JPEG (libjpeg's default chroma is 4:2:0). The grey result is its
// luma, which for a grey picture encoded as colour is the picture itself (within JPEG's loss).
TEST(PixelFormat, MjpegColourFrameDecodesToItsLuma) {
  const cv::Mat g = pattern(64, 48);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{g, g, g}, bgr);
  expectMjpegDecodesTo(jpegOf(bgr), g);
}

// A frame cut short (a USB transfer lost its tail) is corrupt, not a picture with a grey bottom;
// bytes after the picture's data (some cameras pad every frame) leave it whole.
TEST(PixelFormat, MjpegTruncatedFrameIsCorruptTrailingBytesAreNot) {
  const int w = 64, h = 48;
  const cv::Mat g = pattern(w, h);
  const std::vector<uint8_t> jpeg = jpegOf(g);
  ASSERT_GE(jpeg.size(), 2u);
  cv::Mat out;
  std::string why;
  const std::vector<uint8_t> half(jpeg.begin(), jpeg.begin() + static_cast<long>(jpeg.size() / 2));
  EXPECT_EQ(convertToGray(PixelFormat::kMjpeg, half.data(), half.size(), {w, h, 0}, &out, &why),
            ConvertResult::kCorrupt);
  EXPECT_TRUE(out.empty());
  EXPECT_NE(why.find("MJPEG"), std::string::npos) << why;

  std::vector<uint8_t> padded(jpeg.begin(), jpeg.end() - 2);  // before the EOI marker
  padded.insert(padded.end(), {0x00, 0x00, 0x00, 0x00, 0xFF, 0xD9});
  expectMjpegDecodesTo(padded, g);
}

TEST(PixelFormat, ResultNeverReusesTheMemoryOfAPreviousImage) {
  const int w = 4, h = 2;
  std::vector<uint8_t> a(8, 1), b(8, 2);
  cv::Mat out;
  ASSERT_EQ(convertToGray(PixelFormat::kGrey, a.data(), a.size(), {w, h, w}, &out, nullptr),
            ConvertResult::kOk);
  const cv::Mat held = out;  // e.g. a frame the daemon queued
  ASSERT_EQ(convertToGray(PixelFormat::kGrey, b.data(), b.size(), {w, h, w}, &out, nullptr),
            ConvertResult::kOk);
  EXPECT_EQ(held.at<uint8_t>(0, 0), 1);
  EXPECT_EQ(out.at<uint8_t>(0, 0), 2);
}

}  // namespace
}  // namespace vcalib

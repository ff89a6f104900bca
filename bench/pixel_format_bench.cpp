// Benchmarks of the capture-format -> grey conversions at 1280x720 (per frame).
#include <benchmark/benchmark.h>

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vcalib/drivers/camera/pixel_format.h"

namespace {

constexpr int kW = 1280, kH = 720;

std::vector<uint8_t> rawFrame(vcalib::PixelFormat f) {
  const size_t stride = static_cast<size_t>(vcalib::packedBytesPerLine(f, kW));
  const size_t rows = f == vcalib::PixelFormat::kNv12 ? kH * 3 / 2 : kH;
  std::vector<uint8_t> buf(stride * rows);
  for (size_t i = 0; i < buf.size(); ++i) buf[i] = static_cast<uint8_t>(i * 31 + (i >> 11));
  return buf;
}

void convert(benchmark::State& state, vcalib::PixelFormat f, const std::vector<uint8_t>& buf,
             int stride) {
  cv::Mat gray;
  for (auto _ : state) {
    const auto rc =
        vcalib::convertToGray(f, buf.data(), buf.size(), {kW, kH, stride}, &gray, nullptr);
    benchmark::DoNotOptimize(rc);
    benchmark::DoNotOptimize(gray.data);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * kW * kH);
}

void BM_GreyToGray(benchmark::State& s) {
  convert(s, vcalib::PixelFormat::kGrey, rawFrame(vcalib::PixelFormat::kGrey), kW);
}
void BM_YuyvToGray(benchmark::State& s) {
  convert(s, vcalib::PixelFormat::kYuyv, rawFrame(vcalib::PixelFormat::kYuyv), 2 * kW);
}
void BM_Nv12ToGray(benchmark::State& s) {
  convert(s, vcalib::PixelFormat::kNv12, rawFrame(vcalib::PixelFormat::kNv12), kW);
}
void BM_MjpegToGray(benchmark::State& s) {
  // A road-like image: smooth gradient plus texture, JPEG quality 90.
  cv::Mat img(kH, kW, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, {0, 0}, 3.0);
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  convert(s, vcalib::PixelFormat::kMjpeg, jpeg, 0);
}

BENCHMARK(BM_GreyToGray)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_YuyvToGray)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Nv12ToGray)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MjpegToGray)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// Recorded-drive readers: timestamp parsing, PNG folder and video decoding to grey, per frame.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "vcalib/drivers/recorded/image_folder_source.h"
#include "vcalib/drivers/recorded/timestamps.h"
#include "vcalib/drivers/recorded/video_file_source.h"

namespace {

/// $VCALIB_SHARED_DATA, else ../shared/data relative to the source tree.
std::string sharedData() {
  if (const char* env = std::getenv("VCALIB_SHARED_DATA")) return env;
  const std::string src = __FILE__;
  return src.substr(0, src.rfind('/')) + "/../../shared/data";
}

// 10000 KITTI raw timestamps (one recording of 17 minutes at 10 Hz).
void BM_ParseTimestampFileKittiDateTime(benchmark::State& state) {
  std::string text;
  char line[64];
  for (int i = 0; i < 10000; ++i) {
    std::snprintf(line, sizeof(line), "2011-09-26 13:%02d:%02d.%09d\n", i / 600, (i / 10) % 60,
                  (i % 10) * 100000000 + 12345);
    text += line;
  }
  std::vector<int64_t> t;
  std::string why;
  for (auto _ : state) {
    if (!vcalib::recorded::parseTimestampFile(text, "bench", &t, &why))
      state.SkipWithError(why.c_str());
    benchmark::DoNotOptimize(t.data());
  }
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_ParseTimestampFileKittiDateTime)->Unit(benchmark::kMillisecond);

// One pass over the 51 KITTI frames (1241x376 grey PNG) per iteration.
void BM_ImageFolderKittiPng(benchmark::State& state) {
  const std::string dir = sharedData() + "/kitti_odometry_turn/image_l";
  vcalib::recorded::ImageFolderOptions opt;
  opt.fixed_fps = 10;
  int64_t frames = 0;
  for (auto _ : state) {
    vcalib::recorded::ImageFolderSource src(dir, opt);
    if (src.open() != 0) {
      state.SkipWithError(src.lastError().c_str());
      break;
    }
    vcalib::Frame f;
    while (src.read(&f, 0) == 0) ++frames;
  }
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_ImageFolderKittiPng)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// One pass over the 221 frames of the highway video (960x540 H.264 -> grey) per iteration.
void BM_VideoFileHighway(benchmark::State& state) {
  const std::string path = sharedData() + "/highway_video/solidWhiteRight.mp4";
  int64_t frames = 0;
  for (auto _ : state) {
    vcalib::recorded::VideoFileSource src(path);
    if (src.open() != 0) {
      state.SkipWithError(src.lastError().c_str());
      break;
    }
    vcalib::Frame f;
    while (src.read(&f, 0) == 0) ++frames;
  }
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_VideoFileHighway)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();

// Tests of ImageFolderSource: ordering, timestamps, layouts, and each named error.
#include "vcalib/drivers/recorded/image_folder_source.h"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

// A grey image whose pixel (0, 0) encodes `id`, so the delivered order can be checked.
cv::Mat idImage(int id, int w = 32, int h = 24) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(100));
  m.at<uint8_t>(0, 0) = static_cast<uint8_t>(id);
  return m;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(ImageFolderSource, NumericOrderAndTimestampsFromFile) {
  const std::string dir = test::scratchDir();
  // Unpadded numbers: name order would put 10 before 2.
  for (int i : {1, 2, 10}) cv::imwrite(dir + "/" + std::to_string(i) + ".png", idImage(i));
  writeFile(dir + "/timestamps.txt", "100.000000001\n100.1\n100.2\n");
  writeFile(dir + "/notes.md", "ignored");
  ImageFolderSource src(dir);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.state(), SourceState::kStreaming);
  EXPECT_EQ(src.frameCount(), 3);
  EXPECT_EQ(src.framePeriodNs(), 100000000);  // upper median of 99999999 and 100000000
  const int64_t expected_t[] = {100000000001LL, 100100000000LL, 100200000000LL};
  const int expected_id[] = {1, 2, 10};
  for (int i = 0; i < 3; ++i) {
    Frame f;
    ASSERT_EQ(src.read(&f, 0), 0) << src.lastError();
    EXPECT_EQ(f.t_ns, expected_t[i]);
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    ASSERT_EQ(f.gray.type(), CV_8UC1);
    EXPECT_EQ(f.gray.at<uint8_t>(0, 0), expected_id[i]);
  }
  Frame f;
  EXPECT_EQ(src.read(&f, 0), -ENODATA);
  EXPECT_EQ(src.state(), SourceState::kEndOfStream);
  EXPECT_EQ(src.stats().frames, 3);
}

TEST(ImageFolderSource, FramesSubfolderFixedRateStartAndMax) {
  const std::string dir = test::scratchDir();
  std::filesystem::create_directories(dir + "/frames");
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/frames/%06d.png", i);
    cv::imwrite(dir + name, idImage(i));
  }
  ImageFolderOptions opt;
  opt.fixed_fps = 30;
  opt.start_index = 2;
  opt.max_frames = 3;
  ImageFolderSource src(dir, opt);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.imageDir(), dir + "/frames");
  EXPECT_EQ(src.frameCount(), 3);
  EXPECT_EQ(src.framePeriodNs(), 33333333);
  for (int i = 2; i < 5; ++i) {
    Frame f;
    ASSERT_EQ(src.read(&f, 0), 0) << src.lastError();
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    EXPECT_EQ(f.t_ns, std::llround(i * 1e9 / 30));  // times stay those of the whole recording
    EXPECT_EQ(f.gray.at<uint8_t>(0, 0), i);
  }
  Frame f;
  EXPECT_EQ(src.read(&f, 0), -ENODATA);
}

TEST(ImageFolderSource, ReadsJpegAndPgmAndConvertsColourToGrey) {
  const std::string dir = test::scratchDir();
  cv::Mat colour(24, 32, CV_8UC3, cv::Scalar(0, 0, 255));  // pure red, BGR
  cv::imwrite(dir + "/a.jpg", colour);
  cv::imwrite(dir + "/b.pgm", idImage(7));
  ImageFolderOptions opt;
  opt.fixed_fps = 10;
  ImageFolderSource src(dir, opt);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  Frame f;
  ASSERT_EQ(src.read(&f, 0), 0);
  EXPECT_EQ(f.gray.type(), CV_8UC1);
  EXPECT_NEAR(f.gray.at<uint8_t>(12, 16), 76, 3);  // 0.299 * 255
  ASSERT_EQ(src.read(&f, 0), 0);
  EXPECT_EQ(f.gray.at<uint8_t>(0, 0), 7);
  EXPECT_EQ(f.t_ns, 100000000);
}

TEST(ImageFolderSource, OpenErrorsNameThePlace) {
  const std::string dir = test::scratchDir();
  std::string missing = dir + "/nope";
  {
    ImageFolderSource src(missing);
    EXPECT_EQ(src.open(), -ENOENT);
    EXPECT_EQ(src.lastError(), missing + ": not a folder");
  }
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -ENOENT);
    EXPECT_EQ(src.lastError(), dir + ": no PNG, JPEG or PGM images");
  }
  cv::imwrite(dir + "/0.png", idImage(0));
  cv::imwrite(dir + "/1.png", idImage(1));
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -ENOENT);
    EXPECT_EQ(src.lastError(), dir + "/timestamps.txt: not found, and no fixed frame rate is set");
    EXPECT_EQ(src.state(), SourceState::kClosed);
  }
  writeFile(dir + "/timestamps.txt", "0.1\n");
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + "/timestamps.txt: 1 timestamps for 2 images in " + dir);
  }
  writeFile(dir + "/timestamps.txt", "0.1\n0.2\n0.3\n0.4\n");
  cv::imwrite(dir + "/7.png", idImage(7));
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + "/timestamps.txt: 4 timestamps for 3 images in " + dir +
                                   ": image 7.png has no timestamp line (numbers from 0 or 1 "
                                   "index the lines)");
  }
  std::filesystem::remove(dir + "/7.png");
  writeFile(dir + "/timestamps.txt", "0.2\n0.2\n");
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(
        src.lastError().rfind(dir + "/timestamps.txt:2: timestamp 0.200000000 s is not after", 0),
        0u)
        << src.lastError();
  }
  writeFile(dir + "/timestamps.txt", "0.1\n0.2\n");
  {
    ImageFolderOptions opt;
    opt.start_index = 2;
    ImageFolderSource src(dir, opt);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + ": start index 2 but only 2 images");
  }
  {
    ImageFolderOptions opt;
    opt.expected_width = 640;
    opt.expected_height = 480;
    ImageFolderSource src(dir, opt);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + "/0.png: image is 32x24, expected 640x480");
  }
  {
    ImageFolderOptions opt;
    opt.timestamps_path = dir + "/other.txt";
    ImageFolderSource src(dir, opt);
    EXPECT_EQ(src.open(), -ENOENT);
    EXPECT_EQ(src.lastError(), dir + "/other.txt: timestamp file not found");
  }
  {
    ImageFolderOptions opt;
    opt.fixed_fps = -1;
    ImageFolderSource src(dir, opt);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + ": invalid options: fixed_fps must be >= 0");
  }
  cv::imwrite(dir + "/001.png", idImage(1));
  {
    ImageFolderSource src(dir);
    EXPECT_EQ(src.open(), -EINVAL);
    EXPECT_EQ(src.lastError(), dir + ": images 001.png and 1.png have the same number");
  }
}

// GIVEN a folder whose second image is not a PNG and whose third has another size
// WHEN read
// THEN each bad image fails its read with -EIO naming the file and is passed over (counted as
//   dropped); the end follows
TEST(ImageFolderSource, BadImageFailsTheReadAndIsPassedOver) {
  const std::string dir = test::scratchDir();
  cv::imwrite(dir + "/0.png", idImage(0));
  writeFile(dir + "/1.png", "this is not a PNG");
  cv::imwrite(dir + "/2.png", idImage(2, 64, 48));
  writeFile(dir + "/timestamps.txt", "0\n1\n2\n");
  ImageFolderSource src(dir);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  Frame f;
  ASSERT_EQ(src.read(&f, 0), 0);
  EXPECT_EQ(src.read(&f, 0), -EIO);
  EXPECT_EQ(src.lastError(), dir + "/1.png: cannot decode image");
  EXPECT_EQ(src.read(&f, 0), -EIO);  // the next image, of another size
  EXPECT_EQ(src.lastError(), dir + "/2.png: image is 64x48, but the first image is 32x24");
  EXPECT_EQ(src.read(&f, 0), -ENODATA);
  EXPECT_EQ(src.stats().frames, 1);
  EXPECT_EQ(src.stats().dropped, 2);
}

// GIVEN a KITTI-style numbered sequence (0000000000.png ...) of 6 timestamps whose image 2 is
//   missing and whose image 4 is a truncated PNG
// WHEN opened and read
// THEN it opens (the timestamps are not refused); image 2 fails its read with -ENOENT naming the
//   missing file, image 4 with -EIO naming it; every delivered frame has its own timestamp and
//   its index as the sequence number, so the gaps show
TEST(ImageFolderSource, MissingAndTruncatedImagesOfANumberedSequenceAreDroppedFrames) {
  const std::string dir = test::scratchDir();
  char name[32];
  for (int i = 0; i < 6; ++i) {
    std::snprintf(name, sizeof name, "/%010d.png", i);
    if (i != 2) {
      ASSERT_TRUE(cv::imwrite(dir + name, idImage(i)));
    }
  }
  const std::string truncated = dir + "/0000000004.png";
  std::filesystem::resize_file(truncated, std::filesystem::file_size(truncated) / 2);
  writeFile(dir + "/timestamps.txt", "0.0\n0.1\n0.2\n0.3\n0.4\n0.5\n");
  ImageFolderSource src(dir);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.frameCount(), 6);
  EXPECT_EQ(src.missingImages(), 1);
  EXPECT_EQ(src.files()[2], "");
  std::vector<int> delivered;
  int missing = 0, bad = 0;
  for (int k = 0; k < 10; ++k) {
    Frame f;
    const int rc = src.read(&f, 0);
    if (rc == -ENODATA) break;
    if (rc == -ENOENT) {
      ++missing;
      EXPECT_EQ(src.lastError().rfind(dir + "/0000000002.png: missing", 0), 0u) << src.lastError();
      continue;
    }
    if (rc == -EIO) {
      ++bad;
      EXPECT_EQ(src.lastError().rfind(truncated + ": cannot decode image", 0), 0u)
          << src.lastError();
      continue;
    }
    ASSERT_EQ(rc, 0) << src.lastError();
    EXPECT_EQ(f.gray.at<uint8_t>(0, 0), static_cast<int>(f.sequence));
    EXPECT_EQ(f.t_ns, static_cast<int64_t>(f.sequence) * 100'000'000);
    delivered.push_back(static_cast<int>(f.sequence));
  }
  EXPECT_EQ(delivered, (std::vector<int>{0, 1, 3, 5}));
  EXPECT_EQ(missing, 1);
  EXPECT_EQ(bad, 1);
  EXPECT_EQ(src.stats().dropped, 2);
}

// GIVEN numbered images from 1 (1.png, 3.png) with 3 timestamp lines, and numbered images from 10
//   with a gap (10, 11, 13) at a fixed rate
// WHEN read THEN image k has line k, and the gap at the fixed rate is a missing image 12.png
TEST(ImageFolderSource, NumberingFromOneAndGapsAtAFixedRate) {
  {
    const std::string dir = test::scratchDir();
    cv::imwrite(dir + "/1.png", idImage(1));
    cv::imwrite(dir + "/3.png", idImage(3));
    writeFile(dir + "/timestamps.txt", "1\n2\n3\n");
    ImageFolderSource src(dir);
    ASSERT_EQ(src.open(), 0) << src.lastError();
    Frame f;
    ASSERT_EQ(src.read(&f, 0), 0);
    EXPECT_EQ(f.t_ns, 1'000'000'000);
    EXPECT_EQ(src.read(&f, 0), -ENOENT);
    EXPECT_EQ(src.lastError().rfind(dir + "/2.png: missing", 0), 0u) << src.lastError();
    ASSERT_EQ(src.read(&f, 0), 0);
    EXPECT_EQ(f.t_ns, 3'000'000'000);
    EXPECT_EQ(f.gray.at<uint8_t>(0, 0), 3);
  }
  {
    const std::string dir = test::scratchDir();
    for (int i : {10, 11, 13}) cv::imwrite(dir + "/" + std::to_string(i) + ".png", idImage(i));
    ImageFolderOptions opt;
    opt.fixed_fps = 10;
    ImageFolderSource src(dir, opt);
    ASSERT_EQ(src.open(), 0) << src.lastError();
    EXPECT_EQ(src.frameCount(), 4);
    Frame f;
    ASSERT_EQ(src.read(&f, 0), 0);
    ASSERT_EQ(src.read(&f, 0), 0);
    EXPECT_EQ(src.read(&f, 0), -ENOENT);
    EXPECT_EQ(src.lastError().rfind(dir + "/12.png: missing", 0), 0u) << src.lastError();
    ASSERT_EQ(src.read(&f, 0), 0);
    EXPECT_EQ(f.sequence, 3u);
    EXPECT_EQ(f.t_ns, 300'000'000);
  }
}

// GIVEN a folder whose first image cannot be decoded
// WHEN opened THEN the second fixes the size; the first fails its read and the second follows
TEST(ImageFolderSource, UndecodableFirstImageIsADroppedFrame) {
  const std::string dir = test::scratchDir();
  writeFile(dir + "/0.png", "not a PNG");
  cv::imwrite(dir + "/1.png", idImage(1));
  ImageFolderOptions opt;
  opt.fixed_fps = 10;
  ImageFolderSource src(dir, opt);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  EXPECT_EQ(src.width(), 32);
  EXPECT_EQ(src.firstImagePath(), dir + "/1.png");
  Frame f;
  EXPECT_EQ(src.read(&f, 0), -EIO);
  ASSERT_EQ(src.read(&f, 0), 0);
  EXPECT_EQ(f.sequence, 1u);
}

TEST(ImageFolderSource, ImageOfAnotherSizeFailsTheRead) {
  const std::string dir = test::scratchDir();
  cv::imwrite(dir + "/0.png", idImage(0));
  cv::imwrite(dir + "/1.png", idImage(1, 64, 48));
  ImageFolderOptions opt;
  opt.fixed_fps = 10;
  ImageFolderSource src(dir, opt);
  ASSERT_EQ(src.open(), 0) << src.lastError();
  Frame f;
  ASSERT_EQ(src.read(&f, 0), 0);
  EXPECT_EQ(src.read(&f, 0), -EIO);
  EXPECT_EQ(src.lastError(), dir + "/1.png: image is 64x48, but the first image is 32x24");
}

TEST(ImageFolderSource, ReadBeforeOpenIsAnError) {
  ImageFolderSource src(test::scratchDir());
  Frame f;
  EXPECT_EQ(src.read(&f, 0), -EBADF);
  EXPECT_EQ(src.frameCount(), std::nullopt);
}

TEST(SortImageNames, LexicographicWhenNotAllNumbers) {
  std::vector<std::string> names{"b10.png", "b2.png", "a.png"};
  std::string why;
  ASSERT_TRUE(sortImageNames(&names, &why));
  EXPECT_EQ(names, (std::vector<std::string>{"a.png", "b10.png", "b2.png"}));
}

}  // namespace
}  // namespace vcalib::recorded

// ImageFolderSource: a FrameSource over a folder of image files with a timestamp file or a fixed
// rate.
#include "drivers/recorded/image_folder_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "drivers/log.h"
#include "drivers/recorded/timestamps.h"

namespace vcalib::recorded {
namespace fs = std::filesystem;

bool ImageFolderOptions::isValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(fixed_fps >= 0) || !std::isfinite(fixed_fps)) return fail("fixed_fps must be >= 0");
  if (fixed_fps != 0 && fixed_fps < 1e-3) return fail("fixed_fps must be 0 or >= 0.001");
  if (start_index < 0) return fail("start_index must be >= 0");
  if (max_frames < 0) return fail("max_frames must be >= 0");
  if (expected_width < 0 || expected_height < 0 || (expected_width == 0) != (expected_height == 0))
    return fail("expected_width and expected_height must both be 0 or both be positive");
  return true;
}

bool isImageFileName(const std::string& name) {
  std::string ext = fs::path(name).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".pgm";
}

bool sortImageNames(std::vector<std::string>* names, std::string* why) {
  auto stemOf = [](const std::string& n) { return fs::path(n).stem().string(); };
  const bool numeric = std::all_of(names->begin(), names->end(), [&](const std::string& n) {
    const std::string s = stemOf(n);
    return !s.empty() && s.size() <= 18 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  });
  if (!numeric) {
    std::sort(names->begin(), names->end());
    return true;
  }
  auto number = [&](const std::string& n) { return std::stoll(stemOf(n)); };
  std::sort(names->begin(), names->end(), [&](const std::string& a, const std::string& b) {
    const long long na = number(a), nb = number(b);
    return na != nb ? na < nb : a < b;
  });
  for (size_t i = 1; i < names->size(); ++i) {
    if (number((*names)[i]) == number((*names)[i - 1])) {
      if (why) *why = "images " + (*names)[i - 1] + " and " + (*names)[i] + " have the same number";
      return false;
    }
  }
  return true;
}

ImageFolderSource::ImageFolderSource(std::string dir, ImageFolderOptions options)
    : dir_(std::move(dir)), options_(std::move(options)), log_prefix_("recorded") {}

ImageFolderSource::~ImageFolderSource() {
  close();
}

int ImageFolderSource::failOpen(int err, const std::string& msg) {
  error_ = msg;
  VCALIB_LOG_ERROR(log_prefix_, "%s", msg.c_str());
  files_.clear();
  t_ns_.clear();
  state_ = SourceState::kClosed;
  return err;
}

int ImageFolderSource::open() {
  close();
  error_.clear();
  std::string why;
  if (!options_.isValid(&why)) return failOpen(-EINVAL, dir_ + ": invalid options: " + why);
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) return failOpen(-ENOENT, dir_ + ": not a folder");
  image_dir_ =
      fs::is_directory(fs::path(dir_) / "frames", ec) ? (fs::path(dir_) / "frames").string() : dir_;
  std::vector<std::string> names;
  for (fs::directory_iterator it(image_dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (isImageFileName(name) && it->is_regular_file(ec)) names.push_back(name);
  }
  if (ec) return failOpen(-EIO, image_dir_ + ": cannot list: " + ec.message());
  if (names.empty()) return failOpen(-ENOENT, image_dir_ + ": no PNG, JPEG or PGM images");
  if (!sortImageNames(&names, &why)) return failOpen(-EINVAL, image_dir_ + ": " + why);
  const int64_t count = static_cast<int64_t>(names.size());

  const std::string ts_path = options_.timestamps_path.empty()
                                  ? (fs::path(image_dir_) / "timestamps.txt").string()
                                  : options_.timestamps_path;
  std::vector<int64_t> t_ns;
  if (fs::exists(ts_path, ec)) {
    if (!readTimestampFile(ts_path, &t_ns, &why)) return failOpen(-EINVAL, why);
    if (static_cast<int64_t>(t_ns.size()) != count)
      return failOpen(-EINVAL, ts_path + ": " + std::to_string(t_ns.size()) + " timestamps for " +
                                   std::to_string(count) + " images in " + image_dir_);
  } else if (!options_.timestamps_path.empty()) {
    return failOpen(-ENOENT, ts_path + ": timestamp file not found");
  } else if (options_.fixed_fps > 0) {
    for (int64_t i = 0; i < count; ++i)
      t_ns.push_back(std::llround(static_cast<double>(i) * 1e9 / options_.fixed_fps));
  } else {
    return failOpen(-ENOENT, ts_path + ": not found, and no fixed frame rate is set");
  }
  if (options_.start_index >= count)
    return failOpen(-EINVAL, image_dir_ + ": start index " + std::to_string(options_.start_index) +
                                 " but only " + std::to_string(count) + " images");
  for (auto& n : names) n = (fs::path(image_dir_) / n).string();
  files_ = std::move(names);
  t_ns_ = std::move(t_ns);
  period_ns_ = medianPeriodNs(t_ns_);
  next_ = options_.start_index;
  end_ = options_.max_frames > 0 ? std::min(count, next_ + options_.max_frames) : count;

  // The first delivered image fixes the size every other image must have.
  cv::Mat first;
  try {
    first = cv::imread(files_[next_], cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    return failOpen(-EIO, files_[next_] + ": cannot decode image: " + e.what());
  }
  if (first.empty()) return failOpen(-EIO, files_[next_] + ": cannot decode image");
  if (options_.expected_width > 0 &&
      (first.cols != options_.expected_width || first.rows != options_.expected_height))
    return failOpen(-EINVAL, files_[next_] + ": image is " + std::to_string(first.cols) + "x" +
                                 std::to_string(first.rows) + ", expected " +
                                 std::to_string(options_.expected_width) + "x" +
                                 std::to_string(options_.expected_height));
  width_ = first.cols;
  height_ = first.rows;
  stats_ = {};
  state_ = SourceState::kStreaming;
  VCALIB_LOG_INFO(log_prefix_, "%lld images %dx%d from %s", static_cast<long long>(end_ - next_),
                  width_, height_, image_dir_.c_str());
  return 0;
}

void ImageFolderSource::close() {
  state_ = SourceState::kClosed;
}

int ImageFolderSource::read(Frame* frame, int /*timeout_ms*/) {
  if (state_ == SourceState::kClosed) return -EBADF;
  if (next_ >= end_) {
    state_ = SourceState::kEndOfStream;
    return -ENODATA;
  }
  const std::string& path = files_[next_];
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    error_ = path + ": cannot decode image: " + e.what();
    VCALIB_LOG_ERROR(log_prefix_, "%s", error_.c_str());
    return -EIO;
  }
  if (img.empty()) {
    error_ = path + ": cannot decode image";
    VCALIB_LOG_ERROR(log_prefix_, "%s", error_.c_str());
    return -EIO;
  }
  if (img.cols != width_ || img.rows != height_) {
    error_ = path + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
             ", but the first image is " + std::to_string(width_) + "x" + std::to_string(height_);
    VCALIB_LOG_ERROR(log_prefix_, "%s", error_.c_str());
    return -EIO;
  }
  frame->t_ns = t_ns_[next_];
  frame->sequence = static_cast<uint64_t>(next_);
  frame->gray = std::move(img);
  ++next_;
  ++stats_.frames;
  return 0;
}

std::optional<int64_t> ImageFolderSource::frameCount() const {
  if (files_.empty()) return std::nullopt;
  return end_ - options_.start_index;
}

int64_t ImageFolderSource::framePeriodNs() const {
  return period_ns_;
}

int64_t medianPeriodNs(const std::vector<int64_t>& t_ns) {
  if (t_ns.size() < 2) return 0;
  std::vector<int64_t> dt(t_ns.size() - 1);
  for (size_t i = 1; i < t_ns.size(); ++i) dt[i - 1] = t_ns[i] - t_ns[i - 1];
  std::nth_element(dt.begin(), dt.begin() + static_cast<ptrdiff_t>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

}  // namespace vcalib::recorded

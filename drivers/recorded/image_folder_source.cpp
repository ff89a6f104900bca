// ImageFolderSource: a FrameSource over a folder of image files with a timestamp file or a fixed
// rate.
#include "vcalib/drivers/recorded/image_folder_source.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vcalib/drivers/log.h"
#include "vcalib/drivers/recorded/timestamps.h"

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
  // Numbered images (every stem a number) sit at the slot of their number: a missing number is a
  // dropped frame (its slot stays empty), not a reason to refuse the folder.
  std::vector<int64_t> numbers;
  for (const auto& n : names) {
    const std::string stem = fs::path(n).stem().string();
    if (stem.empty() || stem.size() > 18 ||
        !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      numbers.clear();
      break;
    }
    numbers.push_back(std::stoll(stem));
  }
  const std::string ts_path = options_.timestamps_path.empty()
                                  ? (fs::path(image_dir_) / "timestamps.txt").string()
                                  : options_.timestamps_path;
  std::vector<int64_t> t_ns;
  int64_t slots = count;
  number_offset_ = 0;
  if (fs::exists(ts_path, ec)) {
    if (!readTimestampFile(ts_path, &t_ns, &why)) return failOpen(-EINVAL, why);
    const int64_t n_ts = static_cast<int64_t>(t_ns.size());
    const std::string mismatch = ts_path + ": " + std::to_string(n_ts) + " timestamps for " +
                                 std::to_string(count) + " images in " + image_dir_;
    if (n_ts != count) {
      // Image number k has timestamp line k + 1 (numbers from 0, as KITTI's) or line k (from 1).
      if (count > n_ts) return failOpen(-EINVAL, mismatch);
      if (numbers.empty())
        return failOpen(-EINVAL, mismatch +
                                     " (the names are not numbers, so a missing image "
                                     "cannot be placed)");
      if (numbers.back() < n_ts)
        number_offset_ = 0;
      else if (numbers.front() >= 1 && numbers.back() <= n_ts)
        number_offset_ = 1;
      else
        return failOpen(-EINVAL,
                        mismatch + ": image " + names.back() +
                            " has no timestamp line (numbers from 0 or 1 index the lines)");
      slots = n_ts;
    }
  } else if (!options_.timestamps_path.empty()) {
    return failOpen(-ENOENT, ts_path + ": timestamp file not found");
  } else if (options_.fixed_fps > 0) {
    if (!numbers.empty()) {
      number_offset_ = numbers.front();
      slots = numbers.back() - numbers.front() + 1;
      if (slots - count > count)
        return failOpen(-EINVAL, image_dir_ + ": the image numbers " +
                                     std::to_string(numbers.front()) + ".." +
                                     std::to_string(numbers.back()) + " have more gaps (" +
                                     std::to_string(slots - count) + ") than images (" +
                                     std::to_string(count) + ")");
    }
    for (int64_t i = 0; i < slots; ++i)
      t_ns.push_back(std::llround(static_cast<double>(i) * 1e9 / options_.fixed_fps));
  } else {
    return failOpen(-ENOENT, ts_path + ": not found, and no fixed frame rate is set");
  }
  if (options_.start_index >= slots)
    return failOpen(-EINVAL, image_dir_ + ": start index " + std::to_string(options_.start_index) +
                                 " but only " + std::to_string(slots) + " images");
  std::vector<std::string> files(static_cast<size_t>(slots));
  for (int64_t i = 0; i < count; ++i) {
    const int64_t slot = slots == count ? i : numbers[static_cast<size_t>(i)] - number_offset_;
    files[static_cast<size_t>(slot)] =
        (fs::path(image_dir_) / names[static_cast<size_t>(i)]).string();
  }
  // Names of missing images: the numbering's zero padding and extension (of the first image).
  const std::string first_stem = fs::path(names.front()).stem().string();
  name_width_ = first_stem.size() > 1 && first_stem[0] == '0' ? first_stem.size() : 0;
  name_ext_ = fs::path(names.front()).extension().string();
  files_ = std::move(files);
  t_ns_ = std::move(t_ns);
  period_ns_ = medianPeriodNs(t_ns_);
  next_ = options_.start_index;
  end_ = options_.max_frames > 0 ? std::min(slots, next_ + options_.max_frames) : slots;
  missing_ = 0;
  for (int64_t i = next_; i < end_; ++i) missing_ += files_[static_cast<size_t>(i)].empty();
  if (missing_ > 0) {
    int64_t first = next_;
    while (!files_[static_cast<size_t>(first)].empty()) ++first;
    VCALIB_LOG_WARN(log_prefix_, "%s: %lld of %lld images missing (dropped frames), the first %s",
                    image_dir_.c_str(), static_cast<long long>(missing_),
                    static_cast<long long>(end_ - next_), expectedPath(first).c_str());
  }

  // The first decodable image fixes the size every other image must have (the ones before it
  // are dropped frames, reported by read()).
  cv::Mat first;
  std::string first_error;
  for (int64_t i = next_; i < end_ && first.empty(); ++i) {
    const std::string& path = files_[static_cast<size_t>(i)];
    if (path.empty()) continue;
    first_error = decodeGrey(path, &first);
    if (first.empty()) continue;
    first_path_ = path;
  }
  if (first.empty())
    return failOpen(-EIO, first_error.empty() ? image_dir_ + ": no image to deliver"
                                              : first_error + " (and no other image decodes)");
  if (options_.expected_width > 0 &&
      (first.cols != options_.expected_width || first.rows != options_.expected_height))
    return failOpen(-EINVAL, first_path_ + ": image is " + std::to_string(first.cols) + "x" +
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

std::string ImageFolderSource::expectedPath(int64_t slot) const {
  std::string number = std::to_string(slot + number_offset_);
  if (number.size() < name_width_) number.insert(0, name_width_ - number.size(), '0');
  return (fs::path(image_dir_) / (number + name_ext_)).string();
}

std::string ImageFolderSource::decodeGrey(const std::string& path, cv::Mat* img) {
  try {
    *img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    img->release();
    return path + ": cannot decode image: " + e.what();
  }
  return img->empty() ? path + ": cannot decode image" : "";
}

int ImageFolderSource::read(Frame* frame, int /*timeout_ms*/) {
  if (state_ == SourceState::kClosed) return -EBADF;
  if (next_ >= end_) {
    state_ = SourceState::kEndOfStream;
    return -ENODATA;
  }
  // A bad slot is passed over: the next read() delivers the image after it, whose sequence
  // number then shows the gap.
  const int64_t slot = next_++;
  const std::string& path = files_[static_cast<size_t>(slot)];
  if (path.empty()) {
    error_ = expectedPath(slot) + ": missing (the frame has a timestamp but no image)";
    ++stats_.dropped;
    return -ENOENT;
  }
  cv::Mat img;
  error_ = decodeGrey(path, &img);
  if (error_.empty() && (img.cols != width_ || img.rows != height_))
    error_ = path + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
             ", but the first image is " + std::to_string(width_) + "x" + std::to_string(height_);
  if (!error_.empty()) {
    ++stats_.dropped;
    return -EIO;
  }
  frame->t_ns = t_ns_[static_cast<size_t>(slot)];
  frame->sequence = static_cast<uint64_t>(slot);
  frame->gray = std::move(img);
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

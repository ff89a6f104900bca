// ImageFolderSource: a FrameSource over a folder of image files with a timestamp file or a fixed
// rate.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vcalib/drivers/camera/frame_source.h"

namespace vcalib::recorded {

struct ImageFolderOptions {
  /// Frame rate for t_ns = index / fps when there is no timestamp file; 0: the file is required.
  double fixed_fps = 0.0;
  /// Timestamp file; "" means <image folder>/timestamps.txt (used when it exists).
  std::string timestamps_path;
  int64_t start_index = 0;  ///< first frame delivered, index into the sorted images
  int64_t max_frames = 0;   ///< deliver at most this many frames (0: all)
  int expected_width = 0;   ///< required image size, px (0: the size of the first image)
  int expected_height = 0;

  bool isValid(std::string* why) const;
};

/// Reads DIR/*.{png,jpg,jpeg,pgm} (or DIR/frames/... when DIR has a frames/ folder, as the
/// simulator's drive writer lays it out) in name order (numeric order when every name is a
/// number), as 8-bit grey. open() validates the folder: at least one image, the timestamp file
/// (strictly increasing) or a fixed rate, the start index, and the first decodable image's size.
/// The timestamp file has one line per image; when images are numbered (every stem a number),
/// it may have more: image k has line k + 1 (numbers from 0, as KITTI's) or line k (from 1), and
/// a line without its image is a missing image (a dropped frame). With a fixed rate, numbered
/// images are placed by number from the first one, so a gap in the numbers is missing images.
/// read() passes over a missing image (-ENOENT) and over one that cannot be decoded or whose
/// size differs (-EIO), naming the file in lastError() and counting it in stats().dropped; the
/// next read() delivers the image after it, with its own index as the sequence number (so the
/// gap shows as non-consecutive frames).
class ImageFolderSource : public FrameSource {
 public:
  ImageFolderSource(std::string dir, ImageFolderOptions options = {});
  ~ImageFolderSource() override;
  ImageFolderSource(const ImageFolderSource&) = delete;
  ImageFolderSource& operator=(const ImageFolderSource&) = delete;

  /// 0, or -ENOENT (folder or timestamp file missing), -EINVAL (invalid content); see lastError().
  int open() override;
  void close() override;
  /// 0 with the next frame; -ENODATA at the end; -ENOENT for a missing image, -EIO for a bad one
  /// (each passed over: read() again for the next); -EBADF when not open.
  int read(Frame* frame, int timeout_ms) override;
  SourceState state() const override { return state_; }
  FrameSourceStats stats() const override { return stats_; }
  std::optional<int64_t> frameCount() const override;
  int64_t framePeriodNs() const override;

  /// The last error, naming the file (and line) and the problem; "" when none.
  const std::string& lastError() const { return error_; }
  /// The folder the images are read from (DIR or DIR/frames), valid after open().
  const std::string& imageDir() const { return image_dir_; }
  /// All images of the folder in delivery order ("" for a missing one) and their timestamps, one
  /// per frame slot, valid after open().
  const std::vector<std::string>& files() const { return files_; }
  const std::vector<int64_t>& timestampsNs() const { return t_ns_; }
  /// The image that fixed the size (the first decodable one delivered), valid after open().
  const std::string& firstImagePath() const { return first_path_; }
  /// Missing images among the frames to deliver (timestamps or numbers without an image).
  int64_t missingImages() const { return missing_; }
  /// Image size (from the first delivered image), valid after open().
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int failOpen(int err, const std::string& msg);
  /// The path a missing image of this slot would have (the numbering's padding and extension).
  std::string expectedPath(int64_t slot) const;
  /// Reads path as 8-bit grey into *img; "" or the problem naming the file (img then empty).
  static std::string decodeGrey(const std::string& path, cv::Mat* img);

  std::string dir_;
  ImageFolderOptions options_;
  std::string log_prefix_;  ///< "recorded"; messages name the file
  SourceState state_ = SourceState::kClosed;
  FrameSourceStats stats_;
  std::string error_;
  std::string image_dir_;
  std::vector<std::string> files_;
  std::vector<int64_t> t_ns_;
  int64_t next_ = 0;  ///< index of the next image to deliver
  int64_t end_ = 0;   ///< one past the last image to deliver
  int width_ = 0, height_ = 0;
  int64_t period_ns_ = 0;
  int64_t number_offset_ = 0;  ///< image number of slot 0 (numbered images)
  size_t name_width_ = 0;      ///< zero-padded width of the numbers (0: not padded)
  std::string name_ext_;       ///< extension of the numbered images
  std::string first_path_;
  int64_t missing_ = 0;
};

/// Median (the upper one for an even count) difference of consecutive timestamps, ns (0 for
/// fewer than two).
int64_t medianPeriodNs(const std::vector<int64_t>& t_ns);

/// Sorts image file names: numerically when every stem is a decimal number, else by name.
/// False with *why when two names have the same number (e.g. "7.png" and "007.png").
bool sortImageNames(std::vector<std::string>* names, std::string* why);

/// True for the extensions ImageFolderSource reads (.png, .jpg, .jpeg, .pgm, any case).
bool isImageFileName(const std::string& name);

}  // namespace vcalib::recorded

// Capture pixel formats (GREY, YUYV, UYVY, NV12, MJPEG) and their conversion to 8-bit grey.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <opencv2/core/mat.hpp>

namespace vcalib {

enum class PixelFormat { kGrey, kYuyv, kUyvy, kNv12, kMjpeg };

/// The V4L2 fourcc text: "GREY", "YUYV", "UYVY", "NV12", "MJPG".
const char* toString(PixelFormat format);
/// Parses a fourcc text (case-insensitive; "MJPEG" is accepted for "MJPG"). false if unknown.
bool parsePixelFormat(std::string_view name, PixelFormat* format);
/// The V4L2_PIX_FMT_* code.
uint32_t toFourcc(PixelFormat format);
/// Inverse of toFourcc; false for formats vcalib does not convert.
bool fromFourcc(uint32_t fourcc, PixelFormat* format);
/// Four printable characters of a fourcc ("YUYV"), '?' for unprintable bytes.
std::string fourccToString(uint32_t fourcc);

/// Geometry of a captured image, as the driver reported it.
struct ImageLayout {
  int width = 0;
  int height = 0;
  int bytes_per_line = 0;  ///< stride of the first (luma) plane, bytes
};

/// Stride of a tightly packed first plane (what a driver reporting 0 means).
int packedBytesPerLine(PixelFormat format, int width);
/// Bytes a buffer of a raw format must hold to be converted (0 for MJPEG: any size).
size_t requiredBytes(PixelFormat format, const ImageLayout& layout);

/// Outcome of convertToGray.
enum class ConvertResult {
  kOk,
  kFormatMismatch,  ///< a raw buffer too short, or a JPEG of another size: the format changed
  kCorrupt,         ///< an undecodable JPEG (drop the frame)
};

/// Converts one captured buffer into a new, owned CV_8UC1 image in *gray (one copy; *gray never
/// aliases data nor the memory of a previous *gray, which others may still hold). GREY and NV12
/// copy the luma plane, YUYV/UYVY take the Y bytes, MJPEG decodes grey only. On failure *why
/// says why and *gray is empty.
ConvertResult convertToGray(PixelFormat format, const uint8_t* data, size_t bytes_used,
                            const ImageLayout& layout, cv::Mat* gray, std::string* why);

}  // namespace vcalib

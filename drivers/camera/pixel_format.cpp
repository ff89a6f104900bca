// Capture pixel formats (GREY, YUYV, UYVY, NV12, MJPEG) and their conversion to 8-bit grey.
#include "vcalib/drivers/camera/pixel_format.h"

#include <linux/videodev2.h>

#include <turbojpeg.h>

#include <cctype>
#include <cstring>

#include <opencv2/core.hpp>

namespace vcalib {

namespace {
struct FormatName {
  PixelFormat format;
  const char* name;
  uint32_t fourcc;
};
constexpr FormatName kFormats[] = {{PixelFormat::kGrey, "GREY", V4L2_PIX_FMT_GREY},
                                   {PixelFormat::kYuyv, "YUYV", V4L2_PIX_FMT_YUYV},
                                   {PixelFormat::kUyvy, "UYVY", V4L2_PIX_FMT_UYVY},
                                   {PixelFormat::kNv12, "NV12", V4L2_PIX_FMT_NV12},
                                   {PixelFormat::kMjpeg, "MJPG", V4L2_PIX_FMT_MJPEG}};

// MJPEG through libjpeg-turbo's TurboJPEG API: the luma plane only (no chroma upsampling or colour
// conversion), and without the ~140 shared libraries OpenCV's imgcodecs loads (GDAL among them).
class JpegDecoder {
 public:
  JpegDecoder() : handle_(tjInitDecompress()) {}
  ~JpegDecoder() {
    if (handle_) tjDestroy(handle_);
  }
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  ConvertResult decode(const uint8_t* data, size_t bytes, const ImageLayout& l, cv::Mat* gray,
                       std::string* why) {
    auto fail = [&](const std::string& msg, ConvertResult r = ConvertResult::kCorrupt) {
      *gray = cv::Mat();
      if (why) *why = msg;
      return r;
    };
    if (!handle_)
      return fail("MJPEG decoder could not be created: " + std::string(tjGetErrorStr()));
    const auto size = static_cast<unsigned long>(bytes);
    int w = 0, h = 0, subsamp = 0, colorspace = 0;
    if (tjDecompressHeader3(handle_, data, size, &w, &h, &subsamp, &colorspace) != 0)
      return fail("MJPEG header not decodable (" + std::to_string(bytes) +
                  " bytes): " + tjGetErrorStr2(handle_));
    if (w != l.width || h != l.height)
      return fail("MJPEG frame is " + std::to_string(w) + "x" + std::to_string(h) +
                      ", negotiated " + std::to_string(l.width) + "x" + std::to_string(l.height),
                  ConvertResult::kFormatMismatch);
    gray->create(h, w, CV_8UC1);
    if (tjDecompress2(handle_, data, size, gray->data, w, static_cast<int>(gray->step[0]), h,
                      TJPF_GRAY, TJFLAG_LIMITSCANS) != 0) {
      const char* msg = tjGetErrorStr2(handle_);
      // Warnings such as extraneous bytes before a marker leave the picture whole (some cameras
      // produce them on every frame); a truncated frame's missing rows would be made-up grey.
      if (tjGetErrorCode(handle_) != TJERR_WARNING || std::strstr(msg, "Premature end"))
        return fail("MJPEG decode failed (" + std::to_string(bytes) + " bytes): " + msg);
    }
    return ConvertResult::kOk;
  }

 private:
  tjhandle handle_;
};

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::toupper(static_cast<unsigned char>(a[i])) !=
        std::toupper(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}
}  // namespace

const char* toString(PixelFormat format) {
  for (const auto& f : kFormats)
    if (f.format == format) return f.name;
  return "?";
}

bool parsePixelFormat(std::string_view name, PixelFormat* format) {
  if (equalsIgnoreCase(name, "MJPEG")) name = "MJPG";
  for (const auto& f : kFormats) {
    if (equalsIgnoreCase(name, f.name)) {
      *format = f.format;
      return true;
    }
  }
  return false;
}

uint32_t toFourcc(PixelFormat format) {
  for (const auto& f : kFormats)
    if (f.format == format) return f.fourcc;
  return 0;
}

bool fromFourcc(uint32_t fourcc, PixelFormat* format) {
  for (const auto& f : kFormats) {
    if (f.fourcc == fourcc) {
      *format = f.format;
      return true;
    }
  }
  return false;
}

std::string fourccToString(uint32_t fourcc) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    const auto c = static_cast<unsigned char>((fourcc >> (8 * i)) & 0xff);
    if (std::isprint(c)) s[static_cast<size_t>(i)] = static_cast<char>(c);
  }
  return s;
}

int packedBytesPerLine(PixelFormat format, int width) {
  switch (format) {
    case PixelFormat::kYuyv:
    case PixelFormat::kUyvy:
      return 2 * width;
    case PixelFormat::kGrey:
    case PixelFormat::kNv12:
      return width;
    case PixelFormat::kMjpeg:
      return 0;
  }
  return 0;
}

size_t requiredBytes(PixelFormat format, const ImageLayout& l) {
  if (format == PixelFormat::kMjpeg || l.height <= 0) return 0;
  const size_t stride = static_cast<size_t>(l.bytes_per_line);
  const size_t last_row = static_cast<size_t>(packedBytesPerLine(format, l.width));
  // The last row need not be padded; NV12's chroma plane is not needed for grey.
  return stride * static_cast<size_t>(l.height - 1) + last_row;
}

ConvertResult convertToGray(PixelFormat format, const uint8_t* data, size_t bytes_used,
                            const ImageLayout& l, cv::Mat* gray, std::string* why) {
  *gray = cv::Mat();
  auto fail = [&](const std::string& msg, ConvertResult result = ConvertResult::kFormatMismatch) {
    if (why) *why = msg;
    return result;
  };
  if (format == PixelFormat::kMjpeg) {
    if (bytes_used == 0) return fail("empty MJPEG buffer", ConvertResult::kCorrupt);
    thread_local JpegDecoder decoder;  // one per capture thread, reused for every frame
    return decoder.decode(data, bytes_used, l, gray, why);
  }
  if (l.width <= 0 || l.height <= 0 || l.bytes_per_line < packedBytesPerLine(format, l.width))
    return fail("bad layout " + std::to_string(l.width) + "x" + std::to_string(l.height) +
                " stride " + std::to_string(l.bytes_per_line));
  const size_t need = requiredBytes(format, l);
  if (bytes_used < need)
    return fail(std::string(toString(format)) + " buffer holds " + std::to_string(bytes_used) +
                " bytes, " + std::to_string(need) + " needed");
  const auto stride = static_cast<size_t>(l.bytes_per_line);
  auto* p = const_cast<uint8_t*>(data);
  cv::Mat out(l.height, l.width, CV_8UC1);
  switch (format) {
    case PixelFormat::kGrey:
    case PixelFormat::kNv12:
      cv::Mat(l.height, l.width, CV_8UC1, p, stride).copyTo(out);
      break;
    case PixelFormat::kYuyv:
      cv::extractChannel(cv::Mat(l.height, l.width, CV_8UC2, p, stride), out, 0);
      break;
    case PixelFormat::kUyvy:
      cv::extractChannel(cv::Mat(l.height, l.width, CV_8UC2, p, stride), out, 1);
      break;
    case PixelFormat::kMjpeg:
      break;
  }
  *gray = out;
  return ConvertResult::kOk;
}

}  // namespace vcalib

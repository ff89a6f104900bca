// LcmPublisher: publishes vcalib.extrinsics_t, extrinsics_v2_t and status_t on configurable LCM
// channels.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "vcalib/extrinsics_t.hpp"
#include "vcalib/extrinsics_v2_t.hpp"
#include "vcalib/status_t.hpp"

namespace lcm {
class LCM;
}

namespace vcalib {

/// "VCALIB_<KIND>_<CAMERA>" with the camera name upper-cased and every non-alphanumeric
/// character replaced by '_', e.g. defaultChannel("EXTRINSICS", "front-left") ==
/// "VCALIB_EXTRINSICS_FRONT_LEFT".
std::string defaultChannel(std::string_view kind, std::string_view camera);

/// The LCM output as configured; empty fields take the defaults.
struct LcmOutputOptions {
  std::string url;                 ///< "" = LCM's default (udpm://239.255.76.67:7667?ttl=0)
  std::string extrinsics_channel;  ///< "" = defaultChannel("EXTRINSICS", camera)
  std::string status_channel;      ///< "" = defaultChannel("STATUS", camera)
  /// "" = defaultChannel("EXTRINSICS2", camera) (not "EXTRINSICS_V2": subscribers of
  /// "VCALIB_EXTRINSICS_.*" expect extrinsics_t on every channel that regex matches)
  std::string extrinsics_v2_channel;
  /// Checks the URL's provider (udpm://, memq://, file://) and that set channels differ.
  bool isValid(std::string* why) const;
};

/// The text explaining why lcm_create failed for url and how to fix it (shown to the user).
std::string lcmCreateFailureMessage(const std::string& url);

/// Publishes the calibration outputs of one camera. Not copyable. publish*() are thread-safe
/// (LCM's publish is); open()/close() must not race with them.
class LcmPublisher {
 public:
  enum class State { kClosed, kOpen };

  /// url: an LCM provider URL ("" = LCM's default, udpm://239.255.76.67:7667?ttl=0); also
  /// memq:// (in-process) and file://PATH?mode=w (an LCM log file).
  LcmPublisher(std::string url, std::string extrinsics_channel, std::string status_channel,
               std::string extrinsics_v2_channel);
  /// From configuration, with the default channels of camera where the options leave them empty.
  LcmPublisher(const LcmOutputOptions& options, std::string_view camera);
  ~LcmPublisher();
  LcmPublisher(const LcmPublisher&) = delete;
  LcmPublisher& operator=(const LcmPublisher&) = delete;

  /// Creates the LCM instance. false with *why set (naming the URL, and for UDP multicast the
  /// route it needs and the exact fix) on failure.
  bool open(std::string* why);
  void close();
  State state() const { return state_; }

  /// 0 on success, -ENOTCONN when not open, -EIO when LCM failed to send, -EINVAL when
  /// num_rejections does not match the array sizes (extrinsics messages).
  int publishExtrinsics(const extrinsics_t& msg);
  int publishExtrinsicsV2(const extrinsics_v2_t& msg);
  int publishStatus(const status_t& msg);

  /// The LCM instance (for in-process subscribers and tests); nullptr when closed.
  lcm::LCM* handle() { return lcm_.get(); }
  const std::string& url() const { return url_; }
  const std::string& extrinsicsChannel() const { return extrinsics_channel_; }
  const std::string& statusChannel() const { return status_channel_; }
  const std::string& extrinsicsV2Channel() const { return extrinsics_v2_channel_; }
  /// Messages LCM failed to send since construction.
  int64_t publishErrors() const { return publish_errors_; }

 private:
  int publishEncoded(const std::string& channel, const void* data, int size);
  /// Encodes and publishes; -EINVAL when the encoder fails.
  template <typename Message>
  int publishMessage(const std::string& channel, const Message& msg);

  std::string url_;
  std::string extrinsics_channel_;
  std::string status_channel_;
  std::string extrinsics_v2_channel_;
  std::string log_prefix_;
  std::unique_ptr<lcm::LCM> lcm_;
  State state_ = State::kClosed;
  int64_t publish_errors_ = 0;
  bool last_publish_failed_ = false;
};

}  // namespace vcalib

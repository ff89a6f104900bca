// LcmPublisher: publishes vcalib.extrinsics_t, extrinsics_v2_t, extrinsics_v3_t and status_t on
// configurable LCM channels.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "vcalib/drivers/output/lcm_messages.h"
#include "vcalib/extrinsics_t.hpp"
#include "vcalib/extrinsics_v2_t.hpp"
#include "vcalib/extrinsics_v3_t.hpp"
#include "vcalib/status_t.hpp"

namespace lcm {
class LCM;
}

namespace vcalib {

/// "VCALIB_<KIND>_<CAMERA>" with the camera name upper-cased and every non-alphanumeric
/// character replaced by '_', e.g. defaultChannel("EXTRINSICS", "front-left") ==
/// "VCALIB_EXTRINSICS_FRONT_LEFT".
std::string defaultChannel(std::string_view kind, std::string_view camera);

/// The LCM channels of one camera's outputs. The extrinsics versions are on channels named
/// EXTRINSICS, EXTRINSICS2, EXTRINSICS3 (not EXTRINSICS_V2: subscribers of "VCALIB_EXTRINSICS_.*"
/// expect extrinsics_t on every channel that regex matches).
struct LcmChannels {
  std::string extrinsics;     ///< vcalib.extrinsics_t, default VCALIB_EXTRINSICS_<CAMERA>
  std::string status;         ///< vcalib.status_t, default VCALIB_STATUS_<CAMERA>
  std::string extrinsics_v2;  ///< vcalib.extrinsics_v2_t, default VCALIB_EXTRINSICS2_<CAMERA>
  std::string extrinsics_v3;  ///< vcalib.extrinsics_v3_t, default VCALIB_EXTRINSICS3_<CAMERA>

  /// A copy with camera's default channel (defaultChannel) wherever a name is empty.
  LcmChannels withDefaults(std::string_view camera) const;
  /// "" when every name is set and all differ; otherwise the problem, naming the channels by
  /// their configuration keys (output.<kind>_channel), with *key (if given) the one at fault.
  std::string problem(std::string* key = nullptr) const;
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
  LcmPublisher(std::string url, LcmChannels channels);
  ~LcmPublisher();
  LcmPublisher(const LcmPublisher&) = delete;
  LcmPublisher& operator=(const LcmPublisher&) = delete;

  /// Creates the LCM instance. false with *why set on failure: the channels' problem, or the URL
  /// and, for UDP multicast, the route it needs and the exact fix.
  bool open(std::string* why);
  void close();
  State state() const { return state_; }

  /// 0 on success, -ENOTCONN when not open, -EIO when LCM failed to send, -EINVAL when
  /// num_rejections does not match the array sizes (extrinsics messages).
  int publishExtrinsics(const extrinsics_t& msg);
  int publishExtrinsicsV2(const extrinsics_v2_t& msg);
  int publishExtrinsicsV3(const extrinsics_v3_t& msg);
  /// Publishes the calibration in every extrinsics version (extrinsics_t, _v2_t, _v3_t, built by
  /// lcm_messages.h), each on its channel; the first error, or 0.
  int publishCalibration(const Calibration& calibration, const ExtrinsicsExtras& extras);
  int publishStatus(const status_t& msg);

  /// The LCM instance (for in-process subscribers and tests); nullptr when closed.
  lcm::LCM* handle() { return lcm_.get(); }
  const std::string& url() const { return url_; }
  const LcmChannels& channels() const { return channels_; }
  /// Messages LCM failed to send since construction.
  int64_t publishErrors() const { return publish_errors_; }

 private:
  int publishEncoded(const std::string& channel, const void* data, int size);
  /// Encodes and publishes; -EINVAL when the encoder fails.
  template <typename Message>
  int publishMessage(const std::string& channel, const Message& msg);

  std::string url_;
  LcmChannels channels_;
  std::string log_prefix_;
  std::unique_ptr<lcm::LCM> lcm_;
  State state_ = State::kClosed;
  int64_t publish_errors_ = 0;
  bool last_publish_failed_ = false;
};

}  // namespace vcalib

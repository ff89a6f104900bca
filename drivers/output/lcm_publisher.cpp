// LcmPublisher: publishes vcalib.extrinsics_t, extrinsics_v2_t, extrinsics_v3_t and status_t on
// configurable LCM channels.
#include "vcalib/drivers/output/lcm_publisher.h"

#include <cctype>
#include <cerrno>
#include <iterator>
#include <utility>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "vcalib/drivers/log.h"

namespace vcalib {

std::string defaultChannel(std::string_view kind, std::string_view camera) {
  std::string out = "VCALIB_";
  out.append(kind);
  out += '_';
  for (const char ch : camera) {
    const auto u = static_cast<unsigned char>(ch);
    out += std::isalnum(u) ? static_cast<char>(std::toupper(u)) : '_';
  }
  return out;
}

LcmChannels LcmChannels::withDefaults(std::string_view camera) const {
  LcmChannels c = *this;
  if (c.extrinsics.empty()) c.extrinsics = defaultChannel("EXTRINSICS", camera);
  if (c.status.empty()) c.status = defaultChannel("STATUS", camera);
  if (c.extrinsics_v2.empty()) c.extrinsics_v2 = defaultChannel("EXTRINSICS2", camera);
  if (c.extrinsics_v3.empty()) c.extrinsics_v3 = defaultChannel("EXTRINSICS3", camera);
  return c;
}

std::string LcmChannels::problem(std::string* key) const {
  const std::pair<const char*, const std::string*> named[] = {
      {"extrinsics_channel", &extrinsics},
      {"status_channel", &status},
      {"extrinsics_v2_channel", &extrinsics_v2},
      {"extrinsics_v3_channel", &extrinsics_v3}};
  for (size_t i = 0; i < std::size(named); ++i) {
    if (key) *key = named[i].first;
    if (named[i].second->empty()) return std::string("'") + named[i].first + "' is empty";
    for (size_t j = 0; j < i; ++j)
      if (*named[i].second == *named[j].second)
        return std::string("'") + named[j].first + "' and '" + named[i].first +
               "' must differ (both are '" + *named[i].second + "')";
  }
  return "";
}

std::string lcmCreateFailureMessage(const std::string& url) {
  const std::string shown =
      url.empty() ? "the default URL (udpm://239.255.76.67:7667?ttl=0)" : "URL '" + url + "'";
  std::string msg = "lcm: cannot start LCM with " + shown + ": ";
  if (url.empty() || url.rfind("udpm://", 0) == 0) {
    msg +=
        "check the group address and port; UDP multicast also needs a multicast route (none may "
        "exist on a machine without a default "
        "route); fix: run `ip route add 239.0.0.0/8 dev lo` as root (and `ip link set lo up`), "
        "or set the LCM URL to memq:// (in-process) or file:///path/to/log.lcm?mode=w "
        "(write an LCM log)";
  } else if (url.rfind("file://", 0) == 0) {
    msg +=
        "cannot open the log file (does its folder exist and is it writable? use "
        "file://PATH?mode=w to write)";
  } else if (url.rfind("memq://", 0) == 0) {
    msg += "the in-process memq:// provider failed";
  } else {
    msg += "unknown or unsupported provider (use udpm://, memq:// or file://PATH?mode=w)";
  }
  return msg;
}

LcmPublisher::LcmPublisher(std::string url, LcmChannels channels)
    : url_(std::move(url)),
      channels_(std::move(channels)),
      log_prefix_("lcm " + (url_.empty() ? std::string("default") : url_)) {}

LcmPublisher::~LcmPublisher() {
  close();
}

bool LcmPublisher::open(std::string* why) {
  if (state_ == State::kOpen) return true;
  if (const std::string problem = channels_.problem(); !problem.empty()) {
    if (why) *why = "lcm: " + problem;
    return false;
  }
  auto lcm = std::make_unique<lcm::LCM>(url_);
  if (!lcm->good()) {
    if (why) *why = lcmCreateFailureMessage(url_);
    return false;
  }
  lcm_ = std::move(lcm);
  state_ = State::kOpen;
  VCALIB_LOG_INFO(log_prefix_, "publishing on %s, %s, %s and %s", channels_.extrinsics.c_str(),
                  channels_.extrinsics_v2.c_str(), channels_.extrinsics_v3.c_str(),
                  channels_.status.c_str());
  return true;
}

void LcmPublisher::close() {
  lcm_.reset();
  state_ = State::kClosed;
}

int LcmPublisher::publishEncoded(const std::string& channel, const void* data, int size) {
  if (state_ != State::kOpen) return -ENOTCONN;
  if (lcm_->publish(channel, data, static_cast<unsigned>(size)) != 0) {
    ++publish_errors_;
    if (!last_publish_failed_)
      VCALIB_LOG_WARN(log_prefix_, "publishing on %s failed (further failures counted only)",
                      channel.c_str());
    last_publish_failed_ = true;
    return -EIO;
  }
  if (last_publish_failed_) VCALIB_LOG_NOTICE(log_prefix_, "publishing works again");
  last_publish_failed_ = false;
  return 0;
}

template <typename Message>
int LcmPublisher::publishMessage(const std::string& channel, const Message& msg) {
  const int size = msg.getEncodedSize();
  std::vector<uint8_t> buf(static_cast<size_t>(size));
  if (msg.encode(buf.data(), 0, size) != size) return -EINVAL;
  return publishEncoded(channel, buf.data(), size);
}

namespace {

/// lcm-gen's encoder indexes the arrays by num_rejections: an inconsistent message is refused.
template <typename Message>
bool rejectionArraysConsistent(const Message& msg) {
  return msg.num_rejections >= 0 &&
         static_cast<size_t>(msg.num_rejections) == msg.rejection_reason.size() &&
         msg.rejection_reason.size() == msg.rejection_count.size();
}

}  // namespace

int LcmPublisher::publishExtrinsics(const extrinsics_t& msg) {
  if (!rejectionArraysConsistent(msg)) return -EINVAL;
  return publishMessage(channels_.extrinsics, msg);
}

int LcmPublisher::publishExtrinsicsV2(const extrinsics_v2_t& msg) {
  if (!rejectionArraysConsistent(msg)) return -EINVAL;
  return publishMessage(channels_.extrinsics_v2, msg);
}

int LcmPublisher::publishExtrinsicsV3(const extrinsics_v3_t& msg) {
  if (!rejectionArraysConsistent(msg)) return -EINVAL;
  return publishMessage(channels_.extrinsics_v3, msg);
}

int LcmPublisher::publishCalibration(const Calibration& c, const ExtrinsicsExtras& extras) {
  const int rc1 = publishExtrinsics(toExtrinsicsMessage(c, extras));
  const int rc2 = publishExtrinsicsV2(toExtrinsicsV2Message(c, extras));
  const int rc3 = publishExtrinsicsV3(toExtrinsicsV3Message(c, extras));
  return rc1 != 0 ? rc1 : rc2 != 0 ? rc2 : rc3;
}

int LcmPublisher::publishStatus(const status_t& msg) {
  return publishMessage(channels_.status, msg);
}

}  // namespace vcalib

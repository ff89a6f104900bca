// LcmPublisher: publishes vcalib.extrinsics_t, extrinsics_v2_t and status_t on configurable LCM
// channels.
#include "drivers/output/lcm_publisher.h"

#include <cctype>
#include <cerrno>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "drivers/log.h"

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

bool LcmOutputOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why) *why = "lcm: " + msg;
    return false;
  };
  if (!url.empty() && url.rfind("udpm://", 0) != 0 && url.rfind("memq://", 0) != 0 &&
      url.rfind("file://", 0) != 0)
    return fail(
        "'url' must be empty (LCM's default) or start with udpm://, memq:// or file://, got '" +
        url + "'");
  if (!extrinsics_channel.empty() && extrinsics_channel == status_channel)
    return fail("'extrinsics_channel' and 'status_channel' must differ");
  if (!extrinsics_v2_channel.empty() &&
      (extrinsics_v2_channel == extrinsics_channel || extrinsics_v2_channel == status_channel))
    return fail(
        "'extrinsics_v2_channel' must differ from 'extrinsics_channel' and 'status_channel'");
  return true;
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

LcmPublisher::LcmPublisher(std::string url, std::string extrinsics_channel,
                           std::string status_channel, std::string extrinsics_v2_channel)
    : url_(std::move(url)),
      extrinsics_channel_(std::move(extrinsics_channel)),
      status_channel_(std::move(status_channel)),
      extrinsics_v2_channel_(std::move(extrinsics_v2_channel)),
      log_prefix_("lcm " + (url_.empty() ? std::string("default") : url_)) {}

LcmPublisher::LcmPublisher(const LcmOutputOptions& options, std::string_view camera)
    : LcmPublisher(options.url,
                   options.extrinsics_channel.empty() ? defaultChannel("EXTRINSICS", camera)
                                                      : options.extrinsics_channel,
                   options.status_channel.empty() ? defaultChannel("STATUS", camera)
                                                  : options.status_channel,
                   options.extrinsics_v2_channel.empty() ? defaultChannel("EXTRINSICS2", camera)
                                                         : options.extrinsics_v2_channel) {}

LcmPublisher::~LcmPublisher() {
  close();
}

bool LcmPublisher::open(std::string* why) {
  if (state_ == State::kOpen) return true;
  if (extrinsics_channel_.empty() || status_channel_.empty() || extrinsics_v2_channel_.empty()) {
    if (why) *why = "lcm: the extrinsics, extrinsics v2 and status channel names must not be empty";
    return false;
  }
  if (extrinsics_channel_ == status_channel_ || extrinsics_v2_channel_ == extrinsics_channel_ ||
      extrinsics_v2_channel_ == status_channel_) {
    if (why)
      *why = "lcm: the extrinsics ('" + extrinsics_channel_ + "'), extrinsics v2 ('" +
             extrinsics_v2_channel_ + "') and status ('" + status_channel_ +
             "') channels must differ";
    return false;
  }
  auto lcm = std::make_unique<lcm::LCM>(url_);
  if (!lcm->good()) {
    if (why) *why = lcmCreateFailureMessage(url_);
    return false;
  }
  lcm_ = std::move(lcm);
  state_ = State::kOpen;
  VCALIB_LOG_INFO(log_prefix_, "publishing on %s, %s and %s", extrinsics_channel_.c_str(),
                  extrinsics_v2_channel_.c_str(), status_channel_.c_str());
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
  return publishMessage(extrinsics_channel_, msg);
}

int LcmPublisher::publishExtrinsicsV2(const extrinsics_v2_t& msg) {
  if (!rejectionArraysConsistent(msg)) return -EINVAL;
  return publishMessage(extrinsics_v2_channel_, msg);
}

int LcmPublisher::publishStatus(const status_t& msg) {
  return publishMessage(status_channel_, msg);
}

}  // namespace vcalib

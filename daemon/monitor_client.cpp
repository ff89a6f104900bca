// vcalib monitor's LCM side: regex subscriptions that decode messages into a MonitorModel.
#include "daemon/monitor_client.h"

#include <time.h>

#include <algorithm>
#include <cstdio>

#include <lcm/lcm-cpp.hpp>

namespace vcalib::monitor {

int64_t monotonicNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

MonitorSubscriber::MonitorSubscriber(lcm::LCM* lcm, MonitorModel* model,
                                     std::function<int64_t()> now_ns)
    : lcm_(lcm), model_(model), now_ns_(std::move(now_ns)) {}

MonitorSubscriber::~MonitorSubscriber() {
  if (extrinsics_sub_) lcm_unsubscribe(lcm_->getUnderlyingLCM(), extrinsics_sub_);
  if (extrinsics_v3_sub_) lcm_unsubscribe(lcm_->getUnderlyingLCM(), extrinsics_v3_sub_);
  if (status_sub_) lcm_unsubscribe(lcm_->getUnderlyingLCM(), status_sub_);
}

bool MonitorSubscriber::subscribe(std::string* why) {
  if (lcm_ == nullptr || !lcm_->good()) {
    if (why) *why = "monitor: the LCM instance is not usable";
    return false;
  }
  if (!extrinsics_sub_)
    extrinsics_sub_ = lcm_subscribe(lcm_->getUnderlyingLCM(), kExtrinsicsChannelRegex,
                                    &MonitorSubscriber::extrinsicsHandler, this);
  if (!extrinsics_v3_sub_)
    extrinsics_v3_sub_ = lcm_subscribe(lcm_->getUnderlyingLCM(), kExtrinsicsV3ChannelRegex,
                                       &MonitorSubscriber::extrinsicsV3Handler, this);
  if (!status_sub_)
    status_sub_ = lcm_subscribe(lcm_->getUnderlyingLCM(), kStatusChannelRegex,
                                &MonitorSubscriber::statusHandler, this);
  if (!extrinsics_sub_ || !extrinsics_v3_sub_ || !status_sub_) {
    if (why)
      *why =
          "monitor: LCM refused the subscriptions to VCALIB_EXTRINSICS_.* / VCALIB_EXTRINSICS3_.* "
          "/ VCALIB_STATUS_.*";
    return false;
  }
  return true;
}

void MonitorSubscriber::extrinsicsHandler(const lcm_recv_buf_t* rbuf, const char* channel,
                                          void* self) {
  static_cast<MonitorSubscriber*>(self)->onMessage<extrinsics_t>(rbuf, channel,
                                                                 &MonitorModel::onExtrinsics);
}

void MonitorSubscriber::extrinsicsV3Handler(const lcm_recv_buf_t* rbuf, const char* channel,
                                            void* self) {
  static_cast<MonitorSubscriber*>(self)->onMessage<extrinsics_v3_t>(rbuf, channel,
                                                                    &MonitorModel::onExtrinsicsV3);
}

void MonitorSubscriber::statusHandler(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
  static_cast<MonitorSubscriber*>(self)->onMessage<status_t>(rbuf, channel,
                                                             &MonitorModel::onStatus);
}

template <typename Message>
void MonitorSubscriber::onMessage(const lcm_recv_buf_t* rbuf, const std::string& channel,
                                  bool (MonitorModel::*on)(const std::string&, const Message&,
                                                           int64_t)) {
  Message msg;
  const int size = static_cast<int>(std::min<uint32_t>(rbuf->data_size, INT32_MAX));
  if (msg.decode(rbuf->data, 0, size) < 0) {
    model_->onDecodeError(channel);
    return;
  }
  if ((model_->*on)(channel, msg, now_ns_()) && json_sink_) json_sink_(jsonLine(channel, msg));
}

OnceState onceState(const MonitorModel& model, double elapsed_s, double timeout_s,
                    double settle_s) {
  if (model.everyCameraHasExtrinsics() && elapsed_s >= std::min(settle_s, timeout_s))
    return OnceState::kDone;
  if (elapsed_s >= timeout_s) return OnceState::kTimedOut;
  return OnceState::kWaiting;
}

std::string nothingArrivedMessage(const std::string& url, double timeout_s) {
  const std::string shown = url.empty() ? "the LCM default URL (udpm://239.255.76.67:7667)" : url;
  char head[160];
  std::snprintf(head, sizeof(head), "no vcalib message arrived within %.1f s on ", timeout_s);
  return std::string(head) + shown +
         ". Check that vcalibd is running (systemctl status 'vcalibd@*'), that it publishes on "
         "the same LCM URL, and, for UDP multicast, that this host has a multicast route "
         "(e.g. 'ip route add 224.0.0.0/4 dev eth0', or 'dev lo' on a single machine) and the "
         "sender's ttl reaches this host (ttl=0 stays on the sender's machine).";
}

}  // namespace vcalib::monitor

// vcalib monitor's LCM side: regex subscriptions that decode messages into a MonitorModel.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <lcm/lcm.h>

#include "daemon/monitor_view.h"

namespace lcm {
class LCM;
class ReceiveBuffer;
class Subscription;
}  // namespace lcm

namespace vcalib::monitor {

/// Channel patterns the monitor subscribes to (LCM regexes, implicitly anchored).
inline constexpr const char* kExtrinsicsChannelRegex = "VCALIB_EXTRINSICS_.*";
/// extrinsics_v3_t, for the estimate's uncertainty (extrinsics_t has none).
inline constexpr const char* kExtrinsicsV3ChannelRegex = "VCALIB_EXTRINSICS3_.*";
inline constexpr const char* kStatusChannelRegex = "VCALIB_STATUS_.*";

/// CLOCK_MONOTONIC, ns (the monitor's receive clock).
int64_t monotonicNowNs();

/// Subscribes an LCM instance to the vcalib channels; decoded messages go to the model (and,
/// as JSON lines, to an optional sink). Not copyable; unsubscribes on destruction.
class MonitorSubscriber {
 public:
  /// Called with each accepted message as one JSON line (see jsonLine()).
  using JsonSink = std::function<void(const std::string& line)>;

  /// lcm and model must outlive the subscriber; now_ns defaults to monotonicNowNs.
  MonitorSubscriber(lcm::LCM* lcm, MonitorModel* model,
                    std::function<int64_t()> now_ns = monotonicNowNs);
  ~MonitorSubscriber();
  MonitorSubscriber(const MonitorSubscriber&) = delete;
  MonitorSubscriber& operator=(const MonitorSubscriber&) = delete;

  /// Subscribes to kExtrinsicsChannelRegex, kExtrinsicsV3ChannelRegex and kStatusChannelRegex;
  /// false (and *why) if LCM refuses.
  bool subscribe(std::string* why);
  void setJsonSink(JsonSink sink) { json_sink_ = std::move(sink); }

 private:
  // LCM's C API with static trampolines: the C++ member-function subscription trips UBSan's
  // vptr check inside lcm-cpp.hpp (GCC 12), which aborts the sanitizer build.
  static void extrinsicsHandler(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  static void extrinsicsV3Handler(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  static void statusHandler(const lcm_recv_buf_t* rbuf, const char* channel, void* self);
  /// Decodes rbuf as Message and hands it to the model's on(); counts a decode error.
  template <typename Message>
  void onMessage(const lcm_recv_buf_t* rbuf, const std::string& channel,
                 bool (MonitorModel::*on)(const std::string&, const Message&, int64_t));

  lcm::LCM* lcm_;
  MonitorModel* model_;
  std::function<int64_t()> now_ns_;
  JsonSink json_sink_;
  lcm_subscription_t* extrinsics_sub_ = nullptr;
  lcm_subscription_t* extrinsics_v3_sub_ = nullptr;
  lcm_subscription_t* status_sub_ = nullptr;
};

/// Progress of `vcalib monitor --once`.
enum class OnceState {
  kWaiting,   ///< keep listening
  kDone,      ///< every camera heard has sent extrinsics (after the settle time)
  kTimedOut,  ///< timeout reached first
};

/// --once is done when at least one camera was heard, each camera heard has sent extrinsics and
/// settle_s has passed (so that cameras publishing slowly are seen too); it times out at
/// timeout_s. settle_s is capped at timeout_s.
OnceState onceState(const MonitorModel& model, double elapsed_s, double timeout_s, double settle_s);

/// The message for "nothing arrived": names the URL and the multicast route to check.
std::string nothingArrivedMessage(const std::string& url, double timeout_s);

}  // namespace vcalib::monitor

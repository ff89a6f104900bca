// Mapping of configured DBC signals to vehicle speed and yaw rate samples (units, sign, staleness).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vcalib/drivers/can/can_frame.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/estimator/types.h"

namespace vcalib {

enum class SpeedUnit { kKmH, kMS, kMph };
enum class YawRateUnit { kDegS, kRadS };

/// Parses "km/h", "m/s" or "mph"; false on anything else.
bool parseSpeedUnit(std::string_view text, SpeedUnit* unit);
/// Parses "deg/s" or "rad/s"; false on anything else.
bool parseYawRateUnit(std::string_view text, YawRateUnit* unit);

/// Which DBC signals carry the vehicle motion, and how to turn them into SI units.
struct VehicleSignalConfig {
  /// "MESSAGE.SIGNAL" of the speed; several (e.g. four wheel speeds) are averaged.
  std::vector<std::string> speed_signals;
  SpeedUnit speed_unit = SpeedUnit::kKmH;  ///< unit of the decoded speed signals
  double speed_scale = 1.0;                ///< correction factor (e.g. tyre circumference), > 0
  std::string yaw_rate_signal;             ///< "MESSAGE.SIGNAL", empty when the car has none
  YawRateUnit yaw_rate_unit = YawRateUnit::kDegS;
  int yaw_rate_sign = 1;        ///< +1 when the signal is positive turning left, -1 otherwise
  double yaw_rate_scale = 1.0;  ///< correction factor, > 0
  int stale_timeout_ms = 200;   ///< a value older than this is not reported, > 0

  /// False (with *why naming the key) when a field is out of range.
  bool isValid(std::string* why) const;
};

/// Counters of the decoder.
struct VehicleSignalStats {
  uint64_t frames = 0;                               ///< frames of configured messages
  uint64_t samples = 0;                              ///< samples emitted
  uint64_t decode_errors = 0;                        ///< frames that could not be decoded (all ids)
  std::map<uint32_t, uint64_t> decode_errors_by_id;  ///< per CAN id
  std::string last_error;                            ///< most recent decode error, with the CAN id
};

/// Turns CAN frames into VehicleSample values per a VehicleSignalConfig and a DBC.
class VehicleSignalDecoder {
 public:
  /// Resolves the configured signals in the DBC. False (with *why naming the missing message or
  /// signal, or the invalid key) on error; the decoder is then unconfigured.
  bool configure(const Dbc& dbc, const VehicleSignalConfig& config, std::string* why);

  /// The CAN ids carrying configured signals (for kernel receive filters).
  std::vector<CanId> kernelFilterIds() const;

  /// Feeds one frame. Returns a sample when it completes a speed measurement (all configured
  /// speed signals seen since the previous sample) or carries the yaw rate; the sample holds
  /// every quantity whose latest value is at most stale_timeout_ms old. Frames of other ids
  /// return nothing; undecodable frames are counted, never fatal.
  std::optional<VehicleSample> decode(const CanFrame& frame);

  /// True when no speed value younger than stale_timeout_ms exists at now_ns.
  bool speedStale(int64_t now_ns) const;
  /// True when no yaw-rate value younger than stale_timeout_ms exists at now_ns.
  bool yawRateStale(int64_t now_ns) const;

  const VehicleSignalStats& stats() const { return stats_; }

 private:
  struct Slot {  ///< one configured signal
    std::string qualified_name;
    CanId id;
    DbcSignal signal;
    std::optional<DbcSignal> multiplexor;  ///< the switch, when signal is multiplexed
    bool fresh = false;                    ///< seen since the last speed sample
    double value = 0.0;
    int64_t t_ns = 0;
  };
  bool resolve(const Dbc& dbc, const std::string& qualified, Slot* slot, std::string* why);
  bool read(const Slot& slot, const CanFrame& frame, bool* present, double* value);
  bool fresh(int64_t t_ns, int64_t now_ns) const;
  VehicleSample sampleAt(int64_t t_ns) const;

  std::vector<Slot> speed_;
  Slot yaw_;
  bool have_yaw_signal_ = false;
  bool have_speed_ = false;
  bool have_yaw_ = false;
  double speed_m_s_ = 0.0;
  int64_t speed_t_ns_ = 0;
  double yaw_rate_rad_s_ = 0.0;
  int64_t yaw_t_ns_ = 0;
  double speed_to_m_s_ = 1.0;
  double yaw_to_rad_s_ = 1.0;
  int64_t stale_ns_ = 0;
  VehicleSignalStats stats_;
};

}  // namespace vcalib

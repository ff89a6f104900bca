// Vehicle speed and yaw rate from configured DBC signals: resolution, decoding, units, staleness.
#include "vcalib/drivers/can/vehicle_signals.h"

#include <algorithm>
#include <cmath>

#include "vcalib/drivers/can/dbc_codec.h"

namespace vcalib {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

bool parseSpeedUnit(std::string_view text, SpeedUnit* unit) {
  if (text == "km/h") {
    *unit = SpeedUnit::kKmH;
  } else if (text == "m/s") {
    *unit = SpeedUnit::kMS;
  } else if (text == "mph") {
    *unit = SpeedUnit::kMph;
  } else {
    return false;
  }
  return true;
}

bool parseYawRateUnit(std::string_view text, YawRateUnit* unit) {
  if (text == "deg/s") {
    *unit = YawRateUnit::kDegS;
  } else if (text == "rad/s") {
    *unit = YawRateUnit::kRadS;
  } else {
    return false;
  }
  return true;
}

bool VehicleSignalConfig::isValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto qualified = [](const std::string& s) {
    size_t dot = s.find('.');
    return dot != std::string::npos && dot > 0 && dot + 1 < s.size() &&
           s.find('.', dot + 1) == std::string::npos;
  };
  if (speed_signals.empty()) return fail("speed_signals: at least one MESSAGE.SIGNAL is needed");
  for (const auto& s : speed_signals)
    if (!qualified(s)) return fail("speed_signals: '" + s + "' is not MESSAGE.SIGNAL");
  if (!yaw_rate_signal.empty() && !qualified(yaw_rate_signal))
    return fail("yaw_rate_signal: '" + yaw_rate_signal + "' is not MESSAGE.SIGNAL");
  if (!(speed_scale > 0.0) || !std::isfinite(speed_scale))
    return fail("speed_scale: must be a positive number");
  if (!(yaw_rate_scale > 0.0) || !std::isfinite(yaw_rate_scale))
    return fail("yaw_rate_scale: must be a positive number");
  if (yaw_rate_sign != 1 && yaw_rate_sign != -1) return fail("yaw_rate_sign: must be 1 or -1");
  if (stale_timeout_ms <= 0) return fail("stale_timeout_ms: must be > 0");
  return true;
}

bool VehicleSignalDecoder::resolve(const Dbc& dbc, const std::string& qualified, Slot* slot,
                                   std::string* why) {
  size_t dot = qualified.find('.');
  std::string msg_name = qualified.substr(0, dot), sig_name = qualified.substr(dot + 1);
  const DbcMessage* m = dbc.messageByName(msg_name);
  if (!m) {
    if (why) *why = "message " + msg_name + " (of " + qualified + ") is not in the DBC";
    return false;
  }
  const DbcSignal* s = m->signal(sig_name);
  if (!s) {
    if (why) *why = "signal " + sig_name + " is not in message " + msg_name + " of the DBC";
    return false;
  }
  slot->qualified_name = qualified;
  slot->id = CanId{m->id, m->extended};
  slot->signal = *s;
  slot->multiplexor.reset();
  if (!s->multiplexor.empty()) {
    const DbcSignal* mux = m->signal(s->multiplexor);
    if (mux) slot->multiplexor = *mux;
  }
  return true;
}

bool VehicleSignalDecoder::configure(const Dbc& dbc, const VehicleSignalConfig& config,
                                     std::string* why) {
  *this = VehicleSignalDecoder{};
  if (!config.isValid(why)) return false;
  std::vector<Slot> speed(config.speed_signals.size());
  for (size_t i = 0; i < speed.size(); ++i)
    if (!resolve(dbc, config.speed_signals[i], &speed[i], why)) return false;
  Slot yaw;
  if (!config.yaw_rate_signal.empty() && !resolve(dbc, config.yaw_rate_signal, &yaw, why))
    return false;
  speed_ = std::move(speed);
  yaw_ = std::move(yaw);
  have_yaw_signal_ = !config.yaw_rate_signal.empty();
  switch (config.speed_unit) {
    case SpeedUnit::kKmH:
      speed_to_m_s_ = 1.0 / 3.6;
      break;
    case SpeedUnit::kMS:
      speed_to_m_s_ = 1.0;
      break;
    case SpeedUnit::kMph:
      speed_to_m_s_ = 0.44704;
      break;
  }
  speed_to_m_s_ *= config.speed_scale;
  yaw_to_rad_s_ = (config.yaw_rate_unit == YawRateUnit::kDegS ? kPi / 180.0 : 1.0) *
                  config.yaw_rate_sign * config.yaw_rate_scale;
  stale_ns_ = int64_t{config.stale_timeout_ms} * 1000000;
  return true;
}

std::vector<CanId> VehicleSignalDecoder::kernelFilterIds() const {
  std::vector<CanId> ids;
  auto add = [&ids](CanId id) {
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  };
  for (const auto& s : speed_) add(s.id);
  if (have_yaw_signal_) add(yaw_.id);
  return ids;
}

bool VehicleSignalDecoder::read(const Slot& slot, const CanFrame& frame, bool* present,
                                double* value) {
  std::string why;
  *present = false;
  if (slot.multiplexor) {
    uint64_t sel = 0;
    if (!extractRaw(*slot.multiplexor, frame.data.data(), frame.len, &sel, &why)) {
      stats_.last_error = "CAN id " + std::to_string(frame.id) + ": " + why;
      return false;
    }
    bool selected = false;
    for (const auto& r : slot.signal.mux_ranges)
      selected = selected || (sel >= r.first && sel <= r.second);
    if (!selected) return true;
  }
  if (!decodeSignal(slot.signal, frame.data.data(), frame.len, value, &why)) {
    stats_.last_error = "CAN id " + std::to_string(frame.id) + ": " + why;
    return false;
  }
  if (!std::isfinite(*value)) {
    stats_.last_error = "CAN id " + std::to_string(frame.id) + ": signal " + slot.qualified_name +
                        " is not a finite number";
    return false;
  }
  *present = true;
  return true;
}

std::optional<VehicleSample> VehicleSignalDecoder::decode(const CanFrame& frame) {
  if (frame.error || frame.remote) return std::nullopt;
  CanId id{frame.id, frame.extended};
  bool relevant = false, speed_complete = false, yaw_updated = false, failed = false;
  for (auto& s : speed_) {
    if (!(s.id == id)) continue;
    relevant = true;
    bool present = false;
    double v = 0.0;
    if (!read(s, frame, &present, &v)) {
      failed = true;
      break;
    }
    if (!present) continue;
    s.value = v;
    s.t_ns = frame.t_ns;
    s.fresh = true;
  }
  if (!failed && have_yaw_signal_ && yaw_.id == id) {
    relevant = true;
    bool present = false;
    double v = 0.0;
    if (!read(yaw_, frame, &present, &v)) {
      failed = true;
    } else if (present) {
      yaw_rate_rad_s_ = v * yaw_to_rad_s_;
      yaw_t_ns_ = frame.t_ns;
      have_yaw_ = true;
      yaw_updated = true;
    }
  }
  if (!relevant) return std::nullopt;
  ++stats_.frames;
  if (failed) {
    ++stats_.decode_errors;
    ++stats_.decode_errors_by_id[frame.id];
    return std::nullopt;
  }
  speed_complete = std::all_of(speed_.begin(), speed_.end(),
                               [&](const Slot& s) { return s.fresh && fresh(s.t_ns, frame.t_ns); });
  bool any_fresh = std::any_of(speed_.begin(), speed_.end(), [](const Slot& s) { return s.fresh; });
  if (speed_complete && any_fresh) {
    double sum = 0.0;
    for (auto& s : speed_) {
      sum += s.value;
      s.fresh = false;
    }
    speed_m_s_ = sum / static_cast<double>(speed_.size()) * speed_to_m_s_;
    speed_t_ns_ = frame.t_ns;
    have_speed_ = true;
  }
  if (!speed_complete && !yaw_updated) return std::nullopt;
  ++stats_.samples;
  return sampleAt(frame.t_ns);
}

bool VehicleSignalDecoder::fresh(int64_t t_ns, int64_t now_ns) const {
  return now_ns - t_ns <= stale_ns_ && now_ns >= t_ns - stale_ns_;
}

bool VehicleSignalDecoder::speedStale(int64_t now_ns) const {
  return !have_speed_ || !fresh(speed_t_ns_, now_ns);
}

bool VehicleSignalDecoder::yawRateStale(int64_t now_ns) const {
  return !have_yaw_ || !fresh(yaw_t_ns_, now_ns);
}

VehicleSample VehicleSignalDecoder::sampleAt(int64_t t_ns) const {
  VehicleSample s;
  s.t_ns = t_ns;
  if (!speedStale(t_ns)) {
    s.has_speed = true;
    s.speed_m_s = speed_m_s_;
  }
  if (!yawRateStale(t_ns)) {
    s.has_yaw_rate = true;
    s.yaw_rate_rad_s = yaw_rate_rad_s_;
  }
  return s;
}

}  // namespace vcalib

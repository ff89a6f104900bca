// The simulated vehicle's CAN bus: its DBC text, signal mapping and sample encoder.
#include "drivers/sim/sim_can.h"

#include <cmath>

#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"
#include "vcalib/drivers/log.h"

namespace vcalib::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTrackWidth_m = 1.6;  ///< distance between left and right wheels

// Ids: 0x0B4 and 0x0AA standard, 0x18FF0A10 extended (bit 31 set as DBC writes it).
// The yaw-rate sensor is mounted so that positive means clockwise (turning right), as on
// several real cars: the mapping flips the sign.
const char kDbcText[] = R"DBC(VERSION "vcalib-sim 1"

NS_ :
	CM_
	BA_DEF_
	BA_
	VAL_

BS_:

BU_: ESP ABS VCALIB

BO_ 180 VEHICLE_SPEED: 8 ESP
 SG_ SPEED_KPH : 7|16@0+ (0.01,0) [0|655.35] "km/h" VCALIB
 SG_ SPEED_VALID : 23|1@0+ (1,0) [0|1] "" VCALIB
 SG_ COUNTER : 51|4@0+ (1,0) [0|15] "" VCALIB

BO_ 170 WHEEL_SPEEDS: 8 ABS
 SG_ WHEEL_SPEED_FL : 7|16@0+ (0.01,-67.67) [-67.67|587.68] "km/h" VCALIB
 SG_ WHEEL_SPEED_FR : 23|16@0+ (0.01,-67.67) [-67.67|587.68] "km/h" VCALIB
 SG_ WHEEL_SPEED_RL : 39|16@0+ (0.01,-67.67) [-67.67|587.68] "km/h" VCALIB
 SG_ WHEEL_SPEED_RR : 55|16@0+ (0.01,-67.67) [-67.67|587.68] "km/h" VCALIB

BO_ 2566851088 YAW_RATE_SENSOR: 8 ESP
 SG_ YAW_RATE : 0|16@1- (0.01,0) [-327.68|327.67] "deg/s" VCALIB
 SG_ LAT_ACCEL : 16|16@1- (0.001,0) [-32.768|32.767] "m/s^2" VCALIB
 SG_ YAW_RATE_VALID : 32|1@1+ (1,0) [0|1] "" VCALIB

CM_ "Simulated vehicle of the vcalib test suite.";
CM_ SG_ 180 SPEED_KPH "Vehicle speed from the ESP, quantised to 0.01 km/h.";
CM_ SG_ 2566851088 YAW_RATE "Yaw rate, positive clockwise seen from above (turning right).";
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 10000;
BA_ "GenMsgCycleTime" BO_ 180 20;
BA_ "GenMsgCycleTime" BO_ 170 20;
BA_ "GenMsgCycleTime" BO_ 2566851088 10;
VAL_ 180 SPEED_VALID 0 "invalid" 1 "valid" ;
VAL_ 2566851088 YAW_RATE_VALID 0 "invalid" 1 "valid" ;
)DBC";

const char kMappingYaml[] =
    R"YAML(# Vehicle-signal mapping for the simulated vehicle (keys of the daemon's vehicle: section).
speed_signals: [WHEEL_SPEEDS.WHEEL_SPEED_FL, WHEEL_SPEEDS.WHEEL_SPEED_FR, WHEEL_SPEEDS.WHEEL_SPEED_RL, WHEEL_SPEEDS.WHEEL_SPEED_RR]
speed_unit: km/h
speed_scale: 1.0
yaw_rate_signal: YAW_RATE_SENSOR.YAW_RATE
yaw_rate_unit: deg/s
yaw_rate_sign: -1
yaw_rate_scale: 1.0
stale_timeout_ms: 200
)YAML";

const Dbc& simDbc() {
  static const Dbc dbc = [] {
    Dbc d;
    std::vector<DbcDiagnostic> diags;
    if (!parseDbc(kDbcText, "sim_vehicle.dbc", &d, &diags))
      for (const auto& diag : diags) VCALIB_LOG_ERROR("sim-can", "%s", diag.toString().c_str());
    return d;
  }();
  return dbc;
}

/// A frame of the message with all its signals set from values (by signal name).
CanFrame makeFrame(const DbcMessage& m, int64_t t_ns,
                   std::initializer_list<std::pair<const char*, double>> values) {
  CanFrame f;
  f.t_ns = t_ns;
  f.id = m.id;
  f.extended = m.extended;
  f.len = static_cast<uint8_t>(m.dlc);
  for (const auto& [name, value] : values) {
    const DbcSignal* s = m.signal(name);
    if (s) encodeSignal(*s, value, f.data.data(), f.len, nullptr);
  }
  return f;
}

}  // namespace

const std::string& simVehicleDbcText() {
  static const std::string text = kDbcText;
  return text;
}

const std::string& simVehicleSignalMappingYaml() {
  static const std::string text = kMappingYaml;
  return text;
}

std::vector<CanFrame> encodeVehicleSamples(const std::vector<VehicleSample>& samples) {
  const Dbc& dbc = simDbc();
  const DbcMessage* speed = dbc.messageByName("VEHICLE_SPEED");
  const DbcMessage* wheels = dbc.messageByName("WHEEL_SPEEDS");
  const DbcMessage* yaw = dbc.messageByName("YAW_RATE_SENSOR");
  std::vector<CanFrame> frames;
  if (!speed || !wheels || !yaw) return frames;
  frames.reserve(samples.size() * 3);
  unsigned counter = 0;
  for (const auto& s : samples) {
    if (s.has_speed) {
      double kph = s.speed_m_s * 3.6;
      frames.push_back(makeFrame(*speed, s.t_ns,
                                 {{"SPEED_KPH", std::fabs(kph)},
                                  {"SPEED_VALID", 1.0},
                                  {"COUNTER", static_cast<double>(counter++ % 16)}}));
      // In a turn the outer wheels run faster; the four-wheel mean stays the vehicle speed.
      double dv_kph = (s.has_yaw_rate ? s.yaw_rate_rad_s : 0.0) * kTrackWidth_m / 2.0 * 3.6;
      frames.push_back(makeFrame(*wheels, s.t_ns,
                                 {{"WHEEL_SPEED_FL", kph - dv_kph},
                                  {"WHEEL_SPEED_FR", kph + dv_kph},
                                  {"WHEEL_SPEED_RL", kph - dv_kph},
                                  {"WHEEL_SPEED_RR", kph + dv_kph}}));
    }
    if (s.has_yaw_rate) {
      double deg_s_clockwise = -s.yaw_rate_rad_s * 180.0 / kPi;
      frames.push_back(
          makeFrame(*yaw, s.t_ns, {{"YAW_RATE", deg_s_clockwise}, {"YAW_RATE_VALID", 1.0}}));
    }
  }
  return frames;
}

}  // namespace vcalib::sim

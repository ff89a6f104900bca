// Pipeline: the single-threaded core of vcalibd and replay (pairing, gating, estimator, drift).
#include "vcalib/core/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "vcalib/estimator/mounting.h"

namespace vcalib {

bool PipelineOptions::isValid(std::string* why) const {
  if (camera.empty()) {
    if (why) *why = "pipeline: camera name is empty";
    return false;
  }
  if (vehicle_time_offset_ns < -kMaxVehicleTimeOffsetNs ||
      vehicle_time_offset_ns > kMaxVehicleTimeOffsetNs) {
    if (why) *why = "vehicle.time_offset_ms: must be in [-1000, 1000]";
    return false;
  }
  if (!(apply_time_offset_max_std_ms > 0.0 && std::isfinite(apply_time_offset_max_std_ms))) {
    if (why) *why = "pipeline: apply_time_offset_max_std_ms must be positive";
    return false;
  }
  return gating.isValid(why) && vehicle_buffer.isValid(why) && drift.isValid(why) &&
         time_offset.isValid(why);
}

Pipeline::Pipeline(std::unique_ptr<PairCalibrator> calibrator, const PipelineOptions& options)
    : calibrator_(std::move(calibrator)),
      options_(options),
      vehicle_(options.vehicle_buffer),
      drift_(options.drift, options.drift_reference),
      time_offset_(options.time_offset),
      applied_offset_ns_(options.vehicle_time_offset_ns) {}

void Pipeline::addVehicleSample(const VehicleSample& sample) {
  vehicle_.push(sample);
  advanceClock(frameClockNs(sample.t_ns));
  // The estimator sees the CAN stamps as they are: it estimates the whole offset.
  if (sample.has_yaw_rate) time_offset_.addCanSample({sample.t_ns, sample.yaw_rate_rad_s});
}

void Pipeline::addFrame(const Frame& frame) {
  ++counters_.frames;
  pending_.push_back(frame);
  advanceClock(frame.t_ns);
}

void Pipeline::advanceClock(int64_t now_ns) {
  now_ns_ = std::max(now_ns_, now_ns);
}

bool Pipeline::frontReady() const {
  const Frame& f = pending_.front();
  if (!prev_ || !options_.gating.require_vehicle || ended_ || pending_.size() > kMaxPendingFrames ||
      vehicle_.covers(f.t_ns + applied_offset_ns_))
    return true;
  // now_ns_ >= f.t_ns (addFrame advanced the clock): the unsigned difference is exact.
  return static_cast<uint64_t>(now_ns_) - static_cast<uint64_t>(f.t_ns) >=
         static_cast<uint64_t>(options_.gating.max_vehicle_wait_ns);
}

const FrameResult* Pipeline::nextResult() {
  if (pending_.empty() || !frontReady()) return nullptr;
  judge(pending_.front());
  pending_.pop_front();
  return &result_;
}

void Pipeline::judge(const Frame& frame) {
  result_ = FrameResult{};
  result_.frame = frame;
  if (!prev_) {
    prev_ = frame;
    return;
  }
  result_.paired = true;
  ++counters_.frame_pairs;
  const Frame& prev = *prev_;
  if (frame.t_ns > prev.t_ns)
    result_.motion =
        vehicle_.motion(prev.t_ns + applied_offset_ns_, frame.t_ns + applied_offset_ns_);
  result_.gate = gatePair(prev, frame, result_.motion, options_.gating);
  if (result_.gate != GateReason::kPass) ++counters_.gate[static_cast<int>(result_.gate)];
  // A curve too sharp for the calibration (the body rolls) still shows the lever arm and the
  // yaw rate: gatePair checks the lateral acceleration last, so every other gate passed.
  result_.observed =
      result_.gate == GateReason::kLateralAccelTooHigh && calibrator_->observesCurves();
  if (result_.gate != GateReason::kPass && !result_.observed) {
    prev_ = frame;
    return;
  }
  const CalibrationStatus before = calibrator_->calibration().status;
  const PairMotion motion = toPairMotion(result_.motion);
  const auto t0 = std::chrono::steady_clock::now();
  const Calibration& c = result_.observed
                             ? calibrator_->observeCurve(prev, frame, motion, &result_.diag)
                             : calibrator_->feed(prev, frame, motion, &result_.diag);
  result_.process_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  result_.fed = !result_.observed;
  ++(result_.fed ? counters_.frame_pairs_used : counters_.curve_pairs_observed);
  counters_.process_ms_sum += result_.process_ms;
  for (int i = 0; i < 4; ++i) counters_.stage_ms_sum[i] += result_.diag.stage_ms[i];
  result_.status_changed = c.status != before;
  if (result_.fed) result_.drift_level_changed = drift_.update(c);
  if (c.pair_rotation.valid) {
    time_offset_.addVisualSample(
        {c.pair_rotation.t0_ns, c.pair_rotation.t1_ns, c.pair_rotation.rate_v_rad_s.z()});
    const TimeOffsetEstimate& o = time_offset_.estimate();
    if (options_.apply_estimated_time_offset && o.status != ObservedStatus::kUnknown &&
        o.std_ms <= options_.apply_time_offset_max_std_ms)
      applied_offset_ns_ = std::clamp<int64_t>(std::llround(o.offset_ms * 1e6),
                                               -kMaxVehicleTimeOffsetNs, kMaxVehicleTimeOffsetNs);
  }
  prev_ = frame;
}

std::map<std::string, int64_t> Pipeline::gateRejections() const {
  std::map<std::string, int64_t> out;
  for (int i = 1; i < kGateReasonCount; ++i) {
    if (counters_.gate[i] > 0) out[toString(static_cast<GateReason>(i))] += counters_.gate[i];
  }
  return out;
}

ExtrinsicsExtras Pipeline::extras() const {
  ExtrinsicsExtras e;
  e.camera = options_.camera;
  e.frames = counters_.frames;
  e.frame_pairs_used = counters_.frame_pairs_used;
  e.drift_deg = drift_.driftDeg().value_or(0.0);
  e.drift_level = drift_.level();
  e.rejections = gateRejections();
  e.time_offset = time_offset_.estimate();
  e.time_offset_configured_ms = 1e-6 * static_cast<double>(options_.vehicle_time_offset_ns);
  e.time_offset_applied_ms = 1e-6 * static_cast<double>(applied_offset_ns_);
  e.filter = options_.filter;
  return e;
}

PersistedState Pipeline::persistedState() const {
  PersistedState s;
  s.camera = options_.camera;
  s.method = options_.method;
  s.nominal = options_.nominal;
  s.calibrator = calibrator_->state();
  s.reference_R_VtoC = drift_.reference();
  s.frames = restored_frames_ + counters_.frames;
  s.frame_pairs_used = restored_pairs_used_ + counters_.frame_pairs_used;
  s.rejections = restored_rejections_;
  for (const auto& [reason, n] : gateRejections()) s.rejections[reason] += n;
  s.saved_unix_s = static_cast<int64_t>(std::time(nullptr));
  return s;
}

bool Pipeline::restore(const PersistedState& s, std::string* why) {
  auto fail = [why](const std::string& msg) {
    if (why) *why = msg;
    return false;
  };
  if (s.camera != options_.camera)
    return fail("state of camera \"" + s.camera + "\", not \"" + options_.camera + "\"");
  if (s.method != options_.method)
    return fail("state of method \"" + s.method + "\", configured \"" + options_.method + "\"");
  const double nominal_change_deg = rotationAngleDeg(rotationFromMounting(s.nominal.angles),
                                                     rotationFromMounting(options_.nominal.angles));
  if (nominal_change_deg > 1e-6 || std::abs(s.nominal.height_m - options_.nominal.height_m) > 1e-9)
    return fail("the nominal mounting in the configuration changed since the state was saved");
  std::string reason;
  if (!calibrator_->restore(s.calibrator, &reason)) return fail("estimator: " + reason);
  // A configured reference wins over the persisted first-converged one.
  if (!options_.drift_reference && s.reference_R_VtoC) drift_.setReference(*s.reference_R_VtoC);
  // The drift level of the restored estimate, before any new frame: a restart must not publish
  // "ok" (nor drop the alarm line) while the restored estimate is in alarm.
  drift_.update(calibrator_->calibration());
  restored_rejections_ = s.rejections;
  restored_frames_ = s.frames;
  restored_pairs_used_ = s.frame_pairs_used;
  return true;
}

}  // namespace vcalib

// Pipeline: the single-threaded core of vcalibd and replay (pairing, gating, estimator, drift).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "daemon/drift_monitor.h"
#include "daemon/gating.h"
#include "daemon/state_store.h"
#include "daemon/vehicle_buffer.h"
#include "drivers/output/lcm_messages.h"
#include "estimator/calibrator.h"
#include "estimator/diagnostics.h"
#include "estimator/time_offset.h"

namespace vcalib {

/// Everything the pipeline needs besides the calibrator.
struct PipelineOptions {
  std::string camera;  ///< camera name (messages, state file)
  std::string method = "vcalib";
  Mounting nominal;  ///< nominal mounting (stored in the state file and checked on restore)
  GateOptions gating;
  VehicleBufferOptions vehicle_buffer;
  DriftOptions drift;
  std::optional<Eigen::Matrix3d> drift_reference;  ///< empty: the first calibrated estimate
  /// The camera-to-CAN time offset estimator (fed every vehicle sample and every fed pair's
  /// visual yaw rate).
  TimeOffsetOptions time_offset;
  double time_offset_configured_ms = 0.0;  ///< the configured fixed offset, reported as is

  bool isValid(std::string* why) const;
};

/// What happened to the newest frame.
struct FrameResult {
  bool paired = false;  ///< a previous frame existed
  GateReason gate = GateReason::kPass;
  bool fed = false;  ///< the pair passed gating and was fed to the estimator
  bool status_changed = false;
  bool drift_level_changed = false;
  IntervalMotion motion;    ///< vehicle motion over the pair's interval
  double process_ms = 0.0;  ///< wall time in the estimator, ms (0 when not fed)
  PairDiagnostics diag;     ///< estimator diagnostics of the pair (when fed)
};

/// Running totals of the pipeline.
struct PipelineCounters {
  int64_t frames = 0;                            ///< frames given to addFrame
  int64_t frame_pairs = 0;                       ///< consecutive-in-time frame pairs formed
  int64_t frame_pairs_used = 0;                  ///< pairs fed to the estimator
  std::array<int64_t, kGateReasonCount> gate{};  ///< rejections by GateReason
  std::array<double, 4> stage_ms_sum{};          ///< estimator stage times summed over fed pairs
  double process_ms_sum = 0.0;                   ///< estimator wall time over fed pairs
};

/// Feed it vehicle samples and frames in time order; it pairs, gates and estimates.
class Pipeline {
 public:
  /// `calibrator` must not be null.
  Pipeline(std::unique_ptr<PairCalibrator> calibrator, const PipelineOptions& options);

  /// Adds a vehicle sample (samples older than a later frame's interval may be late: they are
  /// interpolated if they arrive before that frame).
  void addVehicleSample(const VehicleSample& sample);
  /// Pairs the frame with the previous one, gates the pair and feeds the estimator.
  const FrameResult& addFrame(const Frame& frame);

  const Calibration& calibration() const { return calibrator_->calibration(); }
  const DriftMonitor& drift() const { return drift_; }
  const PipelineCounters& counters() const { return counters_; }
  const VehicleBuffer& vehicleBuffer() const { return vehicle_; }
  /// The camera-to-CAN time offset estimate (t_can = t_frame + offset).
  const TimeOffsetEstimate& timeOffset() const { return time_offset_.estimate(); }
  /// Gate rejection counters of this run by name (only reasons that occurred).
  std::map<std::string, int64_t> gateRejections() const;
  /// Extras for vcalib.extrinsics_t (counts of this run).
  ExtrinsicsExtras extras() const;

  /// The state to persist (counts: totals over all runs).
  PersistedState persistedState() const;
  /// Restores a persisted state; false with *why when it belongs to another camera, method or
  /// nominal mounting, or the estimator refuses it (then nothing is changed).
  bool restore(const PersistedState& state, std::string* why);

 private:
  std::unique_ptr<PairCalibrator> calibrator_;
  PipelineOptions options_;
  VehicleBuffer vehicle_;
  DriftMonitor drift_;
  TimeOffsetEstimator time_offset_;
  PipelineCounters counters_;
  std::map<std::string, int64_t> restored_rejections_;  ///< totals of earlier runs
  int64_t restored_frames_ = 0, restored_pairs_used_ = 0;
  std::optional<Frame> prev_;
  FrameResult result_;
};

}  // namespace vcalib

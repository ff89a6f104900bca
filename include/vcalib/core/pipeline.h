// Pipeline: the single-threaded core of vcalibd and replay (pairing, gating, estimator, drift).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "vcalib/core/drift_monitor.h"
#include "vcalib/core/extrinsics_extras.h"
#include "vcalib/core/gating.h"
#include "vcalib/core/state_store.h"
#include "vcalib/core/vehicle_buffer.h"
#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/diagnostics.h"
#include "vcalib/estimator/time_offset.h"

namespace vcalib {

/// Largest accepted |vehicle.time_offset_ms|, as ns.
inline constexpr int64_t kMaxVehicleTimeOffsetNs = 1'000'000'000;

/// Everything the pipeline needs besides the calibrator.
struct PipelineOptions {
  std::string camera;  ///< camera name (messages, state file)
  std::string method = "vcalib";
  std::string filter = "paper003";  ///< the calibrator's recursive filter (estimator.filter)
  Mounting nominal;  ///< nominal mounting (stored in the state file and checked on restore)
  GateOptions gating;
  VehicleBufferOptions vehicle_buffer;
  DriftOptions drift;
  std::optional<Eigen::Matrix3d> drift_reference;  ///< empty: the first calibrated estimate
  /// Camera-to-vehicle-data time offset (vehicle.time_offset_ms): t_can = t_frame + offset for
  /// the same instant, so a sample stamped t_can enters the frame clock at t_can - offset.
  int64_t vehicle_time_offset_ns = 0;
  /// The camera-to-CAN time offset estimator (fed every vehicle sample and every fed pair's
  /// visual yaw rate).
  TimeOffsetOptions time_offset;
  /// vehicle.apply_estimated_time_offset: once the estimate is not unknown and its std is at most
  /// apply_time_offset_max_std_ms, the vehicle data is read with it instead of
  /// vehicle_time_offset_ns (which stays the start value).
  bool apply_estimated_time_offset = false;
  double apply_time_offset_max_std_ms = 10.0;

  bool isValid(std::string* why) const;
};

/// What happened to one frame and its pair with the frame before it.
struct FrameResult {
  Frame frame;          ///< the frame (the newer one of the pair)
  bool paired = false;  ///< a previous frame existed
  GateReason gate = GateReason::kPass;
  bool fed = false;  ///< the pair passed gating and was fed to the estimator
  /// The pair failed only the lateral-acceleration gate and was measured for the curve
  /// observers alone (lever arm, time offset; PairCalibrator::observeCurve), not for the
  /// calibration.
  bool observed = false;
  bool status_changed = false;
  bool drift_level_changed = false;
  IntervalMotion motion;    ///< vehicle motion over the pair's interval
  double process_ms = 0.0;  ///< wall time in the estimator, ms (0 when neither fed nor observed)
  PairDiagnostics diag;     ///< estimator diagnostics of the pair (when fed or observed)
};

/// Running totals of the pipeline.
struct PipelineCounters {
  int64_t frames = 0;                ///< frames given to addFrame
  int64_t frame_pairs = 0;           ///< frame pairs judged (passed or rejected)
  int64_t frame_pairs_used = 0;      ///< pairs fed to the estimator
  int64_t curve_pairs_observed = 0;  ///< pairs measured for the curve observers only (observed)
  std::array<int64_t, kGateReasonCount> gate{};  ///< rejections by GateReason
  /// Estimator stage times and wall time, ms, summed over the measured pairs (fed and observed).
  std::array<double, 4> stage_ms_sum{};
  double process_ms_sum = 0.0;
  /// The pairs the sums run over.
  int64_t measuredPairs() const { return frame_pairs_used + curve_pairs_observed; }
};

/// Feed it vehicle samples and frames in time order; it pairs, gates and estimates.
///
/// A frame waits (bounded) for the vehicle data that covers it: its pair is judged once both
/// speed and yaw rate have a sample at or after the frame's time, or once the run's clock has
/// passed the frame's time by gating.max_vehicle_wait_ns (then it is judged with the data it
/// has, as stale if that does not cover it), or at endOfStream(). The run's clock is the newest
/// time the pipeline has seen: of a frame, a vehicle sample (after the time offset) or
/// advanceClock(). Every frame gets exactly one result from nextResult(), in the order given.
class Pipeline {
 public:
  /// Frames waiting beyond this many are judged at once (bounds memory on bad timestamps).
  static constexpr size_t kMaxPendingFrames = 64;

  /// `calibrator` must not be null.
  Pipeline(std::unique_ptr<PairCalibrator> calibrator, const PipelineOptions& options);

  /// Adds a vehicle sample (kept on its own clock, read through the applied offset).
  void addVehicleSample(const VehicleSample& sample);
  /// A vehicle timestamp on the frame clock: t_can - the applied offset (timeOffsetAppliedNs).
  int64_t frameClockNs(int64_t vehicle_t_ns) const { return vehicle_t_ns - applied_offset_ns_; }
  /// The offset the vehicle data is read with: vehicle_time_offset_ns, or the estimate once
  /// apply_estimated_time_offset lets it in.
  int64_t timeOffsetAppliedNs() const { return applied_offset_ns_; }
  /// Adds a frame; its result comes from nextResult().
  void addFrame(const Frame& frame);
  /// Advances the run's clock (frame clock, ns) without an event (live: the monotonic clock).
  void advanceClock(int64_t now_ns);
  /// Ends the stream: no frame waits any more (the pending ones are judged by nextResult()).
  void endOfStream() { ended_ = true; }
  /// Judges the oldest waiting frame if its wait is over: pairs it with the previous frame,
  /// gates the pair and feeds the estimator. Null when no frame is ready. The pointer is valid
  /// until the next call; calibration() and counters() are those right after this pair.
  const FrameResult* nextResult();
  /// Frames given to addFrame whose result nextResult() has not returned yet.
  size_t pendingFrames() const { return pending_.size(); }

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
  bool frontReady() const;
  void judge(const Frame& frame);

  std::unique_ptr<PairCalibrator> calibrator_;
  PipelineOptions options_;
  VehicleBuffer vehicle_;
  DriftMonitor drift_;
  TimeOffsetEstimator time_offset_;
  int64_t applied_offset_ns_;
  PipelineCounters counters_;
  std::map<std::string, int64_t> restored_rejections_;  ///< totals of earlier runs
  int64_t restored_frames_ = 0, restored_pairs_used_ = 0;
  std::optional<Frame> prev_;   ///< the newest judged frame
  std::deque<Frame> pending_;   ///< frames waiting for their vehicle data, oldest first
  int64_t now_ns_ = INT64_MIN;  ///< the run's clock
  bool ended_ = false;
  FrameResult result_;
};

}  // namespace vcalib

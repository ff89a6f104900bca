// The result JSON of vcalib replay (docs/architecture.md contract) and the timeline entry builder.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/timeline.h"
#include "vcalib/core/pipeline.h"

namespace vcalib {

/// Throughput and timing of one run.
struct RunTiming {
  double wall_s = 0.0;  ///< wall time of the run, s
  double frames_per_s = 0.0;
};

/// How the run ended and what it lost on the way.
struct RunOutcome {
  bool complete = true;        ///< false: the run stopped before the end of the recording
  std::string stopped_reason;  ///< why it stopped (e.g. "frame 50: ..."); "" when complete
  int64_t frames_dropped = 0;  ///< frames missing from the recording or that could not be read
};

/// A timeline entry of the calibration at t_s.
TimelineEntry timelineEntry(const Calibration& calibration, double t_s);

/// The result JSON: status, R_e, mount_ypr_deg, height_m, t_c, frames, frame_pairs_used,
/// measurements, spread_deg, filter, std_deg, height_std_m, covariance, timeline, rejections (gates
/// and estimator), drift, lever arm, time offset (t_can = t_frame + offset), timing, and the
/// outcome: complete, stopped_reason (null when complete), frames_dropped (docs/architecture.md
/// "Result JSON").
nlohmann::json resultJson(const Pipeline& pipeline, const std::vector<TimelineEntry>& timeline,
                          const RunTiming& timing, const RunOutcome& outcome = {});

}  // namespace vcalib

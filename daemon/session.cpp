// Session setup shared by vcalibd and replay: camera model, calibrator and Pipeline from config.
#include "daemon/session.h"

#include "vcalib/drivers/log.h"
#include "vcalib/drivers/recorded/intrinsics.h"
#include "vcalib/estimator/road_roi.h"

namespace vcalib {

namespace {
constexpr char kLog[] = "session";

// Logs the road ROI the nominal mounting gives (the estimator re-derives it under its estimate).
void logRoadRoi(const DaemonConfig& config, const CameraModel& camera) {
  const RectifyOptions& o = config.estimator.measurer.rectify;
  std::string why;
  const auto roi = deriveRoadRoi(camera, rotationFromMounting(config.nominal.angles),
                                 config.nominal.height_m, o.roi_rule, o.givenRoi(), &why);
  if (!roi) {
    VCALIB_LOG_WARN(kLog,
                    "the nominal mounting sees no road within estimator.road_roi_*: pairs will be "
                    "rejected as no_road_in_view");
    return;
  }
  const int given = o.roi_min_range_m.has_value() + o.roi_max_range_m.has_value() +
                    o.roi_max_lateral_m.has_value();
  VCALIB_LOG_INFO(kLog, "road ROI %.2f-%.2f m, |y| <= %.2f m (%s)", roi->min_range_m,
                  roi->max_range_m, roi->max_lateral_m,
                  given == 3   ? "configured"
                  : given == 0 ? "derived from the intrinsics and the nominal mounting"
                               : "partly configured, the rest derived");
}
}  // namespace

bool loadCameraModel(const DaemonConfig& config, const CameraModel* simulated, CameraModel* camera,
                     std::string* why) {
  if (config.intrinsics_path.empty()) {
    if (!simulated) {
      if (why) *why = "intrinsics: required unless camera.source is sim: (an intrinsics file)";
      return false;
    }
    *camera = *simulated;
    return true;
  }
  std::string reason;
  if (!recorded::loadIntrinsics(config.intrinsics_path, camera, &reason)) {
    if (why) *why = "intrinsics: " + reason;
    return false;
  }
  return true;
}

std::unique_ptr<Pipeline> makePipeline(const DaemonConfig& config, const CameraModel& camera,
                                       std::string* why) {
  std::string reason;
  if (!config.estimator.isValid(&reason)) {
    if (why) *why = "estimator: " + reason;
    return nullptr;
  }
  if (config.method == "vcalib") logRoadRoi(config, camera);
  std::unique_ptr<PairCalibrator> calibrator =
      config.method == "opencv-baseline"
          ? makeOpenCvBaseline(camera, config.nominal, config.estimator)
          : makeCalibrator(camera, config.nominal, config.estimator);
  if (!calibrator) {
    if (why) *why = "estimator: refuses the camera model, nominal mounting or options";
    return nullptr;
  }
  PipelineOptions o;
  o.camera = config.camera.name;
  o.method = config.method;
  o.filter = toString(config.estimator.filter);
  o.nominal = config.nominal;
  o.gating = config.gating;
  o.vehicle_time_offset_ns = config.vehicle.time_offset_ns;
  o.apply_estimated_time_offset = config.vehicle.apply_estimated_time_offset;
  o.apply_time_offset_max_std_ms = config.vehicle.apply_time_offset_max_std_ms;
  // The yaw-rate series the offset is measured on is usable where the gates call it fresh.
  o.time_offset.max_can_gap_ns = config.gating.max_vehicle_gap_ns;
  o.drift = config.drift;
  o.drift_reference = config.drift_reference;
  if (!o.isValid(&reason)) {
    if (why) *why = reason;
    return nullptr;
  }
  return std::make_unique<Pipeline>(std::move(calibrator), o);
}

}  // namespace vcalib

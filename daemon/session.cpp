// Session setup shared by vcalibd and replay: camera model, calibrator and Pipeline from config.
#include "daemon/session.h"

#include "daemon/sim_drive.h"
#include "drivers/recorded/intrinsics.h"

namespace vcalib {

bool loadCameraModel(const DaemonConfig& config, CameraModel* camera, std::string* why) {
  if (config.intrinsics_path.empty()) {
    if (config.camera.source != CameraConfig::Source::kSim) {
      if (why) *why = "intrinsics: required for a v4l2: camera";
      return false;
    }
    *camera = scenarioFor(config.camera).camera;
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
  o.nominal = config.nominal;
  o.gating = config.gating;
  o.vehicle_time_offset_ns = config.vehicle.time_offset_ns;
  o.drift = config.drift;
  o.drift_reference = config.drift_reference;
  if (!o.isValid(&reason)) {
    if (why) *why = reason;
    return nullptr;
  }
  return std::make_unique<Pipeline>(std::move(calibrator), o);
}

}  // namespace vcalib

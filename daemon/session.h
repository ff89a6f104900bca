// Session setup shared by vcalibd and replay: camera model, calibrator and Pipeline from config.
#pragma once

#include <memory>
#include <string>

#include "daemon/config.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/estimator/camera_model.h"

namespace vcalib {

/// Intrinsics: the configured file, or else `simulated` (the simulated drive's camera, null when
/// there is none). False with *why naming the file or key.
bool loadCameraModel(const DaemonConfig& config, const CameraModel* simulated, CameraModel* camera,
                     std::string* why);

/// The estimator (config.method) and the Pipeline around it. Null with *why when the estimator
/// refuses the camera, nominal mounting or options.
std::unique_ptr<Pipeline> makePipeline(const DaemonConfig& config, const CameraModel& camera,
                                       std::string* why);

}  // namespace vcalib

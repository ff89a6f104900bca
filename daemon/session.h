// Session setup shared by vcalibd and replay: camera model, calibrator and Pipeline from config.
#pragma once

#include <memory>
#include <string>

#include "daemon/config.h"
#include "daemon/pipeline.h"
#include "estimator/camera_model.h"

namespace vcalib {

/// Intrinsics: the configured file, or the simulator scenario's camera for a sim: camera without
/// one. False with *why naming the file or key.
bool loadCameraModel(const DaemonConfig& config, CameraModel* camera, std::string* why);

/// The estimator (config.method) and the Pipeline around it. Null with *why when the estimator
/// refuses the camera, nominal mounting or options.
std::unique_ptr<Pipeline> makePipeline(const DaemonConfig& config, const CameraModel& camera,
                                       std::string* why);

}  // namespace vcalib

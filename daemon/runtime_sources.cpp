// RuntimeSources: opens vcalibd's V4L2 camera (or takes a simulated one), its CAN bus and decoder.
#include "daemon/runtime_sources.h"

#include <cerrno>
#include <string>
#include <utility>
#include <vector>

#include "vcalib/drivers/camera/v4l2_camera.h"
#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {
constexpr char kLog[] = "vcalibd";
}

int RuntimeSources::open(const DaemonConfig& config, std::unique_ptr<SimulatedCamera> simulated) {
  if (simulated) {
    simulated->open();
    sim_ = simulated.get();
    camera_ = std::move(simulated);
  } else if (const int rc = openCamera(config)) {
    return rc;
  }
  if (config.vehicle.source == VehicleConfig::Source::kCan) return openCan(config.vehicle);
  return 0;
}

int RuntimeSources::openCamera(const DaemonConfig& config) {
  V4L2CameraOptions o;
  o.device = config.camera.device;
  o.width = config.camera.width;
  o.height = config.camera.height;
  o.fps = config.camera.fps;
  o.formats = {config.camera.format};
  auto cam = std::make_unique<V4L2Camera>(o);
  const int rc = cam->open();
  if (rc != 0 && cam->state() != SourceState::kDisconnected) {
    VCALIB_LOG_ERROR(kLog, "camera %s: %s", o.device.c_str(), cam->lastError().c_str());
    return rc == -EINVAL ? kExitConfig : 74;
  }
  camera_ = std::move(cam);
  return 0;
}

int RuntimeSources::openCan(const VehicleConfig& vehicle) {
  std::vector<DbcDiagnostic> diags;
  if (!loadDbcFile(vehicle.dbc_path, &dbc_, &diags)) {
    VCALIB_LOG_ERROR(kLog, "vehicle.dbc: %s",
                     diags.empty() ? vehicle.dbc_path.c_str() : diags.front().toString().c_str());
    return kExitConfig;
  }
  std::string why;
  if (!decoder_.configure(dbc_, vehicle.signals, &why)) {
    VCALIB_LOG_ERROR(kLog, "vehicle: %s", why.c_str());
    return kExitConfig;
  }
  SocketCanOptions o;
  o.filter_ids = decoder_.kernelFilterIds();
  can_ = std::make_unique<SocketCanBus>(vehicle.interface, o);
  if (can_->open() != 0)  // keeps reopening in read(); not fatal
    VCALIB_LOG_WARN(kLog, "CAN %s: %s (retrying)", vehicle.interface.c_str(),
                    can_->lastError().c_str());
  return 0;
}

void RuntimeSources::closeCamera() {
  if (camera_) camera_->close();
}

}  // namespace vcalib

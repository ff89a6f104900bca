// StatePersistence: restores vcalibd's state file into the Pipeline and saves the newest state.
#include "daemon/persistence.h"

#include <cstdlib>
#include <string>

#include "vcalib/drivers/log.h"

namespace vcalib {
namespace {
constexpr char kLog[] = "vcalibd";
}

void StatePersistence::open(const DaemonConfig& config, Pipeline* pipeline) {
  const std::string state_dir =
      effectiveStateDirectory(config.state, std::getenv("STATE_DIRECTORY"));
  if (config.state.directory.empty() && !state_dir.empty())
    VCALIB_LOG_NOTICE(kLog, "state.directory not configured: using $STATE_DIRECTORY %s",
                      state_dir.c_str());
  if (state_dir.empty()) return;
  store_ = std::make_unique<StateStore>(state_dir, config.camera.name);
  PersistedState s;
  std::string why;
  switch (store_->load(&s, &why)) {
    case StateStore::LoadResult::kMissing:
      VCALIB_LOG_NOTICE(kLog, "no state file %s: starting from the nominal mounting",
                        store_->path().c_str());
      break;
    case StateStore::LoadResult::kSetAside:
      VCALIB_LOG_WARN(kLog, "state file set aside: %s; starting from the nominal mounting",
                      why.c_str());
      break;
    case StateStore::LoadResult::kLoaded:
      if (pipeline->restore(s, &why)) {
        VCALIB_LOG_NOTICE(kLog, "restored %s: status %s, %lld measurements", store_->path().c_str(),
                          toString(s.calibrator.status),
                          static_cast<long long>(s.calibrator.measurements));
      } else {
        const std::string aside = store_->setAside();
        VCALIB_LOG_WARN(kLog,
                        "state file %s is incompatible (%s), renamed to %s; starting from the "
                        "nominal mounting",
                        store_->path().c_str(), why.c_str(), aside.c_str());
      }
      break;
  }
}

void StatePersistence::save(const PipelineSnapshot& snapshot) {
  if (!store_ || !snapshot.state) return;
  std::string why;
  if (store_->save(*snapshot.state, &why) != 0)
    VCALIB_LOG_WARN(kLog, "state not saved: %s", why.c_str());
}

}  // namespace vcalib

// StatePersistence: vcalibd's state file, restored into the Pipeline at start and saved while it
// runs.
#pragma once

#include <memory>

#include "daemon/config.h"
#include "daemon/runtime_queues.h"
#include "vcalib/core/pipeline.h"
#include "vcalib/core/state_store.h"

namespace vcalib {

/// The state file of the configured camera in the state directory (state.directory, else
/// $STATE_DIRECTORY). Without a state directory, persistence is off.
class StatePersistence {
 public:
  /// Finds the state directory and restores its state file into `pipeline`. A missing, corrupt
  /// or incompatible file is logged (a bad one renamed aside), never fatal: the pipeline then
  /// starts from the nominal mounting.
  void open(const DaemonConfig& config, Pipeline* pipeline);
  bool enabled() const { return store_ != nullptr; }
  /// Writes the snapshot's state atomically (a failure is logged). Nothing when off or when the
  /// snapshot has no state.
  void save(const PipelineSnapshot& snapshot);

 private:
  std::unique_ptr<StateStore> store_;
};

}  // namespace vcalib

// StateStore: the persisted calibration state (JSON), written atomically, restored at start.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "vcalib/estimator/calibrator.h"
#include "vcalib/estimator/mounting.h"

namespace vcalib {

inline constexpr int kStateFileVersion = 1;

/// Everything a restart needs to resume calibrated immediately.
struct PersistedState {
  int version = kStateFileVersion;
  std::string camera;  ///< camera name of the configuration that wrote it
  std::string method;  ///< "vcalib" or "opencv-baseline"
  Mounting nominal;    ///< nominal mounting of that configuration (restore checks it)
  CalibratorState calibrator;
  std::optional<Eigen::Matrix3d> reference_R_VtoC;  ///< drift reference, when known
  int64_t frames = 0;                               ///< frames received, all runs
  int64_t frame_pairs_used = 0;                     ///< frame pairs fed to the estimator, all runs
  std::map<std::string, int64_t> rejections;        ///< gate rejection counters, all runs
  int64_t saved_unix_s = 0;                         ///< wall-clock time of the write
};

/// JSON text of a state (pretty-printed, stable key order).
std::string encodeState(const PersistedState& state);
/// Parses a state; false with *why naming the key on anything missing, mistyped or non-finite.
bool decodeState(const std::string& text, PersistedState* state, std::string* why);

/// Steps of writeFileAtomically, for the crash test's hook.
enum class AtomicWriteStep {
  kOpenedTemp,  ///< temporary file created (empty)
  kWroteHalf,   ///< half of the data written
  kWroteAll,    ///< all data written
  kSynced,      ///< fsync(temp) done
  kClosed,      ///< temp closed
  kRenamed,     ///< rename(temp, path) done
  kDirSynced,   ///< fsync(directory) done
};
inline constexpr int kAtomicWriteSteps = 7;

/// Writes `data` to `path` so that the file is always the old or the new content: write
/// path.tmp, fsync, rename over path, fsync the directory. 0 or -errno (with *why).
/// `hook` is called after every step (tests kill the writer there).
int writeFileAtomically(const std::string& path, const std::string& data, std::string* why,
                        const std::function<void(AtomicWriteStep)>& hook = {});

/// The state file of one camera in the state directory.
class StateStore {
 public:
  enum class LoadResult {
    kLoaded,    ///< *state filled
    kMissing,   ///< no state file (first start)
    kSetAside,  ///< corrupt, truncated or incompatible: renamed to *.corrupt-<time>, *why says why
  };

  StateStore(std::string directory, const std::string& camera);

  const std::string& path() const { return path_; }
  /// Reads the state file; a bad file is renamed aside and reported, never fatal.
  LoadResult load(PersistedState* state, std::string* why);
  /// Renames the state file to path.corrupt-<unix time> (for a state that restore() refused).
  /// Returns the new name, or "" on failure.
  std::string setAside();
  /// Writes the state atomically (creates the directory if needed). 0 or -errno (with *why).
  int save(const PersistedState& state, std::string* why);

 private:
  std::string directory_;
  std::string path_;
};

}  // namespace vcalib

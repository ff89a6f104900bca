// Tests of vcalibd's bounded stop: a stop that cannot wait for the frame in progress still saves
// the state of the newest processed frame before the process ends.
#include "daemon/runtime.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "daemon/sim_drive_source.h"
#include "vcalib/core/state_store.h"

namespace vcalib {
namespace {

namespace fs = std::filesystem;

DaemonConfig simConfig(const std::string& state_dir) {
  DaemonConfig c;
  std::string why;
  const std::string yaml = R"(
camera: {name: stoptest, source: "sim:front", width: 320, height: 240, fps: 30,
         sim: {duration_s: 600, realtime: true}}
mounting: {yaw_deg: 0.5, pitch_deg: 4.0, roll_deg: 0.0, height_m: 1.4}
output: {lcm_url: "memq://"}
state: {directory: )" + state_dir +
                           R"(, save_interval_s: 1}
)";
  EXPECT_TRUE(parseConfig(yaml, "t.yaml", "/base", &c, &why)) << why;
  return c;
}

// In the child of the death test: runs the daemon on a simulated drive; once the periodic save
// has written the state file, removes it and sends SIGTERM. With stop_wait_ms = 0 the stop does
// not wait for the processing thread: it must write the state file itself, then exit 0.
void runAndStopWithoutWaiting(const DaemonConfig& config, const std::string& state_path) {
  sigset_t term;
  sigemptyset(&term);
  sigaddset(&term, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &term, nullptr);  // only the daemon's sigtimedwait takes it
  std::thread stopper([state_path] {
    for (int i = 0; i < 3000 && !fs::exists(state_path); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    fs::remove(state_path);
    kill(getpid(), SIGTERM);
  });
  RuntimeOptions options;
  options.stop_wait_ms = 0;
  options.simulated_camera = openSimDriveSource;
  const int rc = runDaemon(config, options);
  stopper.join();
  std::_Exit(100 + rc);  // returned instead of ending the process: the test fails
}

TEST(RuntimeDeathTest, StopThatCannotWaitSavesTheNewestProcessedState) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // A fixed name: the "threadsafe" death test re-runs this body in a new process (another pid).
  const fs::path dir = fs::temp_directory_path() / "vcalib-runtime-stop-test";
  fs::remove_all(dir);
  const DaemonConfig config = simConfig(dir.string());
  StateStore store(dir.string(), config.camera.name);
  EXPECT_EXIT(runAndStopWithoutWaiting(config, store.path()), ::testing::ExitedWithCode(0),
              "processing still busy 0 ms after the stop request: saved the state");
  PersistedState s;
  std::string why;
  ASSERT_EQ(store.load(&s, &why), StateStore::LoadResult::kLoaded) << why;
  EXPECT_EQ(s.camera, "stoptest");
  EXPECT_GT(s.frames, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vcalib

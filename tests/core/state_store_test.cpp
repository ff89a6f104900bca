// Tests of the state file: round trip, corrupt/truncated files set aside, crash-safe writes.
#include "vcalib/core/state_store.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace vcalib {
namespace {

namespace fs = std::filesystem;

PersistedState sampleState(int64_t measurements) {
  PersistedState s;
  s.camera = "front";
  s.method = "vcalib";
  s.nominal.angles = {1.0, 5.0, -0.5};
  s.nominal.height_m = 1.4;
  s.calibrator.status = CalibrationStatus::kCalibrated;
  s.calibrator.rotvec_est = {0.001, -0.002, 0.003};
  s.calibrator.rotvec_window = {0.01, 0.02, 0.03};
  s.calibrator.height_est_m = 1.41;
  s.calibrator.height_window_m = 0.05;
  s.calibrator.height_known = true;
  s.calibrator.measurements = measurements;
  s.calibrator.spread_deg = {0.1, 0.2, 0.3};
  s.calibrator.height_spread_m = 0.02;
  s.reference_R_VtoC = rotationFromMounting({1.0, 5.0, -0.5});
  s.frames = 1000 + measurements;
  s.frame_pairs_used = 700;
  s.rejections = {{"speed_too_low", 12}, {"yaw_rate_too_high", 3}};
  s.saved_unix_s = 1700000000;
  return s;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeRaw(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

int countAside(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".corrupt-") != std::string::npos) ++n;
  return n;
}

TEST(StateStore, RoundTripKeepsEveryField) {
  const PersistedState a = sampleState(77);
  PersistedState b;
  std::string why;
  ASSERT_TRUE(decodeState(encodeState(a), &b, &why)) << why;
  EXPECT_EQ(b.camera, "front");
  EXPECT_EQ(b.method, "vcalib");
  EXPECT_DOUBLE_EQ(b.nominal.angles.roll_deg, -0.5);
  EXPECT_DOUBLE_EQ(b.nominal.height_m, 1.4);
  EXPECT_EQ(b.calibrator.status, CalibrationStatus::kCalibrated);
  EXPECT_TRUE(b.calibrator.rotvec_est.isApprox(a.calibrator.rotvec_est, 1e-15));
  EXPECT_TRUE(b.calibrator.rotvec_window.isApprox(a.calibrator.rotvec_window, 1e-15));
  EXPECT_DOUBLE_EQ(b.calibrator.height_est_m, 1.41);
  EXPECT_TRUE(b.calibrator.height_known);
  EXPECT_EQ(b.calibrator.measurements, 77);
  ASSERT_TRUE(b.reference_R_VtoC.has_value());
  EXPECT_TRUE(b.reference_R_VtoC->isApprox(*a.reference_R_VtoC, 1e-15));
  EXPECT_EQ(b.rejections.at("speed_too_low"), 12);
  EXPECT_EQ(b.frame_pairs_used, 700);
}

TEST(StateStore, DecodeNamesTheBadKey) {
  std::string text = encodeState(sampleState(1));
  std::string why;
  PersistedState s;
  const std::string bad =
      std::string(text).replace(text.find("\"height_est_m\": 1.41"), 20, "\"height_est_m\": \"x\"");
  EXPECT_FALSE(decodeState(bad, &s, &why));
  EXPECT_EQ(why, "calibrator.height_est_m: not a finite number");
  const std::string v2 =  // top level (the last key)
      std::string(text).replace(text.rfind("\"version\": 1"), 12, "\"version\": 2");
  EXPECT_FALSE(decodeState(v2, &s, &why));
  EXPECT_NE(why.find("version"), std::string::npos);
  EXPECT_FALSE(decodeState(text.substr(0, text.size() / 2), &s, &why));
  EXPECT_FALSE(decodeState("[]", &s, &why));
}

TEST(StateStore, MissingFileIsAFirstStart) {
  StateStore store(test::scratchDir(), "front");
  PersistedState s;
  std::string why;
  EXPECT_EQ(store.load(&s, &why), StateStore::LoadResult::kMissing);
}

TEST(StateStore, SaveThenLoad) {
  const std::string dir = test::scratchDir() + "/sub/dir";  // created by save()
  StateStore store(dir, "front");
  std::string why;
  ASSERT_EQ(store.save(sampleState(5), &why), 0) << why;
  PersistedState s;
  ASSERT_EQ(store.load(&s, &why), StateStore::LoadResult::kLoaded) << why;
  EXPECT_EQ(s.calibrator.measurements, 5);
  EXPECT_FALSE(fs::exists(store.path() + ".tmp"));
}

TEST(StateStore, CorruptAndTruncatedFilesAreSetAsideNotFatal) {
  const std::string dir = test::scratchDir();
  StateStore store(dir, "front");
  const std::string good = encodeState(sampleState(5));
  const std::string cases[] = {good.substr(0, good.size() - 10), "\x00\xff garbage", "", "{}"};
  for (const std::string& text : cases) {
    writeRaw(store.path(), text);
    PersistedState s;
    std::string why;
    EXPECT_EQ(store.load(&s, &why), StateStore::LoadResult::kSetAside) << text;
    EXPECT_NE(why.find(store.path()), std::string::npos) << why;
    EXPECT_NE(why.find("renamed to"), std::string::npos) << why;
    EXPECT_FALSE(fs::exists(store.path()));
    // Renames within one second may collide on the name; at least one aside file exists.
    EXPECT_GE(countAside(dir), 1);
  }
}

// Kills the writer after every step of the atomic write: the file is always the old or the new
// state, never a mixture, never missing.
TEST(StateStore, WriterKilledAtEveryStepLeavesOldOrNewState) {
  const std::string dir = test::scratchDir();
  StateStore store(dir, "front");
  std::string why;
  ASSERT_EQ(store.save(sampleState(1), &why), 0) << why;
  const std::string old_text = readFile(store.path());
  const std::string new_text = encodeState(sampleState(2));
  ASSERT_NE(old_text, new_text);
  for (int k = 0; k < kAtomicWriteSteps; ++k) {
    for (int use_sigkill = 0; use_sigkill < 2; ++use_sigkill) {
      ASSERT_EQ(store.save(sampleState(1), &why), 0) << why;
      const pid_t pid = fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        writeFileAtomically(store.path(), new_text, nullptr, [k, use_sigkill](AtomicWriteStep s) {
          if (static_cast<int>(s) != k) return;
          if (use_sigkill) ::kill(::getpid(), SIGKILL);
          ::_exit(3);
        });
        ::_exit(0);  // not reached: the hook ends the child at step k
      }
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      if (use_sigkill) {
        ASSERT_TRUE(WIFSIGNALED(status)) << "step " << k;
      } else {
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << "step " << k;
      }
      const std::string now = readFile(store.path());
      const bool renamed = k >= static_cast<int>(AtomicWriteStep::kRenamed);
      EXPECT_EQ(now, renamed ? new_text : old_text) << "killed after step " << k;
      PersistedState s;
      ASSERT_EQ(store.load(&s, &why), StateStore::LoadResult::kLoaded) << "step " << k << why;
      EXPECT_EQ(s.calibrator.measurements, renamed ? 2 : 1);
    }
  }
  // A later save succeeds over a leftover temporary file.
  ASSERT_EQ(store.save(sampleState(3), &why), 0) << why;
  PersistedState s;
  ASSERT_EQ(store.load(&s, &why), StateStore::LoadResult::kLoaded);
  EXPECT_EQ(s.calibrator.measurements, 3);
}

}  // namespace
}  // namespace vcalib

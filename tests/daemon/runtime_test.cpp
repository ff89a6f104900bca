// vcalibd's runtime in a forked child: READY via sd_notify, LCM file log, SIGTERM, state restore.
#include "daemon/runtime.h"

#include <lcm/eventlog.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "daemon/config.h"
#include "daemon/sim_drive.h"
#include "daemon/sim_drive_source.h"
#include "test_paths.h"
#include "vcalib/core/state_store.h"
#include "vcalib/extrinsics_t.hpp"

namespace vcalib {
namespace {

using Clock = std::chrono::steady_clock;

// A unix datagram socket in the abstract namespace, as systemd's NOTIFY_SOCKET.
class NotifySocket {
 public:
  NotifySocket() {
    name_ = "@vcalib-runtime-test-" + std::to_string(getpid()) + "-" + std::to_string(++count_);
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path + 1, name_.c_str() + 1, name_.size() - 1);  // sun_path[0] = 0
    ok_ = fd_ >= 0 &&
          bind(fd_, reinterpret_cast<sockaddr*>(&a),
               static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name_.size())) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return ok_; }
  const std::string& name() const { return name_; }
  /// Waits until a datagram holding the line `line` arrives; false on timeout.
  bool waitFor(const std::string& line, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      const int ms = static_cast<int>(
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count());
      if (poll(&p, 1, std::max(ms, 1)) <= 0) continue;
      char buf[4096];
      const ssize_t n = recv(fd_, buf, sizeof buf - 1, 0);
      if (n <= 0) continue;
      const std::string msg(buf, static_cast<size_t>(n));
      messages_.push_back(msg);
      if (("\n" + msg + "\n").find("\n" + line + "\n") != std::string::npos) return true;
    }
    return false;
  }
  /// Reads every datagram already queued (a full queue would block the daemon's sd_notify).
  void drain() {
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
      if (n <= 0) return;
      messages_.emplace_back(buf, static_cast<size_t>(n));
    }
  }
  /// Whether any datagram so far starts with `prefix`.
  bool received(const std::string& prefix) const {
    for (const auto& m : messages_)
      if (m.rfind(prefix, 0) == 0) return true;
    return false;
  }

 private:
  static inline int count_ = 0;
  std::string name_;
  int fd_ = -1;
  bool ok_ = false;
  std::vector<std::string> messages_;
};

// Forks a child that runs vcalibd's runtime on `config_path` with NOTIFY_SOCKET (and
// STATE_DIRECTORY when not empty) set; returns its pid.
pid_t startDaemon(const std::string& config_path, const std::string& notify_socket,
                  const std::string& state_directory_env) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setenv("NOTIFY_SOCKET", notify_socket.c_str(), 1);
  if (state_directory_env.empty())
    unsetenv("STATE_DIRECTORY");
  else
    setenv("STATE_DIRECTORY", state_directory_env.c_str(), 1);
  DaemonConfig config;
  std::string why;
  if (!loadConfigFile(config_path, &config, &why)) {
    std::fprintf(stderr, "child: %s\n", why.c_str());
    _exit(100);
  }
  RuntimeOptions options;
  options.exit_at_once = true;  // as vcalibd runs it: the LCM log and state must be complete
  options.simulated_camera = openSimDriveSource;
  _exit(runDaemon(config, options));
}

// Waits for the child to exit, reading its notifications meanwhile; its exit code, or -1 on
// timeout (then it is killed).
int waitExit(pid_t pid, NotifySocket* notify, std::chrono::milliseconds timeout,
             double* waited_s = nullptr) {
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < timeout) {
    if (notify) notify->drain();
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      if (waited_s) *waited_s = std::chrono::duration<double>(Clock::now() - t0).count();
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

// The extrinsics messages of an LCM log file, in order.
std::vector<vcalib::extrinsics_t> readExtrinsics(const std::string& path, int* status_messages) {
  std::vector<vcalib::extrinsics_t> out;
  *status_messages = 0;
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (!log) return out;
  while (lcm_eventlog_event_t* e = lcm_eventlog_read_next_event(log)) {
    const std::string channel(e->channel, static_cast<size_t>(e->channellen));
    if (channel == "VCALIB_EXTRINSICS_RT") {
      vcalib::extrinsics_t m;
      if (m.decode(e->data, 0, static_cast<int>(e->datalen)) > 0) out.push_back(m);
    } else if (channel == "VCALIB_STATUS_RT") {
      ++*status_messages;
    }
    lcm_eventlog_free_event(e);
  }
  lcm_eventlog_destroy(log);
  return out;
}

std::string config(double duration_s, bool realtime, const std::string& state_dir,
                   const std::string& lcm_log, double publish_rate_hz = 4.0) {
  std::string c = R"(
camera: {name: rt, source: "sim:front", width: 320, height: 240, fps: 30,
         sim: {duration_s: )" +
                  std::to_string(duration_s) + ", realtime: " + (realtime ? "true" : "false") +
                  R"(}}
mounting: {yaw_deg: 1.0, pitch_deg: 3.5, roll_deg: -0.5, height_m: 1.3}
vehicle: {source: "sim:"}
gating: {max_yaw_rate_deg_s: 0.6}
output: {lcm_url: "file://)" +
                  lcm_log + R"(?mode=w", publish_rate_hz: )" + std::to_string(publish_rate_hz) +
                  R"(}
log_level: warning
)";
  if (!state_dir.empty()) c += "state: {directory: " + state_dir + ", save_interval_s: 60}\n";
  return c;
}

TEST(StateDirectory, ConfiguredWinsThenFirstEnvEntryThenNone) {
  StateConfig s;
  EXPECT_EQ(effectiveStateDirectory(s, nullptr), "");
  EXPECT_EQ(effectiveStateDirectory(s, ""), "");
  EXPECT_EQ(effectiveStateDirectory(s, "/var/lib/vcalib/front"), "/var/lib/vcalib/front");
  EXPECT_EQ(effectiveStateDirectory(s, "/var/lib/a:/var/lib/b"), "/var/lib/a");
  s.directory = "/srv/state";
  EXPECT_EQ(effectiveStateDirectory(s, "/var/lib/a"), "/srv/state");
}

// GIVEN a short simulated drive (320x240, vehicle from the simulated CAN bus)
// WHEN vcalibd runs it to the end with a configured state directory, then restarts on a long
//   real-time drive with the state directory given only as $STATE_DIRECTORY, and gets SIGTERM
// THEN both runs notify READY=1 (a notify socket nobody reads does not block the daemon), publish
// extrinsics and status on the LCM file log, the first run
//   ends calibrated with the state saved, the restart publishes `calibrated` from its first
//   message on, and exits 0 within 1 s of SIGTERM with the state file rewritten (more frames)
TEST(Runtime, ReadyPublishesStopsOnSigtermAndRestoresCalibrated) {
  const std::string dir = test::scratchDir();
  const std::string state_dir = dir + "/state";
  std::filesystem::create_directories(state_dir);

  // Run 1: to the end of a 5 s drive, as fast as possible, publishing (and sending STATUS=) at
  // 50 Hz to a notify socket that is not read after READY: more than the 10 datagrams a unix
  // socket queues, which must not block the daemon.
  std::ofstream(dir + "/run1.yaml") << config(5.0, false, state_dir, dir + "/run1.lcm", 50.0);
  NotifySocket notify1;
  ASSERT_TRUE(notify1.ok()) << std::strerror(errno);
  const pid_t run1 = startDaemon(dir + "/run1.yaml", notify1.name(), "");
  ASSERT_GT(run1, 0);
  EXPECT_TRUE(notify1.waitFor("READY=1", std::chrono::seconds(10)));
  ASSERT_EQ(waitExit(run1, nullptr, std::chrono::seconds(40)), 0);
  notify1.drain();
  EXPECT_TRUE(notify1.received("STATUS=")) << "no STATUS= line";
  int status_messages = 0;
  const auto ext1 = readExtrinsics(dir + "/run1.lcm", &status_messages);
  ASSERT_FALSE(ext1.empty());
  EXPECT_GT(status_messages, 0);
  EXPECT_EQ(ext1.back().status, int{vcalib::extrinsics_t::STATUS_CALIBRATED});
  DaemonConfig c1;
  std::string why;
  ASSERT_TRUE(loadConfigFile(dir + "/run1.yaml", &c1, &why)) << why;
  const int64_t frames1 = SimDrive(c1.camera).frameCount();
  EXPECT_NEAR(static_cast<double>(frames1), 150.0, 1.0);  // 5 s at 30 fps
  EXPECT_EQ(ext1.back().frames, frames1);                 // none dropped
  StateStore store(state_dir, "rt");
  PersistedState saved1;
  ASSERT_EQ(store.load(&saved1, &why), StateStore::LoadResult::kLoaded) << why;
  EXPECT_EQ(saved1.calibrator.status, CalibrationStatus::kCalibrated);
  EXPECT_EQ(saved1.frames, frames1);

  // Run 2: a long real-time drive, state directory from $STATE_DIRECTORY only; SIGTERM.
  std::ofstream(dir + "/run2.yaml") << config(600.0, true, "", dir + "/run2.lcm");
  NotifySocket notify2;
  ASSERT_TRUE(notify2.ok());
  const pid_t run2 = startDaemon(dir + "/run2.yaml", notify2.name(), state_dir + ":/nonexistent");
  ASSERT_GT(run2, 0);
  ASSERT_TRUE(notify2.waitFor("READY=1", std::chrono::seconds(10)));
  const auto t_ready = Clock::now();
  while (Clock::now() - t_ready < std::chrono::milliseconds(800)) {  // 3 publishes at 4 Hz
    notify2.drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(kill(run2, SIGTERM), 0);
  double stop_s = 0;
  EXPECT_EQ(waitExit(run2, &notify2, std::chrono::seconds(5), &stop_s), 0);
  EXPECT_LT(stop_s, 1.0);
  EXPECT_TRUE(notify2.received("STATUS=calibrated")) << "no STATUS= line saying calibrated";
  EXPECT_TRUE(notify2.received("STOPPING=1"));
  const auto ext2 = readExtrinsics(dir + "/run2.lcm", &status_messages);
  ASSERT_GE(ext2.size(), 2u);
  for (const auto& m : ext2) EXPECT_EQ(m.status, int{vcalib::extrinsics_t::STATUS_CALIBRATED});
  PersistedState saved2;
  ASSERT_EQ(store.load(&saved2, &why), StateStore::LoadResult::kLoaded) << why;
  EXPECT_GT(saved2.frames, saved1.frames);  // written at shutdown, totals over both runs
  EXPECT_EQ(saved2.calibrator.status, CalibrationStatus::kCalibrated);
}

}  // namespace
}  // namespace vcalib

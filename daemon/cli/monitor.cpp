// vcalib monitor: live terminal view (or JSON lines) of the vcalib LCM extrinsics and status.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "daemon/cli/commands.h"
#include "daemon/monitor_client.h"
#include "daemon/monitor_view.h"

namespace vcalib::cli {

namespace {

struct MonitorArgs {
  std::string url;    ///< LCM URL ("" = LCM default)
  bool once = false;  ///< one snapshot, then exit
  bool json = false;  ///< JSON lines instead of text
  double timeout_s = 3.0;
  std::string camera;  ///< only this camera ("" = all)
};

// Redraw period of the live view (~4 Hz) and settle time of --once.
constexpr int64_t kRedrawPeriodNs = 250'000'000;
constexpr double kOnceSettleS = 1.0;

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) {
  g_stop = true;
}

std::string shownUrl(const std::string& url) {
  if (!url.empty()) return url;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? std::string(env) : std::string("udpm://239.255.76.67:7667?ttl=0");
}

void writeOut(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

[[noreturn]] void failWith(const std::string& message) {
  std::fprintf(stderr, "vcalib monitor: %s\n", message.c_str());
  throw CLI::RuntimeError(1);
}

void printOnceJson(const monitor::MonitorModel& model) {
  for (const auto& [name, view] : model.cameras()) {
    if (view.extrinsics)
      writeOut(monitor::jsonLine(view.extrinsics_channel, *view.extrinsics) + "\n");
    if (view.status) writeOut(monitor::jsonLine(view.status_channel, *view.status) + "\n");
  }
}

void runOnce(lcm::LCM& lcm, monitor::MonitorModel& model, const MonitorArgs& args,
             const monitor::RenderOptions& render) {
  const int64_t start_ns = monitor::monotonicNowNs();
  monitor::OnceState state = monitor::OnceState::kWaiting;
  while (!g_stop) {
    const double elapsed_s = (monitor::monotonicNowNs() - start_ns) * 1e-9;
    state = monitor::onceState(model, elapsed_s, args.timeout_s, kOnceSettleS);
    if (state != monitor::OnceState::kWaiting) break;
    if (lcm.handleTimeout(50) < 0 && !g_stop)
      failWith("LCM receive failed on " + shownUrl(args.url));
  }
  if (model.cameras().empty())
    failWith(monitor::nothingArrivedMessage(shownUrl(args.url), args.timeout_s));
  if (args.json) {
    printOnceJson(model);
  } else {
    writeOut(monitor::renderSnapshot(model, monitor::monotonicNowNs(), render));
  }
  const std::vector<std::string> missing = model.camerasWithoutExtrinsics();
  if (!missing.empty()) {
    std::string names;
    for (const std::string& n : missing) names += (names.empty() ? "" : ", ") + n;
    failWith("no extrinsics message within the timeout from camera(s) " + names +
             " (status messages arrived: is the daemon processing frames?)");
  }
}

void runLive(lcm::LCM& lcm, monitor::MonitorModel& model, const MonitorArgs& args,
             const monitor::RenderOptions& render, bool tty) {
  if (tty && !args.json) writeOut("\x1b[2J");
  // For plain output: the message counts last printed per camera, to print only changes.
  std::map<std::string, std::pair<int64_t, bool>> printed;
  bool hint_printed = false;
  int64_t next_redraw_ns = monitor::monotonicNowNs();
  while (!g_stop) {
    const int64_t now_ns = monitor::monotonicNowNs();
    if (now_ns >= next_redraw_ns) {
      next_redraw_ns = now_ns + kRedrawPeriodNs;
      if (args.json) {
        // Lines are written as they arrive.
      } else if (tty) {
        writeOut(monitor::renderSnapshot(model, now_ns, render));
      } else {
        if (model.cameras().empty() && !hint_printed) {
          writeOut(monitor::renderSnapshot(model, now_ns, render));
          hint_printed = true;
        }
        for (const auto& [name, view] : model.cameras()) {
          const int64_t count = view.extrinsics_count + view.status_count;
          const bool stale = monitor::isStale(view, now_ns, render.stale_after_s);
          auto it = printed.find(name);
          if (it != printed.end() && it->second.first == count && it->second.second == stale)
            continue;
          printed[name] = {count, stale};
          writeOut(monitor::renderCameraLine(view, now_ns, render.stale_after_s) + "\n");
        }
      }
    }
    const int wait_ms = static_cast<int>(
        std::max<int64_t>(1, (next_redraw_ns - monitor::monotonicNowNs()) / 1'000'000));
    if (lcm.handleTimeout(wait_ms) < 0 && !g_stop)
      failWith("LCM receive failed on " + shownUrl(args.url));
  }
  if (tty && !args.json) writeOut("\n");
}

void runMonitor(const MonitorArgs& args) {
  if (!(args.timeout_s > 0)) failWith("--timeout must be a positive number of seconds");
  lcm::LCM lcm(args.url);
  if (!lcm.good())
    failWith("cannot open LCM on " + shownUrl(args.url) +
             " (for UDP multicast this host needs a multicast route, e.g. "
             "'ip route add 224.0.0.0/4 dev eth0', or 'dev lo' on a single machine)");
  monitor::MonitorModel model(args.camera);
  monitor::MonitorSubscriber subscriber(&lcm, &model);
  std::string why;
  if (!subscriber.subscribe(&why)) failWith(why);

  const bool tty = isatty(STDOUT_FILENO) == 1 && std::getenv("TERM") != nullptr &&
                   std::strcmp(std::getenv("TERM"), "dumb") != 0;
  monitor::RenderOptions render;
  render.ansi = tty;
  render.redraw = tty && !args.once;
  render.url = shownUrl(args.url);
  if (args.json && !args.once) {
    subscriber.setJsonSink([](const std::string& line) { writeOut(line + "\n"); });
  }
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  if (args.once) {
    runOnce(lcm, model, args, render);
  } else {
    runLive(lcm, model, args, render, tty);
  }
}

}  // namespace

void addMonitorCommand(CLI::App& app) {
  auto args = std::make_shared<MonitorArgs>();
  auto* sub = app.add_subcommand(
      "monitor", "Show each camera's calibration and health, live from the vcalib LCM channels");
  sub->add_option("--url", args->url, "LCM URL (default: LCM_DEFAULT_URL or LCM's default)");
  sub->add_flag("--once", args->once,
                "Wait for extrinsics from every camera heard (up to --timeout), print one "
                "snapshot and exit");
  sub->add_flag("--json", args->json, "Print messages as JSON lines");
  sub->add_option("--timeout", args->timeout_s, "Seconds --once waits for messages")
      ->default_val(3.0)
      ->check(CLI::PositiveNumber);
  sub->add_option("--camera", args->camera, "Show only this camera");
  sub->callback([args] { runMonitor(*args); });
}

}  // namespace vcalib::cli

// Tests of vcalib monitor: view model, health, text rendering, JSON lines, memq:// subscription.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "daemon/monitor_client.h"
#include "daemon/monitor_view.h"

namespace vcalib::monitor {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

extrinsics_t makeExtrinsics(const std::string& camera) {
  extrinsics_t e{};
  e.utime = 123456789;
  e.camera = camera;
  e.status = extrinsics_t::STATUS_CALIBRATED;
  e.progress_pct = 100.0f;
  e.q_VtoC[0] = 1.0;
  for (int i = 0; i < 9; ++i) e.R_VtoC[i] = (i % 4 == 0) ? 1.0 : 0.0;
  e.yaw_deg = 1.25;
  e.pitch_deg = 5.5;
  e.roll_deg = -0.75;
  e.height_valid = true;
  e.height_m = 1.402;
  e.t_c[2] = -1.0;
  e.spread_deg[0] = 0.08;
  e.spread_deg[1] = 0.05;
  e.spread_deg[2] = 0.11;
  e.height_spread_m = 0.01;
  e.measurements = 312;
  e.frame_pairs_used = 1450;
  e.frames = 3012;
  e.drift_deg = 0.12;
  e.drift_level = extrinsics_t::DRIFT_OK;
  e.num_rejections = 2;
  e.rejection_reason = {"yaw_rate_too_high", "too_slow"};
  e.rejection_count = {120, 7};
  return e;
}

status_t makeStatus(const std::string& camera) {
  status_t s{};
  s.utime = 123456789;
  s.camera = camera;
  s.camera_state = "streaming";
  s.vehicle_state = "ok";
  s.frame_rate_hz = 29.9f;
  s.frames_received = 3012;
  s.frames_dropped = 3;
  s.frames_queue_dropped = 1;
  s.can_age_ms = 12.0f;
  s.can_frames = 90000;
  s.can_errors = 0;
  s.gated_fraction = 0.34f;
  s.cpu_time_pct = 18.5f;
  s.cpu_time_s = 40.0;
  s.processing_ms = 4.2f;
  s.summary = "calibrated";
  return s;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(ProgressBar, FillsProportionallyAndClamps) {
  EXPECT_EQ(progressBar(0, 10), "[----------]");
  EXPECT_EQ(progressBar(50, 10), "[#####-----]");
  EXPECT_EQ(progressBar(100, 10), "[##########]");
  EXPECT_EQ(progressBar(250, 4), "[####]");
  EXPECT_EQ(progressBar(-3, 4), "[----]");
  EXPECT_EQ(progressBar(std::nan(""), 4), "[----]");
  EXPECT_EQ(progressBar(14, 10), "[#---------]");  // 1.4 rounds to 1
  EXPECT_EQ(progressBar(16, 10), "[##--------]");  // 1.6 rounds to 2
}

TEST(Names, StatusAndDriftLevelsIncludingUnknownValues) {
  EXPECT_EQ(statusName(extrinsics_t::STATUS_UNCALIBRATED), "uncalibrated");
  EXPECT_EQ(statusName(extrinsics_t::STATUS_CALIBRATING), "calibrating");
  EXPECT_EQ(statusName(extrinsics_t::STATUS_CALIBRATED), "calibrated");
  EXPECT_EQ(statusName(extrinsics_t::STATUS_RECALIBRATING), "recalibrating");
  EXPECT_EQ(statusName(extrinsics_t::STATUS_INVALID), "invalid");
  EXPECT_EQ(statusName(42), "unknown(42)");
  EXPECT_EQ(driftLevelName(extrinsics_t::DRIFT_OK), "ok");
  EXPECT_EQ(driftLevelName(extrinsics_t::DRIFT_WARNING), "warning");
  EXPECT_EQ(driftLevelName(extrinsics_t::DRIFT_ALARM), "alarm");
  EXPECT_EQ(driftLevelName(-1), "unknown(-1)");
}

TEST(MonitorModel, KeepsTheNewestMessagesPerCameraAndAppliesTheFilter) {
  MonitorModel model;
  extrinsics_t e = makeExtrinsics("front");
  EXPECT_TRUE(model.onStatus("VCALIB_STATUS_SIDE", makeStatus("side"), 1 * kSecond));
  EXPECT_FALSE(model.everyCameraHasExtrinsics());
  EXPECT_TRUE(model.onExtrinsics("VCALIB_EXTRINSICS_FRONT", e, 2 * kSecond));
  e.yaw_deg = 2.5;
  EXPECT_TRUE(model.onExtrinsics("VCALIB_EXTRINSICS_FRONT", e, 3 * kSecond));
  ASSERT_EQ(model.cameras().size(), 2u);
  const CameraView& front = model.cameras().at("front");
  ASSERT_TRUE(front.extrinsics.has_value());
  EXPECT_EQ(front.extrinsics->yaw_deg, 2.5);
  EXPECT_EQ(front.extrinsics_count, 2);
  EXPECT_EQ(front.extrinsics_rx_ns, 3 * kSecond);
  EXPECT_EQ(front.extrinsics_channel, "VCALIB_EXTRINSICS_FRONT");
  EXPECT_FALSE(front.status.has_value());
  EXPECT_EQ(model.camerasWithoutExtrinsics(), std::vector<std::string>{"side"});
  EXPECT_FALSE(model.everyCameraHasExtrinsics());
  EXPECT_TRUE(model.onExtrinsics("VCALIB_EXTRINSICS_SIDE", makeExtrinsics("side"), 4 * kSecond));
  EXPECT_TRUE(model.everyCameraHasExtrinsics());

  MonitorModel filtered("side");
  EXPECT_FALSE(filtered.onExtrinsics("VCALIB_EXTRINSICS_FRONT", makeExtrinsics("front"), 1));
  EXPECT_FALSE(filtered.onStatus("VCALIB_STATUS_FRONT", makeStatus("front"), 1));
  EXPECT_TRUE(filtered.cameras().empty());
  EXPECT_FALSE(filtered.everyCameraHasExtrinsics());  // nothing heard is not "done"
  EXPECT_TRUE(filtered.onStatus("VCALIB_STATUS_SIDE", makeStatus("side"), 1));
  EXPECT_EQ(filtered.cameras().size(), 1u);
}

TEST(Staleness, AfterMoreThanTwoSecondsOfSilence) {
  CameraView view;
  view.camera = "front";
  EXPECT_LT(ageSeconds(view, 10 * kSecond), 0);
  EXPECT_TRUE(isStale(view, 10 * kSecond, 2.0));  // never heard
  view.status = makeStatus("front");
  view.status_rx_ns = 10 * kSecond;
  view.extrinsics = makeExtrinsics("front");
  view.extrinsics_rx_ns = 9 * kSecond;
  EXPECT_NEAR(ageSeconds(view, 11 * kSecond), 1.0, 1e-9);  // the newer of the two counts
  EXPECT_FALSE(isStale(view, 10 * kSecond + 1'900'000'000, 2.0));
  EXPECT_TRUE(isStale(view, 10 * kSecond + 2'100'000'000, 2.0));
}

TEST(HealthIssues, HealthyCameraHasNoneAndEachProblemIsNamed) {
  CameraView view;
  view.camera = "front";
  view.extrinsics = makeExtrinsics("front");
  view.status = makeStatus("front");
  view.extrinsics_rx_ns = view.status_rx_ns = 100 * kSecond;
  EXPECT_TRUE(healthIssues(view, 101 * kSecond, 2.0).empty());

  view.status->camera_state = "stalled";
  view.status->vehicle_state = "stale";
  view.extrinsics->drift_level = extrinsics_t::DRIFT_ALARM;
  view.extrinsics->drift_deg = 1.5;
  view.extrinsics->status = extrinsics_t::STATUS_INVALID;
  const std::vector<std::string> issues = healthIssues(view, 105 * kSecond, 2.0);
  std::string all;
  for (const std::string& i : issues) all += i + "|";
  EXPECT_EQ(issues.size(), 5u) << all;
  EXPECT_TRUE(contains(all, "stale: nothing heard for 5.0 s")) << all;
  EXPECT_TRUE(contains(all, "camera stalled")) << all;
  EXPECT_TRUE(contains(all, "vehicle stale")) << all;
  EXPECT_TRUE(contains(all, "drift ALARM (1.50 deg)")) << all;
  EXPECT_TRUE(contains(all, "calibration invalid")) << all;

  CameraView status_only;
  status_only.status = makeStatus("side");
  status_only.status_rx_ns = 100 * kSecond;
  const std::vector<std::string> s = healthIssues(status_only, 100 * kSecond, 2.0);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0], "no extrinsics message yet");
}

TEST(RenderCameraBlock, ShowsEveryFieldATechnicianNeeds) {
  CameraView view;
  view.camera = "front";
  view.extrinsics = makeExtrinsics("front");
  view.extrinsics->progress_pct = 50.0f;
  view.extrinsics->status = extrinsics_t::STATUS_CALIBRATING;
  view.status = makeStatus("front");
  view.extrinsics_rx_ns = view.status_rx_ns = 100 * kSecond;
  RenderOptions opts;
  opts.progress_bar_width = 10;
  const std::string text = renderCameraBlock(view, 100 * kSecond + 300'000'000, opts);
  for (const char* needle : {"front",
                             "calibrating",
                             "[#####-----]",
                             " 50.0%",
                             "updated 0.3 s ago",
                             "yaw   +1.25 deg",
                             "pitch   +5.50 deg",
                             "roll   -0.75 deg",
                             "height 1.402 m",
                             "yaw 0.08",
                             "pitch 0.05",
                             "roll 0.11",
                             "height 0.010 m",
                             "312 measurements",
                             "1450 pairs",
                             "0.12 deg ok",
                             "streaming",
                             "29.9 fps",
                             "dropped 3",
                             "queue-dropped 1",
                             "CAN age 12 ms",
                             "gated 34.0%",
                             "CPU 18.5%",
                             "4.2 ms/pair",
                             "health   OK",
                             "yaw_rate_too_high 120",
                             "too_slow 7"}) {
    EXPECT_TRUE(contains(text, needle)) << "missing '" << needle << "' in\n" << text;
  }
  EXPECT_FALSE(contains(text, "\x1b[")) << "no ANSI escapes without opts.ansi";
  EXPECT_FALSE(contains(text, "STALE"));

  view.extrinsics->height_valid = false;
  view.extrinsics->height_m = std::numeric_limits<double>::quiet_NaN();
  const std::string stale = renderCameraBlock(view, 103 * kSecond, opts);
  EXPECT_TRUE(contains(stale, "height unknown (no speed)")) << stale;
  EXPECT_TRUE(contains(stale, "STALE")) << stale;
  EXPECT_TRUE(contains(stale, "stale: nothing heard for 3.0 s")) << stale;

  opts.ansi = true;
  const std::string coloured = renderCameraBlock(view, 100 * kSecond, opts);
  EXPECT_TRUE(contains(coloured, "\x1b[33mcalibrating\x1b[0m")) << coloured;
}

// An extrinsics_v3_t with makeExtrinsics' values and the IEKF's 1-sigmas.
extrinsics_v3_t makeExtrinsicsV3(const std::string& camera) {
  const extrinsics_t e = makeExtrinsics(camera);
  extrinsics_v3_t m{};
  m.utime = e.utime;
  m.camera = camera;
  m.yaw_deg = e.yaw_deg;
  m.num_rejections = 0;
  m.lever_arm_x_m = m.lever_arm_std_m = m.time_offset_ms = m.time_offset_std_ms =
      std::numeric_limits<double>::quiet_NaN();
  m.filter = "iekf";
  m.std_valid = true;
  m.std_deg[0] = 0.05;
  m.std_deg[1] = 0.04;
  m.std_deg[2] = 0.2;
  m.height_std_m = 0.008;
  for (int i = 0; i < 16; ++i) m.covariance[i] = i % 5 == 0 ? 0.01 : 0.0;
  return m;
}

// GIVEN a camera whose daemon publishes extrinsics_v3_t with the IEKF's uncertainty
// WHEN drawn THEN the angles and the height carry their 95% bounds (1.96 sigma) and the filter;
//   without an uncertainty (paper003) the block is as before
TEST(RenderCameraBlock, ShowsThe95PercentBoundsOfExtrinsicsV3) {
  CameraView view;
  view.camera = "front";
  view.extrinsics = makeExtrinsics("front");
  view.extrinsics_v3 = makeExtrinsicsV3("front");
  view.extrinsics_rx_ns = view.extrinsics_v3_rx_ns = 100 * kSecond;
  const std::string text = renderCameraBlock(view, 100 * kSecond, RenderOptions{});
  for (const char* needle : {"yaw   +1.25 \u00b1 0.10 deg", "pitch   +5.50 \u00b1 0.08 deg",
                             "roll   -0.75 \u00b1 0.39 deg", "height 1.402 \u00b1 0.016 m",
                             "(\u00b1: 95%, iekf filter)"})
    EXPECT_TRUE(contains(text, needle)) << "missing '" << needle << "' in\n" << text;
  EXPECT_TRUE(contains(renderCameraLine(view, 100 * kSecond, 2.0), " std=0.050/0.040/0.200 "));

  view.extrinsics_v3->filter = "paper003";
  view.extrinsics_v3->std_valid = false;
  EXPECT_EQ(uncertainty(view), nullptr);
  const std::string plain = renderCameraBlock(view, 100 * kSecond, RenderOptions{});
  EXPECT_TRUE(contains(plain, "yaw   +1.25 deg  pitch")) << plain;
  EXPECT_FALSE(contains(plain, "\u00b1")) << plain;
  EXPECT_FALSE(contains(renderCameraLine(view, 100 * kSecond, 2.0), "std="));
}

TEST(RenderSnapshot, EmptyModelNamesTheUrlAndTheMulticastRoute) {
  MonitorModel model;
  RenderOptions opts;
  opts.url = "udpm://239.255.76.67:7667?ttl=0";
  const std::string text = renderSnapshot(model, 0, opts);
  EXPECT_TRUE(contains(text, "udpm://239.255.76.67:7667?ttl=0")) << text;
  EXPECT_TRUE(contains(text, "multicast route")) << text;
  EXPECT_TRUE(contains(text, "0 camera(s)")) << text;
  EXPECT_FALSE(contains(text, "\x1b["));
  opts.redraw = true;
  const std::string redraw = renderSnapshot(model, 0, opts);
  EXPECT_EQ(redraw.rfind("\x1b[H", 0), 0u) << "redraw starts at the cursor home";
  EXPECT_TRUE(contains(redraw, "\x1b[J"));
}

TEST(RenderSnapshot, OneBlockPerCameraSortedByName) {
  MonitorModel model;
  model.onExtrinsics("VCALIB_EXTRINSICS_SIDE", makeExtrinsics("side"), kSecond);
  model.onExtrinsics("VCALIB_EXTRINSICS_FRONT", makeExtrinsics("front"), kSecond);
  model.onDecodeError("VCALIB_STATUS_REAR");
  const std::string text = renderSnapshot(model, kSecond, RenderOptions{});
  const size_t front = text.find("\nfront  "), side = text.find("\nside  ");
  ASSERT_NE(front, std::string::npos) << text;
  ASSERT_NE(side, std::string::npos) << text;
  EXPECT_LT(front, side);
  EXPECT_TRUE(contains(text, "2 camera(s)"));
  EXPECT_TRUE(contains(text, "1 undecodable message(s), last on VCALIB_STATUS_REAR")) << text;
}

TEST(RenderCameraLine, KeyValuePairsForLogs) {
  CameraView view;
  view.camera = "front";
  view.extrinsics = makeExtrinsics("front");
  view.status = makeStatus("front");
  view.extrinsics_rx_ns = view.status_rx_ns = kSecond;
  const std::string line = renderCameraLine(view, kSecond, 2.0);
  for (const char* needle :
       {"front status=calibrated", "progress=100.0%", "yaw=1.25", "pitch=5.50", "roll=-0.75",
        "height=1.402", "spread=0.08/0.05/0.11", "drift=0.12(ok)", "fps=29.9", "dropped=4",
        "can_age_ms=12", "gated=34.0%", "cpu=18.5%", "age=0.0s", "health=OK"}) {
    EXPECT_TRUE(contains(line, needle)) << "missing '" << needle << "' in " << line;
  }
  EXPECT_FALSE(contains(line, "\n"));
}

TEST(Json, ExtrinsicsFieldsNullsAndRejections) {
  extrinsics_t e = makeExtrinsics("front");
  nlohmann::json j = toJson(e);
  EXPECT_EQ(j["camera"], "front");
  EXPECT_EQ(j["status"], +extrinsics_t::STATUS_CALIBRATED);  // + : no ODR-use of the constant
  EXPECT_EQ(j["status_name"], "calibrated");
  EXPECT_DOUBLE_EQ(j["yaw_deg"].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(j["height_m"].get<double>(), 1.402);
  EXPECT_EQ(j["height_valid"], true);  // a JSON boolean, not LCM's int8
  ASSERT_EQ(j["R_VtoC"].size(), 9u);
  EXPECT_DOUBLE_EQ(j["R_VtoC"][4].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["t_c"][2].get<double>(), -1.0);
  EXPECT_EQ(j["rejections"]["yaw_rate_too_high"], 120);
  EXPECT_EQ(j["rejections"]["too_slow"], 7);
  EXPECT_EQ(j["frames"], 3012);
  EXPECT_EQ(j["drift_level_name"], "ok");

  e.height_valid = false;
  e.height_m = 1.0;  // ignored: not valid
  e.drift_deg = std::numeric_limits<double>::quiet_NaN();
  j = toJson(e);
  EXPECT_TRUE(j["height_m"].is_null());
  EXPECT_TRUE(j["drift_deg"].is_null());
}

TEST(Json, StatusFieldsAndLinesParseBack) {
  status_t s = makeStatus("front");
  s.can_age_ms = -1;  // no CAN sample yet
  const std::string line = jsonLine("VCALIB_STATUS_FRONT", s);
  EXPECT_FALSE(contains(line, "\n"));
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["channel"], "VCALIB_STATUS_FRONT");
  EXPECT_EQ(j["type"], "vcalib.status_t");
  EXPECT_EQ(j["msg"]["camera_state"], "streaming");
  EXPECT_EQ(j["msg"]["frames_dropped"], 3);
  EXPECT_TRUE(j["msg"]["can_age_ms"].is_null());
  EXPECT_NEAR(j["msg"]["gated_fraction"].get<double>(), 0.34, 1e-6);

  extrinsics_t e =
      makeExtrinsics(std::string("fr\xff"
                                 "ont"));  // invalid UTF-8
  const std::string eline = jsonLine("VCALIB_EXTRINSICS_FRONT", e);
  EXPECT_EQ(nlohmann::json::parse(eline)["type"], "vcalib.extrinsics_t");
}

TEST(OnceState, DoneTimedOutOrWaiting) {
  MonitorModel model;
  EXPECT_EQ(onceState(model, 0.5, 3.0, 1.0), OnceState::kWaiting);
  EXPECT_EQ(onceState(model, 3.0, 3.0, 1.0), OnceState::kTimedOut);
  model.onStatus("VCALIB_STATUS_SIDE", makeStatus("side"), 0);
  model.onExtrinsics("VCALIB_EXTRINSICS_FRONT", makeExtrinsics("front"), 0);
  EXPECT_EQ(onceState(model, 2.0, 3.0, 1.0), OnceState::kWaiting);  // side has no extrinsics
  model.onExtrinsics("VCALIB_EXTRINSICS_SIDE", makeExtrinsics("side"), 0);
  EXPECT_EQ(onceState(model, 0.5, 3.0, 1.0), OnceState::kWaiting);  // still settling
  EXPECT_EQ(onceState(model, 1.0, 3.0, 1.0), OnceState::kDone);
  EXPECT_EQ(onceState(model, 0.2, 0.2, 1.0), OnceState::kDone);  // settle capped at timeout
}

TEST(NothingArrivedMessage, NamesUrlAndMulticastRoute) {
  const std::string m = nothingArrivedMessage("udpm://239.255.76.67:7667?ttl=0", 3.0);
  EXPECT_TRUE(contains(m, "udpm://239.255.76.67:7667?ttl=0")) << m;
  EXPECT_TRUE(contains(m, "3.0 s")) << m;
  EXPECT_TRUE(contains(m, "ip route add 224.0.0.0/4")) << m;
}

// End to end through LCM in-process (memq:// delivers to the same instance only).
TEST(MonitorSubscriber, DecodesRegexChannelsThroughMemq) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  MonitorModel model;
  int64_t fake_now = 7 * kSecond;
  MonitorSubscriber subscriber(&lcm, &model, [&] { return fake_now; });
  std::vector<std::string> lines;
  subscriber.setJsonSink([&](const std::string& l) { lines.push_back(l); });
  std::string why;
  ASSERT_TRUE(subscriber.subscribe(&why)) << why;

  const extrinsics_t e = makeExtrinsics("front");
  const status_t s = makeStatus("front");
  ASSERT_EQ(lcm.publish("VCALIB_EXTRINSICS_FRONT", &e), 0);
  ASSERT_EQ(lcm.publish("VCALIB_STATUS_FRONT", &s), 0);
  ASSERT_EQ(lcm.publish("SOMETHING_ELSE", &s), 0);          // not subscribed
  ASSERT_EQ(lcm.publish("VCALIB_EXTRINSICS_SIDE", &s), 0);  // wrong type on the channel
  const char garbage[5] = {1, 2, 3, 4, 5};
  ASSERT_EQ(lcm.publish("VCALIB_STATUS_REAR", garbage, sizeof(garbage)), 0);
  while (lcm.handleTimeout(100) > 0) {
  }

  ASSERT_EQ(model.cameras().size(), 1u);
  const CameraView& front = model.cameras().at("front");
  ASSERT_TRUE(front.extrinsics.has_value());
  ASSERT_TRUE(front.status.has_value());
  EXPECT_EQ(front.extrinsics->pitch_deg, 5.5);
  EXPECT_EQ(front.extrinsics->rejection_reason, e.rejection_reason);
  EXPECT_EQ(front.status->camera_state, "streaming");
  EXPECT_EQ(front.extrinsics_rx_ns, 7 * kSecond);
  EXPECT_EQ(front.status_channel, "VCALIB_STATUS_FRONT");
  EXPECT_EQ(model.decodeErrors(), 2);
  EXPECT_EQ(model.lastDecodeErrorChannel(), "VCALIB_STATUS_REAR");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(nlohmann::json::parse(lines[0])["channel"], "VCALIB_EXTRINSICS_FRONT");
  EXPECT_EQ(nlohmann::json::parse(lines[1])["msg"]["frame_rate_hz"].get<double>(),
            static_cast<double>(29.9f));
  EXPECT_EQ(onceState(model, 1.0, 3.0, 1.0), OnceState::kDone);

  // extrinsics_v3_t on its own channel (which VCALIB_EXTRINSICS_.* does not match).
  const extrinsics_v3_t v3 = makeExtrinsicsV3("front");
  ASSERT_EQ(lcm.publish("VCALIB_EXTRINSICS3_FRONT", &v3), 0);
  while (lcm.handleTimeout(100) > 0) {
  }
  EXPECT_EQ(model.decodeErrors(), 2);
  const CameraView& with_v3 = model.cameras().at("front");
  ASSERT_TRUE(with_v3.extrinsics_v3.has_value());
  ASSERT_NE(uncertainty(with_v3), nullptr);
  EXPECT_DOUBLE_EQ(uncertainty(with_v3)->std_deg[2], 0.2);
  EXPECT_EQ(with_v3.extrinsics_count, 1);  // extrinsics_t messages only
  ASSERT_EQ(lines.size(), 3u);
  const nlohmann::json j = nlohmann::json::parse(lines[2]);
  EXPECT_EQ(j["type"], "vcalib.extrinsics_v3_t");
  EXPECT_EQ(j["msg"]["filter"], "iekf");
  EXPECT_EQ(j["msg"]["std_deg"][1].get<double>(), 0.04);
  EXPECT_TRUE(j["msg"]["lever_arm_x_m"].is_null());
  EXPECT_EQ(j["msg"]["lever_arm_status"], "unknown");
  EXPECT_EQ(j["msg"]["covariance"].size(), 16u);
}

}  // namespace
}  // namespace vcalib::monitor

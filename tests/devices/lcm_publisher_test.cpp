// Tests of LcmPublisher over LCM's in-process (memq://) and log-file (file://) providers.
#include "vcalib/drivers/output/lcm_publisher.h"

#include <cerrno>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "test_paths.h"
#include "vcalib/drivers/output/lcm_messages.h"

namespace vcalib {
namespace {

TEST(LcmPublisher, DefaultChannelUpperCasesAndReplacesNonAlphanumerics) {
  EXPECT_EQ(defaultChannel("EXTRINSICS", "front"), "VCALIB_EXTRINSICS_FRONT");
  EXPECT_EQ(defaultChannel("STATUS", "rear-left cam.2"), "VCALIB_STATUS_REAR_LEFT_CAM_2");
}

// Subscribes through LCM's C API: GCC 12's UBSan reports a false "invalid vptr" inside
// lcm-cpp-impl.hpp's member-function subscription callback (pointer-to-member call), which
// would abort the sanitizer build.
struct Received {
  std::vector<std::string> channels;
  std::vector<extrinsics_t> extrinsics;
  std::vector<extrinsics_v2_t> extrinsics_v2;
  std::vector<extrinsics_v3_t> extrinsics_v3;
  std::vector<status_t> status;
  static void onMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
    auto* self = static_cast<Received*>(user);
    self->channels.emplace_back(channel);
    const int size = static_cast<int>(rbuf->data_size);
    if (self->channels.back().find("EXTRINSICS3") != std::string::npos) {
      extrinsics_v3_t m;
      if (m.decode(rbuf->data, 0, size) == size) self->extrinsics_v3.push_back(m);
    } else if (self->channels.back().find("EXTRINSICS2") != std::string::npos) {
      extrinsics_v2_t m;
      if (m.decode(rbuf->data, 0, size) == size) self->extrinsics_v2.push_back(m);
    } else if (self->channels.back().find("EXTRINSICS") != std::string::npos) {
      extrinsics_t m;
      if (m.decode(rbuf->data, 0, size) == size) self->extrinsics.push_back(m);
    } else {
      status_t m;
      if (m.decode(rbuf->data, 0, size) == size) self->status.push_back(m);
    }
  }
};

// GIVEN a memq:// publisher WHEN it publishes THEN an in-process subscriber decodes the messages,
// every extrinsics version on its own channel with the same shared fields.
TEST(LcmPublisher, MemqPublishesDecodableMessages) {
  LcmPublisher pub("memq://", {"VCALIB_EXTRINSICS_T", "VCALIB_STATUS_T", "VCALIB_EXTRINSICS2_T",
                               "VCALIB_EXTRINSICS3_T"});
  EXPECT_EQ(pub.publishStatus(status_t{}), -ENOTCONN);
  std::string why;
  ASSERT_TRUE(pub.open(&why)) << why;
  ASSERT_NE(pub.handle(), nullptr);
  Received rx;
  lcm_t* raw = pub.handle()->getUnderlyingLCM();
  ASSERT_NE(lcm_subscribe(raw, "VCALIB_.*_T", &Received::onMessage, &rx), nullptr);

  Calibration c;
  c.t_ns = 42'000;
  c.status = CalibrationStatus::kCalibrating;
  c.rejections = {{"too_few_matches", 5}};
  c.lever_arm.status = ObservedStatus::kKnown;
  c.lever_arm.x_m = 1.7;
  c.height_m = 1.4;
  c.std_deg = {0.1, 0.2, 0.3};
  c.height_std_m = 0.01;
  c.covariance = Eigen::Vector4d(0.01, 0.04, 0.09, 1e-4).asDiagonal();
  ExtrinsicsExtras extras;
  extras.camera = "t";
  extras.frames = 77;
  extras.filter = "iekf";
  HealthReport h;
  h.camera = "t";
  h.camera_state = SourceState::kStreaming;
  ASSERT_EQ(pub.publishStatus(toStatusMessage(h)), 0);
  ASSERT_EQ(pub.publishCalibration(c, extras), 0);
  for (int i = 0; i < 4; ++i) ASSERT_GE(pub.handle()->handleTimeout(1000), 1);

  ASSERT_EQ(rx.channels.size(), 4u);
  EXPECT_EQ(rx.channels[0], "VCALIB_STATUS_T");
  EXPECT_EQ(rx.channels[1], "VCALIB_EXTRINSICS_T");
  EXPECT_EQ(rx.channels[2], "VCALIB_EXTRINSICS2_T");
  EXPECT_EQ(rx.channels[3], "VCALIB_EXTRINSICS3_T");
  ASSERT_EQ(rx.status.size(), 1u);
  EXPECT_EQ(rx.status[0].camera_state, "streaming");
  ASSERT_EQ(rx.extrinsics.size(), 1u);
  EXPECT_EQ(rx.extrinsics[0].utime, 42);
  EXPECT_EQ(rx.extrinsics[0].frames, 77);
  EXPECT_EQ(rx.extrinsics[0].status, +extrinsics_t::STATUS_CALIBRATING);
  ASSERT_EQ(rx.extrinsics[0].num_rejections, 1);
  EXPECT_EQ(rx.extrinsics[0].rejection_reason[0], "too_few_matches");
  EXPECT_EQ(rx.extrinsics[0].rejection_count[0], 5);
  ASSERT_EQ(rx.extrinsics_v2.size(), 1u);
  EXPECT_EQ(rx.extrinsics_v2[0].utime, 42);
  EXPECT_EQ(rx.extrinsics_v2[0].frames, 77);
  EXPECT_EQ(rx.extrinsics_v2[0].lever_arm_status, +extrinsics_v2_t::OBSERVED_KNOWN);
  EXPECT_DOUBLE_EQ(rx.extrinsics_v2[0].lever_arm_x_m, 1.7);
  ASSERT_EQ(rx.extrinsics_v2[0].num_rejections, 1);
  ASSERT_EQ(rx.extrinsics_v3.size(), 1u);
  const extrinsics_v3_t& v3 = rx.extrinsics_v3[0];
  EXPECT_EQ(v3.utime, 42);
  EXPECT_EQ(v3.frames, 77);
  EXPECT_DOUBLE_EQ(v3.lever_arm_x_m, 1.7);
  ASSERT_EQ(v3.num_rejections, 1);
  EXPECT_EQ(v3.filter, "iekf");
  EXPECT_TRUE(v3.std_valid);
  EXPECT_DOUBLE_EQ(v3.std_deg[2], 0.3);
  EXPECT_DOUBLE_EQ(v3.height_std_m, 0.01);
  EXPECT_DOUBLE_EQ(v3.covariance[15], 1e-4);
  EXPECT_EQ(pub.publishErrors(), 0);
}

TEST(LcmPublisher, RefusesInconsistentRejectionArrays) {
  LcmPublisher pub("memq://", {"A", "B", "C", "D"});
  ASSERT_TRUE(pub.open(nullptr));
  extrinsics_t m;
  m.num_rejections = 2;
  m.rejection_reason = {"x"};
  m.rejection_count = {1};
  EXPECT_EQ(pub.publishExtrinsics(m), -EINVAL);
  extrinsics_v2_t m2;
  m2.num_rejections = 1;
  EXPECT_EQ(pub.publishExtrinsicsV2(m2), -EINVAL);
  extrinsics_v3_t m3;
  m3.num_rejections = 1;
  EXPECT_EQ(pub.publishExtrinsicsV3(m3), -EINVAL);
}

// GIVEN a file:// publisher WHEN it publishes and closes THEN lcm::LogFile reads the messages back.
TEST(LcmPublisher, FileProviderWritesAReadableLog) {
  const std::string path = test::scratchDir() + "/out.lcm";
  {
    LcmPublisher pub("file://" + path + "?mode=w", {"EXT", "STAT", "EXT2", "EXT3"});
    std::string why;
    ASSERT_TRUE(pub.open(&why)) << why;
    for (int i = 0; i < 3; ++i) {
      HealthReport h;
      h.t_ns = (i + 1) * 1'000'000'000LL;
      h.frames_received = 10 * i;
      ASSERT_EQ(pub.publishStatus(toStatusMessage(h)), 0);
    }
    Calibration c;
    c.height_m = 1.5;
    ASSERT_EQ(pub.publishExtrinsics(toExtrinsicsMessage(c, {})), 0);
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  int statuses = 0, extrinsics = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == "STAT") {
      status_t m;
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      EXPECT_EQ(m.utime, (statuses + 1) * 1'000'000LL);
      EXPECT_EQ(m.frames_received, 10 * statuses);
      ++statuses;
    } else {
      ASSERT_EQ(ev->channel, "EXT");
      extrinsics_t m;
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      EXPECT_TRUE(m.height_valid);
      EXPECT_DOUBLE_EQ(m.height_m, 1.5);
      ++extrinsics;
    }
  }
  EXPECT_EQ(statuses, 3);
  EXPECT_EQ(extrinsics, 1);
}

TEST(LcmPublisher, FileInMissingFolderFailsNamingTheUrl) {
  const std::string url = "file://" + test::scratchDir() + "/no/such/dir/out.lcm?mode=w";
  LcmPublisher pub(url, {"EXT", "STAT", "EXT2", "EXT3"});
  std::string why;
  EXPECT_FALSE(pub.open(&why));
  EXPECT_NE(why.find(url), std::string::npos) << why;
  EXPECT_EQ(pub.state(), LcmPublisher::State::kClosed);
  EXPECT_EQ(pub.publishStatus(status_t{}), -ENOTCONN);
}

TEST(LcmPublisher, UdpmFailureExplainsTheMulticastRouteFix) {
  const std::string msg = lcmCreateFailureMessage("");
  EXPECT_NE(msg.find("multicast"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ip route add 239.0.0.0/8 dev lo"), std::string::npos) << msg;
  EXPECT_NE(msg.find("memq://"), std::string::npos) << msg;
  EXPECT_NE(msg.find("file://"), std::string::npos) << msg;
  // A udpm URL that cannot start (unparsable group address; nothing is sent).
  LcmPublisher pub("udpm://not-an-address:7667?ttl=0", {"EXT", "STAT", "EXT2", "EXT3"});
  std::string why;
  ASSERT_FALSE(pub.open(&why));
  EXPECT_NE(why.find("ip route add 239.0.0.0/8 dev lo"), std::string::npos) << why;
  EXPECT_NE(why.find("udpm://not-an-address:7667?ttl=0"), std::string::npos) << why;
}

TEST(LcmPublisher, RejectsEmptyOrEqualChannelsNamingThem) {
  std::string why;
  EXPECT_FALSE(LcmPublisher("memq://", {"", "S", "E2", "E3"}).open(&why));
  EXPECT_NE(why.find("'extrinsics_channel' is empty"), std::string::npos) << why;
  EXPECT_FALSE(LcmPublisher("memq://", {"E", "S", "E2", ""}).open(&why));
  EXPECT_NE(why.find("'extrinsics_v3_channel' is empty"), std::string::npos) << why;
  EXPECT_FALSE(LcmPublisher("memq://", {"X", "X", "E2", "E3"}).open(&why));
  EXPECT_NE(why.find("'extrinsics_channel' and 'status_channel' must differ (both are 'X')"),
            std::string::npos)
      << why;
  EXPECT_FALSE(LcmPublisher("memq://", {"E", "S", "E2", "S"}).open(&why));
  EXPECT_NE(why.find("'status_channel' and 'extrinsics_v3_channel' must differ"), std::string::npos)
      << why;
  EXPECT_TRUE(LcmPublisher("memq://", {"E", "S", "E2", "E3"}).open(&why)) << why;
}

TEST(LcmChannels, DefaultsToTheCameraChannelsWhereEmpty) {
  LcmChannels c;
  c.status = "MY_STATUS";
  c = c.withDefaults("front left");
  EXPECT_EQ(c.extrinsics, "VCALIB_EXTRINSICS_FRONT_LEFT");
  EXPECT_EQ(c.status, "MY_STATUS");
  EXPECT_EQ(c.extrinsics_v2, "VCALIB_EXTRINSICS2_FRONT_LEFT");
  EXPECT_EQ(c.extrinsics_v3, "VCALIB_EXTRINSICS3_FRONT_LEFT");
  EXPECT_EQ(c.problem(), "");
}

}  // namespace
}  // namespace vcalib

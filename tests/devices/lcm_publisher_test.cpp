// Tests of LcmPublisher over LCM's in-process (memq://) and log-file (file://) providers.
#include "drivers/output/lcm_publisher.h"

#include <cerrno>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "drivers/output/lcm_messages.h"
#include "test_paths.h"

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
  std::vector<status_t> status;
  static void onMessage(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
    auto* self = static_cast<Received*>(user);
    self->channels.emplace_back(channel);
    const int size = static_cast<int>(rbuf->data_size);
    if (self->channels.back().find("EXTRINSICS2") != std::string::npos) {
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

// GIVEN a memq:// publisher WHEN it publishes THEN an in-process subscriber decodes the messages.
TEST(LcmPublisher, MemqPublishesDecodableMessages) {
  LcmPublisher pub("memq://", "VCALIB_EXTRINSICS_T", "VCALIB_STATUS_T", "VCALIB_EXTRINSICS2_T");
  EXPECT_EQ(pub.publishStatus(status_t{}), -ENOTCONN);
  std::string why;
  ASSERT_TRUE(pub.open(&why)) << why;
  ASSERT_NE(pub.handle(), nullptr);
  Received rx;
  lcm_t* raw = pub.handle()->getUnderlyingLCM();
  ASSERT_NE(lcm_subscribe(raw, "VCALIB_EXTRINSICS_T", &Received::onMessage, &rx), nullptr);
  ASSERT_NE(lcm_subscribe(raw, "VCALIB_STATUS_T", &Received::onMessage, &rx), nullptr);
  ASSERT_NE(lcm_subscribe(raw, "VCALIB_EXTRINSICS2_T", &Received::onMessage, &rx), nullptr);

  Calibration c;
  c.t_ns = 42'000;
  c.status = CalibrationStatus::kCalibrating;
  c.rejections = {{"too_few_matches", 5}};
  ExtrinsicsExtras extras;
  extras.camera = "t";
  extras.frames = 77;
  ASSERT_EQ(pub.publishExtrinsics(toExtrinsicsMessage(c, extras)), 0);
  HealthReport h;
  h.camera = "t";
  h.camera_state = SourceState::kStreaming;
  ASSERT_EQ(pub.publishStatus(toStatusMessage(h)), 0);
  c.lever_arm.status = ObservedStatus::kKnown;
  c.lever_arm.x_m = 1.7;
  ASSERT_EQ(pub.publishExtrinsicsV2(toExtrinsicsV2Message(c, extras)), 0);
  for (int i = 0; i < 3; ++i) ASSERT_GE(pub.handle()->handleTimeout(1000), 1);

  ASSERT_EQ(rx.extrinsics_v2.size(), 1u);
  EXPECT_EQ(rx.channels[2], "VCALIB_EXTRINSICS2_T");
  EXPECT_EQ(rx.extrinsics_v2[0].utime, 42);
  EXPECT_EQ(rx.extrinsics_v2[0].frames, 77);
  EXPECT_EQ(rx.extrinsics_v2[0].lever_arm_status, +extrinsics_v2_t::OBSERVED_KNOWN);
  EXPECT_DOUBLE_EQ(rx.extrinsics_v2[0].lever_arm_x_m, 1.7);
  ASSERT_EQ(rx.extrinsics_v2[0].num_rejections, 1);
  ASSERT_EQ(rx.extrinsics.size(), 1u);
  ASSERT_EQ(rx.status.size(), 1u);
  EXPECT_EQ(rx.channels[0], "VCALIB_EXTRINSICS_T");
  EXPECT_EQ(rx.extrinsics[0].utime, 42);
  EXPECT_EQ(rx.extrinsics[0].frames, 77);
  EXPECT_EQ(rx.extrinsics[0].status, +extrinsics_t::STATUS_CALIBRATING);
  ASSERT_EQ(rx.extrinsics[0].num_rejections, 1);
  EXPECT_EQ(rx.extrinsics[0].rejection_reason[0], "too_few_matches");
  EXPECT_EQ(rx.extrinsics[0].rejection_count[0], 5);
  EXPECT_EQ(rx.status[0].camera_state, "streaming");
  EXPECT_EQ(pub.publishErrors(), 0);
}

TEST(LcmPublisher, RefusesInconsistentRejectionArrays) {
  LcmPublisher pub("memq://", "A", "B", "C");
  ASSERT_TRUE(pub.open(nullptr));
  extrinsics_t m;
  m.num_rejections = 2;
  m.rejection_reason = {"x"};
  m.rejection_count = {1};
  EXPECT_EQ(pub.publishExtrinsics(m), -EINVAL);
  extrinsics_v2_t m2;
  m2.num_rejections = 1;
  EXPECT_EQ(pub.publishExtrinsicsV2(m2), -EINVAL);
}

// GIVEN a file:// publisher WHEN it publishes and closes THEN lcm::LogFile reads the messages back.
TEST(LcmPublisher, FileProviderWritesAReadableLog) {
  const std::string path = test::scratchDir() + "/out.lcm";
  {
    LcmPublisher pub("file://" + path + "?mode=w", "EXT", "STAT", "EXT2");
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
  LcmPublisher pub(url, "EXT", "STAT", "EXT2");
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
  LcmPublisher pub("udpm://not-an-address:7667?ttl=0", "EXT", "STAT", "EXT2");
  std::string why;
  ASSERT_FALSE(pub.open(&why));
  EXPECT_NE(why.find("ip route add 239.0.0.0/8 dev lo"), std::string::npos) << why;
  EXPECT_NE(why.find("udpm://not-an-address:7667?ttl=0"), std::string::npos) << why;
}

TEST(LcmPublisher, RejectsEmptyOrEqualChannels) {
  std::string why;
  EXPECT_FALSE(LcmPublisher("memq://", "", "S", "E2").open(&why));
  EXPECT_NE(why.find("channel"), std::string::npos);
  EXPECT_FALSE(LcmPublisher("memq://", "E", "S", "").open(&why));
  EXPECT_NE(why.find("channel"), std::string::npos);
  EXPECT_FALSE(LcmPublisher("memq://", "X", "X", "E2").open(&why));
  EXPECT_NE(why.find("'X'"), std::string::npos);
  EXPECT_FALSE(LcmPublisher("memq://", "E", "S", "E").open(&why));
  EXPECT_NE(why.find("must differ"), std::string::npos);
  EXPECT_FALSE(LcmPublisher("memq://", "E", "S", "S").open(&why));
  EXPECT_NE(why.find("must differ"), std::string::npos);
}

}  // namespace
}  // namespace vcalib

namespace vcalib {
namespace {

TEST(LcmOutputOptions, DefaultsToTheCameraChannelsAndChecksTheUrl) {
  LcmOutputOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why)) << why;
  LcmPublisher pub(o, "front left");
  EXPECT_EQ(pub.url(), "");
  EXPECT_EQ(pub.extrinsicsChannel(), "VCALIB_EXTRINSICS_FRONT_LEFT");
  EXPECT_EQ(pub.statusChannel(), "VCALIB_STATUS_FRONT_LEFT");
  EXPECT_EQ(pub.extrinsicsV2Channel(), "VCALIB_EXTRINSICS2_FRONT_LEFT");
  o.status_channel = "MY_STATUS";
  EXPECT_EQ(LcmPublisher(o, "x").statusChannel(), "MY_STATUS");
  o.url = "tcp://nowhere";
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("'url'"), std::string::npos) << why;
  o.url = "memq://";
  o.extrinsics_channel = "MY_STATUS";
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("status_channel"), std::string::npos) << why;
  o.extrinsics_channel = "";
  o.extrinsics_v2_channel = "MY_STATUS";
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("extrinsics_v2_channel"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib

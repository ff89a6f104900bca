// Tests of GPIO line configuration, the error path without a chip, and the trigger schedule.
#include "vcalib/drivers/output/gpio_lines.h"

#include <cerrno>

#include <gtest/gtest.h>

namespace vcalib {
namespace {

TEST(GpioLineConfig, ValidatesLineAndConsumer) {
  GpioLineConfig c;
  std::string why;
  EXPECT_TRUE(c.isValid(&why)) << "an unused line (no chip) is valid";
  EXPECT_FALSE(c.enabled());
  c.chip = "gpiochip0";
  EXPECT_FALSE(c.isValid(&why));
  EXPECT_NE(why.find("gpiochip0"), std::string::npos) << why;
  EXPECT_NE(why.find("line"), std::string::npos) << why;
  c.line_offset = 3;
  EXPECT_TRUE(c.isValid(&why)) << why;
  EXPECT_EQ(c.describe(), "gpiochip0 line 3");
  c.line_name = "CAL_OK";
  EXPECT_EQ(c.describe(), "gpiochip0 line 'CAL_OK'");
  c.consumer.clear();
  EXPECT_FALSE(c.isValid(&why));
  EXPECT_NE(why.find("consumer"), std::string::npos) << why;
}

// GIVEN no such chip WHEN the line is opened THEN it fails cleanly naming the chip and the line.
TEST(GpioOutputLine, MissingChipIsAClearError) {
  GpioLineConfig c;
  c.chip = "vcalib-test-no-such-chip";
  c.line_name = "CAL_OK";
  GpioOutputLine line(c, "calibrated");
  std::string why;
  const int rc = line.open(false, &why);
  EXPECT_LT(rc, 0);
  EXPECT_NE(why.find("vcalib-test-no-such-chip"), std::string::npos) << why;
  EXPECT_NE(why.find("CAL_OK"), std::string::npos) << why;
  EXPECT_NE(why.find("calibrated"), std::string::npos) << why;
  EXPECT_EQ(line.state(), GpioOutputLine::State::kClosed);
  EXPECT_EQ(line.set(true), -ENOTCONN);
  EXPECT_FALSE(line.active());
}

TEST(GpioOutputLine, InvalidConfigIsRefusedBeforeTouchingHardware) {
  GpioLineConfig c;
  c.chip = "gpiochip0";  // no line
  GpioOutputLine line(c, "drift_alarm");
  std::string why;
  EXPECT_EQ(line.open(false, &why), -EINVAL);
  EXPECT_NE(why.find("drift_alarm"), std::string::npos) << why;
}

TEST(PulseSchedule, LevelsAndEdgesFollowTheGrid) {
  PulseSchedule s{/*period_ns=*/100, /*width_ns=*/10, /*phase_ns=*/1000};
  EXPECT_FALSE(s.levelAt(999));
  EXPECT_TRUE(s.levelAt(1000));
  EXPECT_TRUE(s.levelAt(1009));
  EXPECT_FALSE(s.levelAt(1010));
  EXPECT_FALSE(s.levelAt(1099));
  EXPECT_TRUE(s.levelAt(1100));
  EXPECT_EQ(s.nextEdgeNs(0), 1000);
  EXPECT_EQ(s.nextEdgeNs(1000), 1010);
  EXPECT_EQ(s.nextEdgeNs(1010), 1100);
  EXPECT_EQ(s.nextEdgeNs(1550), 1600);
  EXPECT_EQ(s.nextEdgeNs(1605), 1610);
  // Far in the future the grid has not drifted.
  EXPECT_TRUE(s.levelAt(1000 + 100 * 1'000'000));
  EXPECT_EQ(s.nextEdgeNs(1000 + 100 * 1'000'000 + 50), 1000 + 100 * 1'000'001);
}

TEST(CameraTrigger, OptionsNeedAPulseShorterThanAPeriod) {
  CameraTrigger::Options o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why)) << why;
  o.fps = 0;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("fps"), std::string::npos);
  o.fps = 100;
  o.pulse_width_us = 10'000;  // = the period
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("pulse_width_us"), std::string::npos);
}

TEST(CameraTrigger, MissingChipFailsAndTickReportsNotConnected) {
  GpioLineConfig c;
  c.chip = "vcalib-test-no-such-chip";
  c.line_offset = 0;
  CameraTrigger trigger(c, {});
  std::string why;
  EXPECT_LT(trigger.open(0, &why), 0);
  EXPECT_NE(why.find("vcalib-test-no-such-chip"), std::string::npos) << why;
  EXPECT_EQ(trigger.schedule().period_ns, 33'333'333);
  EXPECT_EQ(trigger.schedule().width_ns, 1'000'000);
  EXPECT_EQ(trigger.tick(0), -ENOTCONN);
  EXPECT_EQ(trigger.pulses(), 0);
}

}  // namespace
}  // namespace vcalib

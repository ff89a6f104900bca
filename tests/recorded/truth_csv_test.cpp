// Tests of the truth CSV reader: columns by name and each named error.
#include "vcalib/drivers/recorded/truth_csv.h"

#include <gtest/gtest.h>

namespace vcalib::recorded {
namespace {

const std::string kHeader = "t,yaw_deg,pitch_deg,roll_deg,height_m,speed_m_s,yaw_rate_rad_s\n";

TEST(TruthCsv, ReadsRows) {
  std::vector<MountingTruthSample> s;
  std::string why;
  ASSERT_TRUE(
      parseTruthCsv(kHeader + "1700000000.050000000,0.5,5,-0.25,1.4,15,0.01\n", "t.csv", &s, &why))
      << why;
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].t_ns, 1700000000050000000LL);
  EXPECT_DOUBLE_EQ(s[0].mount.yaw_deg, 0.5);
  EXPECT_DOUBLE_EQ(s[0].mount.pitch_deg, 5);
  EXPECT_DOUBLE_EQ(s[0].mount.roll_deg, -0.25);
  EXPECT_DOUBLE_EQ(s[0].height_m, 1.4);
  EXPECT_DOUBLE_EQ(s[0].speed_m_s, 15);
  EXPECT_DOUBLE_EQ(s[0].yaw_rate_rad_s, 0.01);
}

TEST(TruthCsv, ErrorsNameTheLineAndColumn) {
  const std::pair<std::string, std::string> cases[] = {
      {"", "t.csv: no header line"},
      {kHeader, "t.csv: no data rows after the header"},
      {"t,yaw_deg\n0,1\n", "t.csv:1: header has no column pitch_deg"},
      {kHeader + "0,1,2,3,4,5\n", "t.csv:2: 6 fields, the header has 7"},
      {kHeader + "x,1,2,3,4,5,6\n", "t.csv:2: column t: timestamp 'x' is not a decimal"},
      {kHeader + "0,1,2,3,high,5,6\n", "t.csv:2: column height_m: 'high' is not a finite number"},
      {kHeader + "1,1,2,3,4,5,6\n0.5,1,2,3,4,5,6\n", "t.csv:3: time 0.500000000 s is not after"},
  };
  for (const auto& [text, expected] : cases) {
    std::vector<MountingTruthSample> s;
    std::string why;
    EXPECT_FALSE(parseTruthCsv(text, "t.csv", &s, &why)) << text;
    EXPECT_EQ(why.rfind(expected, 0), 0u) << "got: " << why;
  }
}

}  // namespace
}  // namespace vcalib::recorded

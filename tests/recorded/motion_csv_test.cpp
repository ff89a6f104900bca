// Tests of the motion CSV reader: columns by name, exact times, and each named error.
#include "vcalib/drivers/recorded/motion_csv.h"

#include <fstream>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

TEST(MotionCsv, ReadsColumnsByNameWithExactTimes) {
  std::vector<VehicleSample> s;
  std::string why;
  ASSERT_TRUE(
      parseMotionCsv("# drive 1\nyaw_rate_rad_s,t,extra,speed_m_s\r\n"
                     "0.01,1317354456.123456789,x,15.5\n-0.02, 1317354456.2 ,y, 16\n\n",
                     "m.csv", &s, &why))
      << why;
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].t_ns, 1317354456123456789LL);
  EXPECT_DOUBLE_EQ(s[0].speed_m_s, 15.5);
  EXPECT_DOUBLE_EQ(s[0].yaw_rate_rad_s, 0.01);
  EXPECT_TRUE(s[0].has_speed);
  EXPECT_TRUE(s[0].has_yaw_rate);
  EXPECT_EQ(s[1].t_ns, 1317354456200000000LL);
  EXPECT_DOUBLE_EQ(s[1].yaw_rate_rad_s, -0.02);
}

TEST(MotionCsv, SkipsAUtf8ByteOrderMark) {
  std::vector<VehicleSample> s;
  std::string why;
  ASSERT_TRUE(parseMotionCsv("\xEF\xBB\xBFt,speed_m_s,yaw_rate_rad_s\n0,1,0\n", "m.csv", &s, &why))
      << why;
  EXPECT_EQ(s.size(), 1u);
}

TEST(MotionCsv, IntegerNanosecondColumn) {
  std::vector<VehicleSample> s;
  std::string why;
  ASSERT_TRUE(parseMotionCsv("t_ns,speed_m_s,yaw_rate_rad_s\n5,1,0\n20000000000,2,0.5\n", "m.csv",
                             &s, &why))
      << why;
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].t_ns, 5);
  EXPECT_EQ(s[1].t_ns, 20000000000LL);
}

TEST(MotionCsv, ErrorsNameTheFileLineAndColumn) {
  const std::string h = "t,speed_m_s,yaw_rate_rad_s\n";
  const std::pair<std::string, std::string> cases[] = {
      {"", "m.csv: no header line"},
      {"# only a comment\n", "m.csv: no header line"},
      {h, "m.csv: no data rows after the header"},
      {"time,speed_m_s,yaw_rate_rad_s\n0,1,0\n", "m.csv:1: header has no time column"},
      {"t,speed,yaw_rate_rad_s\n0,1,0\n", "m.csv:1: header has no column speed_m_s"},
      {"t,speed_m_s\n0,1\n", "m.csv:1: header has no column yaw_rate_rad_s"},
      {"t,t_ns,speed_m_s,yaw_rate_rad_s\n", "m.csv:1: column 't_ns' appears twice"},
      {h + "0,1,0\n0.1,1\n", "m.csv:3: 2 fields, the header has 3"},
      {h + "0,1,0\n\n0.2,1,0\n", "m.csv:3: empty line between rows"},
      {h + "abc,1,0\n", "m.csv:2: column t: 'abc' is not a time"},
      {h + "0,,0\n", "m.csv:2: column speed_m_s: '' is not a finite number"},
      {h + "0,1,nan\n", "m.csv:2: column yaw_rate_rad_s: 'nan' is not a finite number"},
      {h + "0.5,1,0\n0.5,1,0\n",
       "m.csv:3: time 0.500000000 s is not after the previous row's 0.500000000 s"},
      {"t_ns,speed_m_s,yaw_rate_rad_s\n1.5,1,0\n", "m.csv:2: column t_ns: '1.5' is not a time"},
  };
  for (const auto& [text, expected] : cases) {
    std::vector<VehicleSample> s;
    std::string why;
    EXPECT_FALSE(parseMotionCsv(text, "m.csv", &s, &why)) << text;
    EXPECT_EQ(why.rfind(expected, 0), 0u) << "got: " << why;
  }
}

TEST(MotionCsv, ReadsFromDisk) {
  const std::string path = test::scratchDir() + "/motion.csv";
  std::vector<VehicleSample> s;
  std::string why;
  EXPECT_FALSE(readMotionCsv(path, &s, &why));
  EXPECT_EQ(why.rfind(path + ": cannot open", 0), 0u) << why;
  std::ofstream(path) << "t,speed_m_s,yaw_rate_rad_s\n0,10,0\n0.02,10.5,0.001\n";
  ASSERT_TRUE(readMotionCsv(path, &s, &why)) << why;
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].t_ns, 20000000);
  EXPECT_DOUBLE_EQ(s[1].speed_m_s, 10.5);
}

}  // namespace
}  // namespace vcalib::recorded

// Tests of the timestamp-file parser: both formats, exactness to the ns, and every error.
#include "vcalib/drivers/recorded/timestamps.h"

#include <fstream>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace vcalib::recorded {
namespace {

int64_t ns(std::string_view text) {
  int64_t t = -12345;
  std::string why;
  EXPECT_TRUE(parseDecimalSecondsNs(text, &t, &why)) << text << ": " << why;
  return t;
}

std::string decimalError(std::string_view text) {
  int64_t t = 0;
  std::string why;
  EXPECT_FALSE(parseDecimalSecondsNs(text, &t, &why)) << text;
  return why;
}

TEST(DecimalSeconds, ExactToTheNanosecond) {
  // A double cannot hold 1317354456.123456789 exactly (53 bits); the digits can.
  EXPECT_EQ(ns("1317354456.123456789"), 1317354456123456789LL);
  EXPECT_EQ(ns("0.1"), 100000000);
  EXPECT_EQ(ns("12"), 12000000000LL);
  EXPECT_EQ(ns("12."), 12000000000LL);
  EXPECT_EQ(ns(".5"), 500000000);
  EXPECT_EQ(ns("+3.000000001"), 3000000001LL);
  EXPECT_EQ(ns("-0.25"), -250000000);
  EXPECT_EQ(ns("0"), 0);
}

TEST(DecimalSeconds, ScientificNotationAsInKittiOdometryTimes) {
  EXPECT_EQ(ns("0.000000e+00"), 0);
  EXPECT_EQ(ns("1.036224e-01"), 103622400);
  EXPECT_EQ(ns("4.559857e+02"), 455985700000LL);
  EXPECT_EQ(ns("5E3"), 5000000000000LL);
  EXPECT_EQ(ns("1e-9"), 1);
  EXPECT_EQ(ns("1e-1000"), 0);
}

TEST(DecimalSeconds, DigitsBelowOneNanosecondRoundHalfUp) {
  EXPECT_EQ(ns("0.0000000014"), 1);
  EXPECT_EQ(ns("0.0000000015"), 2);
  EXPECT_EQ(ns("0.9999999999"), 1000000000);
  EXPECT_EQ(ns("-0.0000000015"), -2);
}

TEST(DecimalSeconds, RejectsWhatIsNotANumber) {
  for (const char* bad :
       {"", "-", ".", "e5", "1e", "1e+", "1.2.3", "12s", "0x10", "inf", "nan", "1 2", "--1", "1,5"})
    EXPECT_NE(decimalError(bad).find("not a decimal number"), std::string::npos) << bad;
}

TEST(DecimalSeconds, RejectsOutOfRange) {
  EXPECT_NE(decimalError("9223372037").find("out of range"), std::string::npos);
  EXPECT_NE(decimalError("1e300").find("out of range"), std::string::npos);
  EXPECT_NE(decimalError("1e99999").find("exponent out of range"), std::string::npos);
  EXPECT_EQ(ns("9223372036.854775807"), std::numeric_limits<int64_t>::max());
}

TEST(KittiDateTime, ConvertsToUtcNanoseconds) {
  int64_t t = 0;
  std::string why;
  // 2011-09-26 13:02:25 UTC = 1317042145 s since the epoch (date -u -d ... +%s).
  ASSERT_TRUE(parseKittiDateTimeNs("2011-09-26 13:02:25.964389445", &t, &why)) << why;
  EXPECT_EQ(t, 1317042145964389445LL);
  ASSERT_TRUE(parseKittiDateTimeNs("1970-01-01 00:00:00", &t, &why)) << why;
  EXPECT_EQ(t, 0);
  ASSERT_TRUE(parseKittiDateTimeNs("2000-02-29T23:59:59.5", &t, &why)) << why;
  EXPECT_EQ(t, 951868799500000000LL);
  // Rounding of a 10th fraction digit carries into the seconds.
  ASSERT_TRUE(parseKittiDateTimeNs("1970-01-01 00:00:00.9999999996", &t, &why)) << why;
  EXPECT_EQ(t, 1000000000);
}

TEST(KittiDateTime, RangeChecksEachField) {
  const std::pair<const char*, const char*> cases[] = {
      {"2011-13-01 00:00:00", "month"},       {"2011-00-01 00:00:00", "month"},
      {"2011-02-29 00:00:00", "day"},         {"2011-04-31 00:00:00", "day"},
      {"2011-01-01 24:00:00", "hour"},        {"2011-01-01 00:60:00", "minute"},
      {"2011-01-01 00:00:60", "second"},      {"1800-01-01 00:00:00", "year"},
      {"2011-01-01 00:00:00.", "not a date"}, {"2011-01-01 00:00:00.12a", "not a date"},
      {"2011-1-01 00:00:00.1", "not a date"}, {"2011-01-01_00:00:00", "not a date"},
      {"2011-01-01 00:00:0", "not a date"},   {"2011-01-01 00:00", "not a date"},
  };
  for (const auto& [text, expected] : cases) {
    int64_t t = 0;
    std::string why;
    EXPECT_FALSE(parseKittiDateTimeNs(text, &t, &why)) << text;
    EXPECT_NE(why.find(expected), std::string::npos) << text << " -> " << why;
  }
}

TEST(TimestampFile, ParsesBothFormatsWithCrLfAndTrailingBlankLines) {
  std::vector<int64_t> t;
  std::string why;
  ASSERT_TRUE(parseTimestampFile("0.0\r\n0.1\r\n  0.2  \n\n\n", "ts", &t, &why)) << why;
  EXPECT_EQ(t, (std::vector<int64_t>{0, 100000000, 200000000}));
  ASSERT_TRUE(parseTimestampFile("2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.074318552",
                                 "ts", &t, &why))
      << why;
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1] - t[0], 109929107);
}

TEST(TimestampFile, ErrorsNameTheFileAndLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"", "ts: no timestamps"},
      {"\n\n", "ts: no timestamps"},
      {"0.1\n\n0.2\n", "ts:2: empty line"},
      {"0.1\n0.3\nabc\n", "ts:3: timestamp 'abc' is not a decimal"},
      {"0.1\n0.1\n", "ts:2: timestamp 0.100000000 s is not after line 1 (0.100000000 s)"},
      {"0.2\n0.1\n", "ts:2: timestamp 0.100000000 s is not after line 1"},
      {"1.0\n2011-09-26 13:02:25.9\n", "ts:2: KITTI date-time, but line 1 is decimal seconds"},
      {"2011-09-26 13:02:25.9\n2011-02-30 13:02:25.9\n", "ts:2: timestamp '2011-02-30"},
  };
  for (const auto& [text, expected] : cases) {
    std::vector<int64_t> t;
    std::string why;
    EXPECT_FALSE(parseTimestampFile(text, "ts", &t, &why)) << text;
    EXPECT_EQ(why.rfind(expected, 0), 0u) << "got: " << why;
  }
}

TEST(TimestampFile, LongGarbageIsQuotedShort) {
  std::vector<int64_t> t;
  std::string why;
  EXPECT_FALSE(parseTimestampFile(std::string(5000, 'x') + "\n", "ts", &t, &why));
  EXPECT_LT(why.size(), 120u);
  EXPECT_NE(why.find("..."), std::string::npos);
}

TEST(TimestampFile, ReadsFromDiskAndReportsMissingFile) {
  const std::string path = test::scratchDir() + "/timestamps.txt";
  std::vector<int64_t> t;
  std::string why;
  EXPECT_FALSE(readTimestampFile(path, &t, &why));
  EXPECT_NE(why.find(path + ": cannot open"), std::string::npos) << why;
  std::ofstream(path) << "1.5\n2.5\n";
  ASSERT_TRUE(readTimestampFile(path, &t, &why)) << why;
  EXPECT_EQ(t, (std::vector<int64_t>{1500000000, 2500000000}));
}

TEST(FormatSeconds, PrintsNineFractionDigits) {
  EXPECT_EQ(formatSeconds(1500000000), "1.500000000");
  EXPECT_EQ(formatSeconds(-500000000), "-0.500000000");
  EXPECT_EQ(formatSeconds(std::numeric_limits<int64_t>::min()), "-9223372036.854775808");
}

}  // namespace
}  // namespace vcalib::recorded

// Tests of the candump -l log reader and writer: every frame kind and every malformed-line error.
#include <fstream>

#include <gtest/gtest.h>

#include "test_paths.h"
#include "vcalib/drivers/can/candump_log.h"

namespace vcalib {
namespace {

TEST(CandumpLine, ClassicFrame) {
  CanFrame f;
  std::string iface, why;
  ASSERT_TRUE(parseCandumpLine("(1436509052.249713) vcan0 044#2A366C2BBA", &f, &iface, &why))
      << why;
  EXPECT_EQ(f.t_ns, 1436509052249713000LL);
  EXPECT_EQ(iface, "vcan0");
  EXPECT_EQ(f.id, 0x044u);
  EXPECT_FALSE(f.extended);
  EXPECT_FALSE(f.fd);
  ASSERT_EQ(f.len, 5);
  EXPECT_EQ(f.data[0], 0x2A);
  EXPECT_EQ(f.data[4], 0xBA);
}

TEST(CandumpLine, ExtendedEmptyFdRemoteError) {
  CanFrame f;
  std::string iface, why;
  ASSERT_TRUE(parseCandumpLine("(0.000001) can1 18FF0A10#", &f, &iface, &why)) << why;
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FF0A10u);
  EXPECT_EQ(f.len, 0);
  EXPECT_EQ(f.t_ns, 1000);

  ASSERT_TRUE(parseCandumpLine("(1.5) can0 123##5" + std::string(24, 'A'), &f, &iface, &why))
      << why;
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.len, 12);
  EXPECT_EQ(f.data[11], 0xAA);
  EXPECT_EQ(f.t_ns, 1'500'000'000);

  ASSERT_TRUE(parseCandumpLine("(2.000000) can0 7FF#R", &f, &iface, &why)) << why;
  EXPECT_TRUE(f.remote);
  EXPECT_EQ(f.len, 0);
  ASSERT_TRUE(parseCandumpLine("(2.000000) can0 12345678#R3", &f, &iface, &why)) << why;
  EXPECT_TRUE(f.remote);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.len, 3);

  ASSERT_TRUE(parseCandumpLine("(3.000000) can0 20000040#0000000000000000", &f, &iface, &why))
      << why;
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, 0x40u);  // CAN_ERR_BUSOFF

  ASSERT_TRUE(parseCandumpLine("(3.000000) can0 123#1122334455667788_C T", &f, &iface, &why))
      << why;
  EXPECT_EQ(f.len, 8);
}

TEST(CandumpLine, FormatRoundTrips) {
  CanFrame a;
  a.t_ns = 1436509052249713000LL;
  a.id = 0x1ABCDEF0;
  a.extended = true;
  a.len = 3;
  a.data[0] = 1;
  a.data[2] = 0xFF;
  std::string line = formatCandumpLine(a, "can0");
  EXPECT_EQ(line, "(1436509052.249713) can0 1ABCDEF0#0100FF");
  CanFrame b;
  std::string iface;
  ASSERT_TRUE(parseCandumpLine(line, &b, &iface, nullptr));
  EXPECT_EQ(b.t_ns, a.t_ns);
  EXPECT_EQ(b.id, a.id);
  EXPECT_TRUE(b.extended);
  EXPECT_EQ(b.len, 3);
  EXPECT_EQ(b.data, a.data);

  CanFrame fd;
  fd.fd = true;
  fd.id = 0x10;
  fd.len = 16;
  fd.data[15] = 0x42;
  ASSERT_TRUE(parseCandumpLine(formatCandumpLine(fd, "x"), &b, &iface, nullptr));
  EXPECT_TRUE(b.fd);
  EXPECT_EQ(b.len, 16);
  EXPECT_EQ(b.data[15], 0x42);

  CanFrame rtr;
  rtr.remote = true;
  rtr.id = 0x10;
  rtr.len = 2;
  EXPECT_EQ(formatCandumpLine(rtr, "c"), "(0.000000) c 010#R2");
  CanFrame err;
  err.error = true;
  err.id = 0x40;
  err.len = 8;
  ASSERT_TRUE(parseCandumpLine(formatCandumpLine(err, "c"), &b, &iface, nullptr));
  EXPECT_TRUE(b.error);
  EXPECT_EQ(b.id, 0x40u);
}

struct BadLine {
  const char* line;
  int column;
  const char* fragment;
};

class CandumpBadLine : public ::testing::TestWithParam<BadLine> {};

TEST_P(CandumpBadLine, IsAnErrorNamingTheColumn) {
  CanFrame f;
  std::string iface, why;
  EXPECT_FALSE(parseCandumpLine(GetParam().line, &f, &iface, &why));
  EXPECT_NE(why.find("column " + std::to_string(GetParam().column) + ":"), std::string::npos)
      << why;
  EXPECT_NE(why.find(GetParam().fragment), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(
    AllPaths, CandumpBadLine,
    ::testing::Values(
        BadLine{"1.0) can0 123#00", 1, "expected '('"}, BadLine{"(.5) can0 123#00", 2, "seconds"},
        BadLine{"(9999999999.5) can0 123#00", 2, "too large"},
        BadLine{"(1234567890123.5) can0 123#00", 14, "too large"},
        BadLine{"(1,5) can0 123#00", 3, "expected '.'"}, BadLine{"(1.) can0 123#00", 4, "fraction"},
        BadLine{"(1.1234567890) can0 123#00", 13, "more than 9"},
        BadLine{"(1.5 can0 123#00", 5, "expected ')'"},
        BadLine{"(1.5)can0 123#00", 6, "blank after ')'"}, BadLine{"(1.5) ", 7, "interface name"},
        BadLine{"(1.5) can0 12#00", 12, "3 or 8 hex digits, has 2"},
        BadLine{"(1.5) can0 123456789#00", 20, "longer than 8"},
        BadLine{"(1.5) can0 800#00", 12, "above 7FF"},
        BadLine{"(1.5) can0 FFFFFFFF#00", 12, "error frame id"},
        BadLine{"(1.5) can0 123 00", 15, "expected '#'"},
        BadLine{"(1.5) can0 20000040##0", 21, "neither CAN FD nor remote"},
        BadLine{"(1.5) can0 20000040#R", 21, "neither CAN FD nor remote"},
        BadLine{"(1.5) can0 20000040#r0", 21, "neither CAN FD nor remote"},
        BadLine{"(1.5) can0 123##", 17, "flags digit"},
        BadLine{"(1.5) can0 123#R9", 17, "remote frame length"},
        BadLine{"(1.5) can0 123#001", 18, "odd number"},
        BadLine{"(1.5) can0 123#000000000000000000", 32, "more than 8"},
        BadLine{"(1.5) can0 123##00000000000000000000000", 40, "not a valid FD"},
        BadLine{"(1.5) can0 123#0000000000000000_3", 32, "DLC 9..F"},
        BadLine{"(1.5) can0 123#00 junk", 19, "unexpected 'j'"}));

TEST(CandumpReader, SkipsBlankLinesAndNamesTheBadLine) {
  std::string path = test::scratchDir() + "/log.txt";
  {
    std::ofstream out(path);
    out << "(1.000000) can0 0B4#0102\n\n   \n(1.010000) can0 0AA#03\r\n(1.02) can0 0AA#0\n"
        << "(1.030000) can0 0AA#04\n";
  }
  CandumpReader reader(path);
  std::string why, iface;
  ASSERT_TRUE(reader.open(&why)) << why;
  CanFrame f;
  ASSERT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kFrame) << why;
  EXPECT_EQ(f.id, 0xB4u);
  ASSERT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kFrame) << why;
  EXPECT_EQ(reader.lineNumber(), 4);
  EXPECT_EQ(f.data[0], 3);
  ASSERT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kError);
  EXPECT_NE(why.find(path + ":5: column"), std::string::npos) << why;
  ASSERT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kFrame) << why;
  EXPECT_EQ(f.data[0], 4);
  EXPECT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kEnd);
}

TEST(CandumpReader, MissingFileAndNotOpen) {
  CandumpReader reader("/nonexistent/log");
  std::string why, iface;
  CanFrame f;
  EXPECT_EQ(reader.next(&f, &iface, &why), CandumpReader::Result::kError);
  EXPECT_NE(why.find("not open"), std::string::npos);
  EXPECT_FALSE(reader.open(&why));
  EXPECT_NE(why.find("/nonexistent/log: cannot open"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib

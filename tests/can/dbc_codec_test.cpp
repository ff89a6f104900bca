// Bit-exact tests of the DBC signal codec against an independent bit-by-bit reference.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"

namespace vcalib {
namespace {

// Reference: the DBC definition, one bit at a time. Intel: signal bit i is payload bit
// start + i (payload bit b = byte b / 8, bit b % 8). Motorola: the MSB is at start; the next
// lower bit is one position lower in the byte, or bit 7 of the next byte after bit 0.
std::vector<int> referenceBitPositions(uint32_t start, uint32_t length, bool intel) {
  std::vector<int> pos;  // pos[i] = payload bit of signal bit i (i = 0 is the LSB)
  if (intel) {
    for (uint32_t i = 0; i < length; ++i) pos.push_back(static_cast<int>(start + i));
    return pos;
  }
  std::vector<int> msb_first;
  int b = static_cast<int>(start);
  for (uint32_t i = 0; i < length; ++i) {
    msb_first.push_back(b);
    b = (b % 8 == 0) ? b + 15 : b - 1;
  }
  return std::vector<int>(msb_first.rbegin(), msb_first.rend());
}

uint64_t referenceExtract(const std::vector<int>& pos, const uint8_t* data) {
  uint64_t v = 0;
  for (size_t i = 0; i < pos.size(); ++i)
    if ((data[pos[i] / 8] >> (pos[i] % 8)) & 1) v |= uint64_t{1} << i;
  return v;
}

DbcSignal makeSignal(uint32_t start, uint32_t length, bool intel, bool is_signed = false) {
  DbcSignal s;
  s.name = "S";
  s.start_bit = start;
  s.length = length;
  s.little_endian = intel;
  s.is_signed = is_signed;
  return s;
}

TEST(DbcCodec, EveryStartBitAndLengthRoundTripsBitExactly) {
  std::mt19937_64 rng(12345);
  constexpr size_t kBytes = 16;  // room for every start bit of an 8-byte frame plus overrun
  int cases = 0;
  for (int intel = 0; intel < 2; ++intel) {
    for (uint32_t start = 0; start < 64; ++start) {
      for (uint32_t length = 1; length <= 64; ++length) {
        std::vector<int> pos = referenceBitPositions(start, length, intel != 0);
        int max_bit = 0;
        for (int p : pos) max_bit = std::max(max_bit, p);
        if (max_bit >= static_cast<int>(kBytes * 8)) continue;
        DbcSignal s = makeSignal(start, length, intel != 0);
        ASSERT_EQ(signalBytesNeeded(s), static_cast<size_t>(max_bit / 8 + 1))
            << "start " << start << " length " << length << " intel " << intel;
        uint8_t data[kBytes];
        for (auto& b : data) b = static_cast<uint8_t>(rng());
        uint8_t before[kBytes];
        std::memcpy(before, data, kBytes);
        uint64_t raw = rng() & (length == 64 ? ~0ull : ((1ull << length) - 1));
        ASSERT_TRUE(insertRaw(s, raw, data, kBytes, nullptr));
        // The reference reads back raw, and no bit outside the signal changed.
        ASSERT_EQ(referenceExtract(pos, data), raw) << start << "/" << length << "/" << intel;
        for (int bit = 0; bit < static_cast<int>(kBytes * 8); ++bit) {
          if (std::find(pos.begin(), pos.end(), bit) != pos.end()) continue;
          ASSERT_EQ((data[bit / 8] >> (bit % 8)) & 1, (before[bit / 8] >> (bit % 8)) & 1)
              << "bit " << bit << " clobbered, start " << start << " length " << length;
        }
        // The code under test decodes random payloads like the reference.
        for (auto& b : data) b = static_cast<uint8_t>(rng());
        uint64_t got = 0;
        ASSERT_TRUE(extractRaw(s, data, kBytes, &got, nullptr));
        ASSERT_EQ(got, referenceExtract(pos, data)) << start << "/" << length << "/" << intel;
        ++cases;
      }
    }
  }
  EXPECT_GT(cases, 2 * 64 * 50);
}

TEST(DbcCodec, KnownPayloads) {
  // Toyota-style Motorola 16-bit at start 7: bytes 0..1 big endian.
  const uint8_t d[8] = {0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0};
  uint64_t raw = 0;
  ASSERT_TRUE(extractRaw(makeSignal(7, 16, false), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0x1234u);
  ASSERT_TRUE(extractRaw(makeSignal(0, 16, true), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0x3412u);
  ASSERT_TRUE(extractRaw(makeSignal(4, 8, true), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0x41u);  // high nibble of 0x12, low nibble of 0x34
  ASSERT_TRUE(extractRaw(makeSignal(3, 8, false), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0x23u);  // low nibble of 0x12, high nibble of 0x34
  ASSERT_TRUE(extractRaw(makeSignal(7, 64, false), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0x123456789ABCDEF0ull);
  ASSERT_TRUE(extractRaw(makeSignal(0, 64, true), d, 8, &raw, nullptr));
  EXPECT_EQ(raw, 0xF0DEBC9A78563412ull);
}

TEST(DbcCodec, SignedFactorOffset) {
  DbcSignal s = makeSignal(0, 12, true, true);
  s.factor = 0.5;
  s.offset = -10.0;
  EXPECT_DOUBLE_EQ(rawToPhysical(s, 0x7FF), 2047 * 0.5 - 10.0);
  EXPECT_DOUBLE_EQ(rawToPhysical(s, 0x800), -2048 * 0.5 - 10.0);
  EXPECT_DOUBLE_EQ(rawToPhysical(s, 0xFFF), -1 * 0.5 - 10.0);
  EXPECT_EQ(physicalToRaw(s, -10.5), 0xFFFu);
  EXPECT_EQ(physicalToRaw(s, 1e9), 0x7FFu);   // saturates
  EXPECT_EQ(physicalToRaw(s, -1e9), 0x800u);  // saturates
  DbcSignal u = makeSignal(8, 8, false);
  u.factor = 0.25;
  u.offset = 5.0;
  EXPECT_EQ(physicalToRaw(u, 5.0 + 0.25 * 37), 37u);
  EXPECT_EQ(physicalToRaw(u, 4.0), 0u);
  EXPECT_EQ(physicalToRaw(u, 1e6), 255u);
  EXPECT_DOUBLE_EQ(rawToPhysical(u, 200), 55.0);
  DbcSignal s64 = makeSignal(0, 64, true, true);
  EXPECT_DOUBLE_EQ(rawToPhysical(s64, ~0ull), -1.0);
  DbcSignal s1 = makeSignal(5, 1, true, true);
  EXPECT_DOUBLE_EQ(rawToPhysical(s1, 1), -1.0);
}

TEST(DbcCodec, FloatSignals) {
  DbcSignal f = makeSignal(0, 32, true);
  f.value_type = DbcValueType::kFloat32;
  uint8_t d[8] = {};
  ASSERT_TRUE(encodeSignal(f, -3.25, d, 8, nullptr));
  double v = 0;
  ASSERT_TRUE(decodeSignal(f, d, 8, &v, nullptr));
  EXPECT_DOUBLE_EQ(v, -3.25);
  DbcSignal g = makeSignal(0, 64, true);
  g.value_type = DbcValueType::kFloat64;
  ASSERT_TRUE(encodeSignal(g, 1.0 / 3.0, d, 8, nullptr));
  ASSERT_TRUE(decodeSignal(g, d, 8, &v, nullptr));
  EXPECT_EQ(v, 1.0 / 3.0);
}

TEST(DbcCodec, ShortFrameIsAnErrorNotAnOverread) {
  // The buffer is exactly as long as the frame claims, so ASan catches any over-read.
  std::vector<uint8_t> d(3, 0xFF);
  uint64_t raw = 0;
  std::string why;
  EXPECT_FALSE(extractRaw(makeSignal(24, 8, true), d.data(), d.size(), &raw, &why));
  EXPECT_NE(why.find("needs 4 bytes"), std::string::npos) << why;
  EXPECT_NE(why.find("has 3"), std::string::npos) << why;
  EXPECT_FALSE(extractRaw(makeSignal(23, 16, false), d.data(), d.size(), &raw, &why));
  EXPECT_FALSE(insertRaw(makeSignal(7, 32, false), 1, d.data(), d.size(), &why));
  EXPECT_TRUE(extractRaw(makeSignal(23, 8, false), d.data(), d.size(), &raw, &why));
  EXPECT_EQ(raw, 0xFFu);
}

TEST(DbcCodec, MultiplexedMessageDecodesOnlyActiveSignals) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(parseDbc(R"(
BO_ 100 MUX: 8 X
 SG_ SEL M : 0|4@1+ (1,0) [0|15] "" Y
 SG_ COMMON : 8|8@1+ (1,0) [0|255] "" Y
 SG_ A m0 : 16|8@1+ (1,0) [0|255] "" Y
 SG_ B m1 : 16|8@1+ (2,0) [0|255] "" Y
 SG_ C m1 : 24|8@1- (1,0) [0|255] "" Y
)",
                       "mux.dbc", &dbc, &diags));
  const DbcMessage& m = dbc.messages.at(0);
  uint8_t d[8] = {0x01, 0x07, 0x05, 0xFE, 0, 0, 0, 0};
  std::vector<DecodedSignal> out;
  ASSERT_TRUE(decodeMessage(m, d, 8, &out, nullptr));
  std::map<std::string, double> got;
  for (const auto& s : out) got[s.signal->name] = s.value;
  EXPECT_EQ(got.size(), 4u);
  EXPECT_DOUBLE_EQ(got["SEL"], 1.0);
  EXPECT_DOUBLE_EQ(got["COMMON"], 7.0);
  EXPECT_DOUBLE_EQ(got["B"], 10.0);
  EXPECT_DOUBLE_EQ(got["C"], -2.0);
  EXPECT_EQ(got.count("A"), 0u);
  d[0] = 0x00;
  ASSERT_TRUE(decodeMessage(m, d, 8, &out, nullptr));
  got.clear();
  for (const auto& s : out) got[s.signal->name] = s.value;
  EXPECT_EQ(got.size(), 3u);
  EXPECT_DOUBLE_EQ(got["A"], 5.0);
  d[0] = 0x02;  // selects nothing
  ASSERT_TRUE(decodeMessage(m, d, 8, &out, nullptr));
  EXPECT_EQ(out.size(), 2u);
  std::string why;
  d[0] = 0x01;
  EXPECT_FALSE(decodeMessage(m, d, 3, &out, &why));
  EXPECT_NE(why.find("MUX"), std::string::npos) << why;
  EXPECT_NE(why.find("signal C"), std::string::npos) << why;
}

}  // namespace
}  // namespace vcalib

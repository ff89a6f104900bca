// Tests of the DBC parser: every construct, the quirks of real files, and every error path.
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "test_paths.h"
#include "vcalib/drivers/can/dbc.h"
#include "vcalib/drivers/can/dbc_codec.h"

namespace vcalib {
namespace {

std::string dataFile(const std::string& name) {
  return std::string(VCALIB_SOURCE_DIR) + "/tests/data/dbc/" + name;
}

int countSeverity(const std::vector<DbcDiagnostic>& diags, DbcSeverity sev) {
  int n = 0;
  for (const auto& d : diags) n += d.severity == sev;
  return n;
}

bool hasDiag(const std::vector<DbcDiagnostic>& diags, DbcSeverity sev, int line,
             const std::string& fragment) {
  for (const auto& d : diags)
    if (d.severity == sev && d.line == line && d.message.find(fragment) != std::string::npos)
      return true;
  return false;
}

std::string dump(const std::vector<DbcDiagnostic>& diags) {
  std::string s;
  for (const auto& d : diags) s += d.toString() + "\n";
  return s;
}

TEST(DbcParser, QuirksFileParsesWithWarnings) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(loadDbcFile(dataFile("quirks.dbc"), &dbc, &diags)) << dump(diags);
  EXPECT_EQ(countSeverity(diags, DbcSeverity::kError), 0) << dump(diags);
  EXPECT_EQ(dbc.version, "quirks 1");
  EXPECT_EQ(dbc.nodes, (std::vector<std::string>{"ECU1", "ECU2"}));
  ASSERT_EQ(dbc.messages.size(), 3u);  // the pseudo message is not a message

  const DbcMessage* m = dbc.messageByName("ID_4000");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->id, 4000u);
  EXPECT_TRUE(m->extended);
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 13, "without the extended flag"));
  EXPECT_EQ(m->transmitter, "ECU1");
  EXPECT_EQ(m->dlc, 8u);
  const DbcSignal* counter = m->signal("0_COUNTER");
  ASSERT_NE(counter, nullptr);
  EXPECT_FALSE(counter->little_endian);
  EXPECT_EQ(counter->start_bit, 3u);
  EXPECT_EQ(counter->length, 4u);
  EXPECT_EQ(counter->value_descriptions.size(), 2u);
  EXPECT_EQ(counter->value_descriptions.at(1), "one");
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 38, "without its ';'"));
  const DbcSignal* torque = m->signal("TORQUE");
  ASSERT_NE(torque, nullptr);
  EXPECT_DOUBLE_EQ(torque->factor, 0.25);
  EXPECT_DOUBLE_EQ(torque->offset, -500.0);
  EXPECT_DOUBLE_EQ(torque->minimum, -500.0);
  EXPECT_DOUBLE_EQ(torque->maximum, 1547.5);
  EXPECT_EQ(torque->unit, "Nm");
  EXPECT_EQ(torque->receivers, (std::vector<std::string>{"ECU2", "ECU1"}));
  EXPECT_EQ(torque->comment, "A comment\nover two lines");
  EXPECT_EQ(m->comment, "no BO_");  // the later CM_ 4000 replaces the "no signal name" one
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 31, "without a signal name"));
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 32, "without BO_"));

  const DbcMessage* nf = dbc.messageById(419348754u, true);
  ASSERT_NE(nf, nullptr);
  EXPECT_EQ(nf->name, "NO_FLAG_EXTENDED");
  EXPECT_TRUE(nf->signal("VALUE")->is_signed);
  EXPECT_DOUBLE_EQ(nf->signal("VALUE")->factor, 0.1);

  const DbcMessage* wf = dbc.messageById(0x18FF0A10u, true);
  ASSERT_NE(wf, nullptr);
  EXPECT_EQ(wf->name, "WITH_FLAG_EXTENDED");
  EXPECT_EQ(wf->dlc, 4u);
  EXPECT_EQ(wf->signal("MODE")->mux_role, DbcMuxRole::kMultiplexor);
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 21, "taken as 'M'"));
  EXPECT_EQ(wf->signal("B")->mux_role, DbcMuxRole::kMultiplexed);
  EXPECT_EQ(wf->signal("B")->multiplexor, "MODE");
  EXPECT_EQ(wf->signal("B")->mux_ranges, (std::vector<std::pair<uint64_t, uint64_t>>{{1, 1}}));
  EXPECT_EQ(wf->signal("MODE")->value_descriptions.at(1), "b");
  EXPECT_EQ(dbc.messageById(0x18FF0A10u, false), nullptr);

  EXPECT_EQ(dbc.comment, "File comment with \"escaped\" quotes");
  EXPECT_EQ(dbc.attribute_defaults.at("GenMsgCycleTime"), "100");
  ASSERT_EQ(dbc.attributes.size(), 2u);
  EXPECT_EQ(dbc.attributes[0].object_type, "BO_");
  EXPECT_EQ(dbc.attributes[0].object, "4000");
  EXPECT_EQ(dbc.attributes[0].value, "20");
  EXPECT_EQ(dbc.attributes[1].object, "4000 TORQUE");
  EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, 40, "unknown message id 1234"));
  EXPECT_EQ(dbc.signalCount(), 6u);
}

TEST(DbcParser, ErrorsNameFileLineAndColumnAndParsingContinues) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  EXPECT_FALSE(loadDbcFile(dataFile("errors.dbc"), &dbc, &diags));
  ASSERT_EQ(countSeverity(diags, DbcSeverity::kError), 3) << dump(diags);
  EXPECT_EQ(diags[0].file, dataFile("errors.dbc"));
  EXPECT_EQ(diags[0].line, 5);
  EXPECT_EQ(diags[0].column, 22);
  EXPECT_NE(diags[0].message.find("byte order"), std::string::npos);
  EXPECT_EQ(diags[1].line, 6);
  EXPECT_EQ(diags[1].column, 28);
  EXPECT_NE(diags[1].message.find("factor"), std::string::npos);
  EXPECT_EQ(diags[2].line, 10);
  EXPECT_EQ(diags[2].column, 1);
  EXPECT_NE(diags[2].toString().find("errors.dbc:10:1: error: unexpected 'GARBAGE'"),
            std::string::npos)
      << diags[2].toString();
  // What was well-formed is kept.
  ASSERT_EQ(dbc.messages.size(), 2u);
  EXPECT_EQ(dbc.messages[0].signals.size(), 1u);
  EXPECT_EQ(dbc.messages[1].signals.size(), 1u);
}

TEST(DbcParser, MissingFileIsAnError) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  EXPECT_FALSE(loadDbcFile("/nonexistent/x.dbc", &dbc, &diags));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_NE(diags[0].toString().find("/nonexistent/x.dbc"), std::string::npos);
  EXPECT_NE(diags[0].message.find("cannot open"), std::string::npos);
}

struct ErrorCase {
  const char* text;
  int line;
  int column;
  const char* fragment;
};

class DbcParserError : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(DbcParserError, IsReportedAtItsPlace) {
  const ErrorCase& c = GetParam();
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  EXPECT_FALSE(parseDbc(c.text, "t.dbc", &dbc, &diags));
  bool found = false;
  for (const auto& d : diags)
    found = found || (d.severity == DbcSeverity::kError && d.line == c.line &&
                      d.column == c.column && d.message.find(c.fragment) != std::string::npos);
  EXPECT_TRUE(found) << "want " << c.line << ":" << c.column << " '" << c.fragment << "', got\n"
                     << dump(diags);
}

constexpr char kMsg[] = "BO_ 1 M: 8 X\n";

INSTANTIATE_TEST_SUITE_P(
    AllPaths, DbcParserError,
    ::testing::Values(
        ErrorCase{"FOO_ 1 2\n", 1, 1, "expected a DBC keyword"},
        ErrorCase{"BO_ x M: 8 X\n", 1, 5, "message id (an unsigned integer)"},
        ErrorCase{"BO_ 4294967296 M: 8 X\n", 1, 5, "does not fit 32 bits"},
        ErrorCase{"BO_ 1 : 8 X\n", 1, 7, "expected message name"},
        ErrorCase{"BO_ 1 M 8 X\n", 1, 9, "expected ':'"},
        ErrorCase{"BO_ 1 M: 65 X\n", 1, 10, "exceeds 64 bytes"},
        ErrorCase{"BO_ 1 M: 8 X\nBO_ 1 N: 8 X\n", 2, 5, "reuses the id of M"},
        ErrorCase{"BO_ 1 M: 8 X Y\n", 1, 14, "at the end of BO_"},
        ErrorCase{" SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\n", 1, 2, "outside a BO_"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@3+ (1,0) [0|1] \"\" X\n", 2, 14, "byte order"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|0@1+ (1,0) [0|1] \"\" X\n", 2, 12, "outside 1..64"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|65@1+ (1,0) [0|1] \"\" X\n", 2, 12, "outside 1..64"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 512|8@1+ (1,0) [0|1] \"\" X\n", 2, 10, "outside 0..511"},
        ErrorCase{"BO_ 1 M: 64 X\n SG_ A : 511|16@0+ (1,0) [0|1] \"\" X\n", 2, 10,
                  "runs past byte 64"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0 [0|1] \"\" X\n", 2, 22, "expected ')'"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [a|1] \"\" X\n", 2, 24, "minimum"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] km X\n", 2, 29, "unit"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : x|8@1+ (1,0) [0|1] \"\" X\n", 2, 10, "start bit"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A Q : 0|8@1+ (1,0) [0|1] \"\" X\n", 2, 8,
                  "bad multiplexer indicator 'Q'"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\n"
                  " SG_ A : 8|8@1+ (1,0) [0|1] \"\" X\n",
                  3, 2, "defined twice"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A m1 : 0|8@1+ (1,0) [0|1] \"\" X\n", 2, 1,
                  "no multiplexor (M)"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A M : 0|4@1+ (1,0) [0|1] \"\" X\n"
                  " SG_ B M : 4|4@1+ (1,0) [0|1] \"\" X\n"
                  " SG_ C m1 : 8|8@1+ (1,0) [0|1] \"\" X\n",
                  4, 1, "more than one multiplexor"},
        ErrorCase{"CM_ XX_ 1 \"c\";\n", 1, 5, "unknown comment object type 'XX_'"},
        ErrorCase{"CM_ \"c\" x;\n", 1, 9, "expected ';' after CM_"},
        ErrorCase{"CM_ BO_ 1 2;\n", 1, 11, "comment (a quoted string)"},
        ErrorCase{"CM_ \"never closed;\nBO_ 1 M: 8 X\n", 1, 5, "unterminated string"},
        ErrorCase{"BA_ \"A\" BO_ 1 ;\n", 1, 15, "expected an attribute value"},
        ErrorCase{"BA_ X BO_ 1 2;\n", 1, 5, "attribute name (a quoted string)"},
        ErrorCase{"BA_DEF_DEF_ \"A\" ;\n", 1, 17, "expected an attribute value"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\nVAL_ 1 A x \"v\";\n", 3, 10,
                  "raw value"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\nVAL_ 1 A 0 v;\n", 3, 12,
                  "value description"},
        // Found by fuzz_dbc: a huge float raw value was converted to int64 (undefined).
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\nVAL_ 1 A 7.7e60 \"v\";\n", 3,
                  10, "raw value"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\nSIG_VALTYPE_ 1 A : 3;\n", 3,
                  20, "is not 0, 1"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ A : 0|8@1+ (1,0) [0|1] \"\" X\nSIG_VALTYPE_ 1 A : 1;\n", 3,
                  20, "float of 32 bits but has length 8"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ S M : 0|4@1+ (1,0) [0|1] \"\" X\n"
                  " SG_ A m1 : 8|8@1+ (1,0) [0|1] \"\" X\nSG_MUL_VAL_ 1 A S 3-1;\n",
                  4, 19, "bad multiplexor value range '3-1'"},
        ErrorCase{"BO_ 1 M: 8 X\n SG_ S M : 0|4@1+ (1,0) [0|1] \"\" X\n"
                  " SG_ A m1 : 8|8@1+ (1,0) [0|1] \"\" X\nSG_MUL_VAL_ 1 A Q 1-2;\n",
                  4, 1, "multiplexor Q is not a signal of M"},
        ErrorCase{"BU_: A B ;\n", 1, 10, "at the end of BU_"},
        ErrorCase{"BU_ A B\n", 1, 5, "expected ':' in BU_"},
        ErrorCase{"VERSION 3\n", 1, 9, "version (a quoted string)"},
        ErrorCase{"NS_ \n", 2, 1, "expected ':' in NS_"},
        ErrorCase{"BS_ 12\n", 1, 5, "expected ':' in BS_"}));

TEST(DbcParser, WarningsForKnownQuirks) {
  struct Case {
    std::string text;
    int line;
    const char* fragment;
  };
  const std::string msg = kMsg;
  const Case cases[] = {
      {"BO_ 4000 M: 8 X\n", 1, "without the extended flag"},
      {"BO_ 1073741825 M: 8 X\n", 1, "bits above the 29-bit id"},
      {msg + " SG_ A : 0|8@1+ (0,0) [0|1] \"\" X\n", 2, "factor 0"},
      {"BO_ 1 M: 2 X\n SG_ A : 8|16@1+ (1,0) [0|1] \"\" X\n", 2, "declares 2"},
      {msg + "CM_ BO_ 2 \"c\";\n", 2, "unknown message id 2"},
      {msg + "CM_ SG_ 1 B \"c\";\n", 2, "unknown signal B of message M"},
      {msg + "VAL_ 1 B 0 \"c\";\n", 2, "unknown signal B"},
      {msg + "CM_ BO_ 1 \"c\"\nBA_ \"X\" 1;\n", 2, "CM_ statement without its ';'"},
      {msg + "BA_DEF_ BO_ \"X\" INT 0 1\nBA_ \"X\" 1;\n", 2, "BA_DEF_ statement without"},
  };
  for (const auto& c : cases) {
    Dbc dbc;
    std::vector<DbcDiagnostic> diags;
    EXPECT_TRUE(parseDbc(c.text, "w.dbc", &dbc, &diags)) << c.text << dump(diags);
    EXPECT_TRUE(hasDiag(diags, DbcSeverity::kWarning, c.line, c.fragment)) << c.text << "\n"
                                                                           << dump(diags);
  }
}

TEST(DbcParser, ExtendedMultiplexingWithSgMulVal) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(
      parseDbc("BO_ 1 M: 8 X\n SG_ S M : 0|4@1+ (1,0) [0|1] \"\" X\n"
               " SG_ T m2M : 4|4@1+ (1,0) [0|1] \"\" X\n"
               " SG_ A m1 : 8|8@1+ (1,0) [0|1] \"\" X\n"
               "SG_MUL_VAL_ 1 T S 2-2;\nSG_MUL_VAL_ 1 A T 1-3, 7-9;\n",
               "x.dbc", &dbc, &diags))
      << dump(diags);
  const DbcMessage& m = dbc.messages.at(0);
  EXPECT_EQ(m.signal("T")->mux_role, DbcMuxRole::kMultiplexedMultiplexor);
  EXPECT_EQ(m.signal("T")->multiplexor, "S");
  EXPECT_EQ(m.signal("A")->multiplexor, "T");
  EXPECT_EQ(m.signal("A")->mux_ranges,
            (std::vector<std::pair<uint64_t, uint64_t>>{{1, 3}, {7, 9}}));
}

TEST(DbcParser, FloatSignalsAndCrLf) {
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(
      parseDbc("BO_ 1 M: 8 X\r\n SG_ F : 0|32@1- (1,0) [0|1] \"\" X\r\n"
               " SG_ D : 0|64@1- (1,0) [0|1] \"\" X\r\n"
               "SIG_VALTYPE_ 1 F : 1;\r\nSIG_VALTYPE_ 1 D : 2;\r\n",
               "f.dbc", &dbc, &diags))
      << dump(diags);
  EXPECT_EQ(dbc.messages.at(0).signal("F")->value_type, DbcValueType::kFloat32);
  EXPECT_EQ(dbc.messages.at(0).signal("D")->value_type, DbcValueType::kFloat64);
  EXPECT_TRUE(diags.empty()) << dump(diags);
}

TEST(DbcParser, TooManyErrorsStopEarly) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "JUNK\n";
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  EXPECT_FALSE(parseDbc(text, "j.dbc", &dbc, &diags));
  EXPECT_LE(diags.size(), 100u);
  EXPECT_GE(diags.size(), 10u);
}

TEST(OpenDbc, EveryFileParsesWithTheRecordedCounts) {
  VCALIB_REQUIRE_SHARED_DATA();
  std::ifstream fixture(dataFile("opendbc_counts.txt"));
  ASSERT_TRUE(fixture.good());
  std::string line;
  int files = 0;
  size_t total_messages = 0, total_signals = 0;
  while (std::getline(fixture, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string name;
    size_t messages = 0, signals = 0;
    ASSERT_TRUE(ss >> name >> messages >> signals) << line;
    Dbc dbc;
    std::vector<DbcDiagnostic> diags;
    std::string path = test::sharedDataDir() + "/opendbc/" + name;
    EXPECT_TRUE(loadDbcFile(path, &dbc, &diags)) << dump(diags);
    EXPECT_EQ(countSeverity(diags, DbcSeverity::kError), 0) << name;
    EXPECT_EQ(dbc.messages.size(), messages) << name;
    EXPECT_EQ(dbc.signalCount(), signals) << name;
    total_messages += dbc.messages.size();
    total_signals += dbc.signalCount();
    ++files;
  }
  EXPECT_EQ(files, 119);
  EXPECT_GT(total_messages, 4000u);
  EXPECT_GT(total_signals, 30000u);
}

TEST(OpenDbc, ToyotaSpeedAndYawRate) {
  VCALIB_REQUIRE_SHARED_DATA();
  Dbc dbc;
  std::vector<DbcDiagnostic> diags;
  ASSERT_TRUE(loadDbcFile(test::sharedDataDir() + "/opendbc/generator/toyota/_toyota_2017.dbc",
                          &dbc, &diags));
  const DbcMessage* speed = dbc.messageByName("SPEED");
  ASSERT_NE(speed, nullptr);
  EXPECT_EQ(speed->id, 180u);
  const DbcSignal* s = speed->signal("SPEED");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->start_bit, 47u);
  EXPECT_EQ(s->length, 16u);
  EXPECT_FALSE(s->little_endian);
  EXPECT_DOUBLE_EQ(s->factor, 0.01);
  const DbcSignal* yaw = dbc.messageByName("KINEMATICS")->signal("YAW_RATE");
  ASSERT_NE(yaw, nullptr);
  EXPECT_DOUBLE_EQ(yaw->factor, 0.244);
  EXPECT_DOUBLE_EQ(yaw->offset, -125.0);
  EXPECT_EQ(yaw->unit, "deg/s");
  EXPECT_DOUBLE_EQ(dbc.messageByName("WHEEL_SPEEDS")->signal("WHEEL_SPEED_RL")->offset, -67.67);
  // Decoding by hand: SPEED 47|16@0 is bytes 5 (MSB) and 6; YAW_RATE 1|10@0 is byte 0 bits 1..0
  // then byte 1.
  const uint8_t speed_frame[8] = {0, 0, 0, 0, 0, 0x0E, 0x10, 0};  // 3600 * 0.01 = 36 km/h
  double v = 0;
  ASSERT_TRUE(decodeSignal(*s, speed_frame, 8, &v, nullptr));
  EXPECT_NEAR(v, 36.0, 1e-9);
  const uint8_t yaw_frame[8] = {0x02, 0x00, 0, 0, 0, 0, 0, 0};  // raw 512
  ASSERT_TRUE(decodeSignal(*yaw, yaw_frame, 8, &v, nullptr));
  EXPECT_NEAR(v, 512 * 0.244 - 125.0, 1e-9);
}

}  // namespace
}  // namespace vcalib

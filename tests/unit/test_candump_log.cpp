// The candump -L log codec against lines written by hand from the can-utils
// format (INTERFACES.md 3) and against every way a line can be wrong.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "dentibot/drivers/candump_log.h"

using namespace dentibot;
namespace cd = dentibot::drivers::candump;
using hal::CanFrame;

namespace {

cd::ParseResult parse(const std::string& line, cd::LogRecord& rec) { return cd::parseLine(line.data(), line.size(), rec); }

std::string format(const cd::LogRecord& rec) {
  char out[cd::kMaxLineLength + 1];
  const std::size_t n = cd::formatLine(rec, out, sizeof out);
  return std::string(out, n);
}

}  // namespace

TEST(CandumpLog, ParsesTheDocumentedExample) {
  cd::LogRecord rec;
  ASSERT_TRUE(parse("(1700000000.123456) can0 200#00000064FF9C0000\n", rec).ok());
  EXPECT_EQ(rec.time_ns, 1'700'000'000'123'456'000LL);
  EXPECT_STREQ(rec.interface, "can0");
  EXPECT_EQ(rec.frame.id, 0x200u);
  ASSERT_EQ(rec.frame.len, 8);
  const std::uint8_t expected[8] = {0x00, 0x00, 0x00, 0x64, 0xFF, 0x9C, 0x00, 0x00};
  EXPECT_EQ(std::memcmp(rec.frame.data, expected, 8), 0);
  EXPECT_EQ(format(rec), "(1700000000.123456) can0 200#00000064FF9C0000");
}

TEST(CandumpLog, ExtendedRemoteEmptyAndErrorFrames) {
  cd::LogRecord rec;
  ASSERT_TRUE(parse("(0000000001.000001) vcan0 1F334455#1122334455667788", rec).ok());
  EXPECT_EQ(rec.frame.id, 0x1F334455u | CanFrame::kEffFlag);
  EXPECT_EQ(format(rec), "(0000000001.000001) vcan0 1F334455#1122334455667788");

  ASSERT_TRUE(parse("(1.5) can0 123#", rec).ok());
  EXPECT_EQ(rec.time_ns, 1'500'000'000LL);
  EXPECT_EQ(rec.frame.id, 0x123u);
  EXPECT_EQ(rec.frame.len, 0);
  EXPECT_EQ(format(rec), "(0000000001.500000) can0 123#");

  ASSERT_TRUE(parse("(1.0) can0 123#R", rec).ok());
  EXPECT_EQ(rec.frame.id, 0x123u | CanFrame::kRtrFlag);
  EXPECT_EQ(rec.frame.len, 0);
  EXPECT_EQ(format(rec), "(0000000001.000000) can0 123#R");
  ASSERT_TRUE(parse("(1.0) can0 123#R5", rec).ok());
  EXPECT_EQ(rec.frame.len, 5);
  EXPECT_EQ(format(rec), "(0000000001.000000) can0 123#R5");

  // An error frame: the ERR flag in the 8-digit id, no EFF flag added.
  ASSERT_TRUE(parse("(1.0) can0 20000040#0000000000000000", rec).ok());
  EXPECT_EQ(rec.frame.id, CanFrame::kErrFlag | 0x40u);
  EXPECT_EQ(format(rec), "(0000000001.000000) can0 20000040#0000000000000000");
}

TEST(CandumpLog, TakesWhatCansendTakes) {
  cd::LogRecord rec;
  ASSERT_TRUE(parse("(1.0) can0 1ab#de.ad.be.ef\r\n", rec).ok());
  EXPECT_EQ(rec.frame.id, 0x1ABu);
  ASSERT_EQ(rec.frame.len, 4);
  EXPECT_EQ(rec.frame.data[0], 0xDE);
  EXPECT_EQ(rec.frame.data[3], 0xEF);
  EXPECT_EQ(format(rec), "(0000000001.000000) can0 1AB#DEADBEEF");
}

TEST(CandumpLog, NamesWhatIsWrongAndWhere) {
  struct Case {
    const char* line;
    cd::ParseError error;
    std::size_t column;
  };
  const Case cases[] = {
      {"", cd::ParseError::kEmpty, 1},
      {"   \n", cd::ParseError::kEmpty, 4},
      {"can0 123#00", cd::ParseError::kNoTimestamp, 1},
      {"(1700000000) can0 123#00", cd::ParseError::kBadTimestamp, 12},
      {"(.5) can0 123#00", cd::ParseError::kBadTimestamp, 2},
      {"(12345678901.0) can0 123#", cd::ParseError::kBadTimestamp, 12},
      {"(1.0123456789) can0 123#", cd::ParseError::kBadTimestamp, 13},
      {"(1.0)", cd::ParseError::kNoInterface, 6},
      {"(1.0)can0 123#", cd::ParseError::kNoInterface, 6},
      {"(1.0) abcdefghijklmnop 123#", cd::ParseError::kInterfaceTooLong, 22},
      {"(1.0) can0", cd::ParseError::kNoSeparator, 11},
      {"(1.0) can0 12300", cd::ParseError::kNoSeparator, 17},
      {"(1.0) can0 800#00", cd::ParseError::kBadId, 12},
      {"(1.0) can0 12#00", cd::ParseError::kBadId, 12},
      {"(1.0) can0 12G#00", cd::ParseError::kBadId, 14},
      {"(1.0) can0 123456789#00", cd::ParseError::kBadId, 20},
      {"(1.0) can0 80000001#00", cd::ParseError::kBadId, 12},
      {"(1.0) can0 123##0112233", cd::ParseError::kCanFd, 16},
      {"(1.0) can0 123#0", cd::ParseError::kBadData, 16},
      {"(1.0) can0 123#0G", cd::ParseError::kBadData, 17},
      {"(1.0) can0 123#001122334455667788", cd::ParseError::kTooLong, 32},
      {"(1.0) can0 123#R9", cd::ParseError::kBadRemoteLength, 17},
      {"(1.0) can0 123#R12", cd::ParseError::kBadRemoteLength, 18},
      {"(1.0) can0 20000040#R5", cd::ParseError::kRemoteErrorFrame, 21},  // found by fuzz_candump_log
      {"(1.0) can0 123#0011223344556677_9", cd::ParseError::kLongDlc, 32},
      {"(1.0) can0 123#00 T", cd::ParseError::kTrailing, 19},
      {"(1.0) can0 123#00..11", cd::ParseError::kBadData, 18},
  };
  for (const Case& c : cases) {
    cd::LogRecord rec;
    const cd::ParseResult r = parse(c.line, rec);
    EXPECT_EQ(r.error, c.error) << c.line << ": " << cd::toString(r.error);
    EXPECT_EQ(r.column, c.column) << c.line;
    EXPECT_STRNE(cd::toString(r.error), "unknown error");
  }
}

TEST(CandumpLog, EveryFrameSurvivesFormatAndParse) {
  std::mt19937 rng(7);
  for (int i = 0; i < 5000; ++i) {
    cd::LogRecord rec;
    rec.time_ns = static_cast<std::int64_t>(rng() % 4'000'000'000U) * 1'000'000'000LL + (rng() % 1'000'000) * 1000;
    std::snprintf(rec.interface, sizeof rec.interface, "can%u", unsigned(rng() % 10));
    const unsigned kind = rng() % 4;
    rec.frame.len = static_cast<std::uint8_t>(rng() % 9);
    if (kind == 0) rec.frame.id = rng() & CanFrame::kSffMask;
    if (kind == 1) rec.frame.id = (rng() & CanFrame::kEffMask) | CanFrame::kEffFlag;
    if (kind == 2) rec.frame.id = (rng() & CanFrame::kSffMask) | CanFrame::kRtrFlag;
    if (kind == 3) {
      rec.frame.id = (rng() & 0x3FFU) | CanFrame::kErrFlag;
      rec.frame.len = 8;
    }
    if (kind != 2)
      for (std::uint8_t b = 0; b < rec.frame.len; ++b) rec.frame.data[b] = static_cast<std::uint8_t>(rng());
    const std::string line = format(rec);
    ASSERT_FALSE(line.empty());
    cd::LogRecord back;
    ASSERT_TRUE(parse(line, back).ok()) << line;
    EXPECT_EQ(back.time_ns, rec.time_ns) << line;
    EXPECT_STREQ(back.interface, rec.interface);
    EXPECT_EQ(back.frame.id, rec.frame.id) << line;
    EXPECT_EQ(back.frame.len, rec.frame.len) << line;
    EXPECT_EQ(std::memcmp(back.frame.data, rec.frame.data, 8), 0) << line;
  }
}

TEST(CandumpLog, RefusesWhatItCannotWrite) {
  cd::LogRecord rec;
  char out[cd::kMaxLineLength + 1];
  EXPECT_EQ(cd::formatLine(rec, out, sizeof out), 0u);  // no interface
  std::snprintf(rec.interface, sizeof rec.interface, "can0");
  rec.frame.len = 9;
  EXPECT_EQ(cd::formatLine(rec, out, sizeof out), 0u);
  rec.frame.len = 8;
  EXPECT_EQ(cd::formatLine(rec, out, 10), 0u);
  rec.time_ns = -1;
  EXPECT_EQ(cd::formatLine(rec, out, sizeof out), 0u);
  // The longest line fits the documented bound.
  rec.time_ns = 9'000'000'000LL * 1'000'000'000LL;
  std::snprintf(rec.interface, sizeof rec.interface, "abcdefghijklmno");
  rec.frame.id = CanFrame::kEffFlag | CanFrame::kEffMask;
  EXPECT_GT(cd::formatLine(rec, out, sizeof out), 0u);
  EXPECT_LE(std::strlen(out), cd::kMaxLineLength);
}

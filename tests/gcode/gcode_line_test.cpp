#include "gcode/gcode_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace rolypoly::gcode {
namespace {

unsigned char xor_of(std::string_view s) {
  unsigned char x = 0;
  for (char c : s) x ^= static_cast<unsigned char>(c);
  return x;
}

TEST(ParseGcodeLine, ReadsAMoveWithItsParameters) {
  const GcodeLine g = parse_gcode_line("G1 X1.5 Y-2 Z+0.3 E.5 F1800");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_TRUE(g.is('G', 1));
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 1.5);
  EXPECT_DOUBLE_EQ(g.value_or('Y', 0), -2.0);
  EXPECT_DOUBLE_EQ(g.value_or('Z', 0), 0.3);
  EXPECT_DOUBLE_EQ(g.value_or('E', 0), 0.5);
  EXPECT_DOUBLE_EQ(g.value_or('F', 0), 1800);
  EXPECT_FALSE(g.has('I'));
  EXPECT_TRUE(g.comment.empty());
}

TEST(ParseGcodeLine, NeedsNoSpacesBetweenWords) {
  const GcodeLine g = parse_gcode_line("G1X1Y2E.5");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 1);
  EXPECT_DOUBLE_EQ(g.value_or('Y', 0), 2);
  EXPECT_DOUBLE_EQ(g.value_or('E', 0), 0.5);
}

TEST(ParseGcodeLine, ReadsLowerCaseAsUpperCase) {
  const GcodeLine g = parse_gcode_line("g1 x1 y2 e0.5");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_TRUE(g.is('G', 1));
  EXPECT_DOUBLE_EQ(g.value_or('Y', 0), 2);
}

TEST(ParseGcodeLine, AnELetterIsNotAnExponent) {
  const GcodeLine g = parse_gcode_line("G1 X1E2");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 1);
  EXPECT_DOUBLE_EQ(g.value_or('E', 0), 2);
}

TEST(ParseGcodeLine, SplitsOffTheCommentTrimmed) {
  const GcodeLine g = parse_gcode_line("G1 Z5 F5000 ; lift nozzle  \r");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_EQ(g.comment, "lift nozzle");
  const GcodeLine c = parse_gcode_line(";TYPE:External perimeter");
  EXPECT_EQ(c.kind, LineKind::kEmpty);
  EXPECT_EQ(c.comment, "TYPE:External perimeter");
  const GcodeLine s = parse_gcode_line("   ; printing object cube.stl id:0 copy 0");
  EXPECT_EQ(s.comment, "printing object cube.stl id:0 copy 0");
}

TEST(ParseGcodeLine, SkipsParenthesisedComments) {
  const GcodeLine g = parse_gcode_line("G1 (go right) X10 (fast) F600");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 10);
  EXPECT_DOUBLE_EQ(g.value_or('F', 0), 600);
}

TEST(ParseGcodeLine, ReadsLineNumberAndChecksum) {
  const std::string body = "N3 T0";
  const std::string line = body + "*" + std::to_string(xor_of(body));
  const GcodeLine g = parse_gcode_line(line);
  ASSERT_EQ(g.kind, LineKind::kCommand);
  ASSERT_TRUE(g.line_number.has_value());
  EXPECT_EQ(*g.line_number, 3);
  EXPECT_TRUE(g.is('T', 0));
  ASSERT_TRUE(g.checksum.has_value());
  EXPECT_TRUE(g.checksum_ok);

  const GcodeLine bad = parse_gcode_line("N3 T0*1");
  ASSERT_EQ(bad.kind, LineKind::kCommand);
  EXPECT_FALSE(bad.checksum_ok);

  const std::string move = "N12 G1 X1 Y2";
  const std::string with_sum = move + "*" + std::to_string(xor_of(move)) + " ; c";
  const GcodeLine m = parse_gcode_line(with_sum);  // views into with_sum
  EXPECT_TRUE(m.checksum_ok);
  EXPECT_DOUBLE_EQ(m.value_or('Y', 0), 2);
  EXPECT_EQ(m.comment, "c");
}

TEST(ParseGcodeLine, ReadsSubcodesAndQuotedStrings) {
  const GcodeLine g = parse_gcode_line("M862.3 P \"MK3S\" ; printer model check");
  ASSERT_EQ(g.kind, LineKind::kCommand) << g.error;
  EXPECT_EQ(g.letter, 'M');
  EXPECT_EQ(g.number, 862);
  EXPECT_EQ(g.subcode, 3);
  const GcodeLine q = parse_gcode_line("M550 P\"my \"\"printer\"\"\" S1");
  ASSERT_EQ(q.kind, LineKind::kCommand) << q.error;
  EXPECT_TRUE(q.has('P'));
  EXPECT_FALSE(q.has_value('P'));
  EXPECT_DOUBLE_EQ(q.value_or('S', 0), 1);
  EXPECT_EQ(parse_gcode_line("M550 P\"open").kind, LineKind::kError);
}

TEST(ParseGcodeLine, ReadsLettersWithoutValues) {
  const GcodeLine g = parse_gcode_line("G28 X Y");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_TRUE(g.has('X'));
  EXPECT_TRUE(g.has('Y'));
  EXPECT_FALSE(g.has('Z'));
  EXPECT_FALSE(g.has_value('X'));
}

TEST(ParseGcodeLine, KeepsFreeTextOfMessages) {
  const GcodeLine g = parse_gcode_line("M117 Printing 50% done; note");
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_EQ(g.text, "Printing 50% done");
  EXPECT_EQ(g.comment, "note");
}

TEST(ParseGcodeLine, ReadsKlipperExtendedCommands) {
  const GcodeLine g = parse_gcode_line("EXCLUDE_OBJECT_START NAME=cube_stl_id_0_copy_0");
  ASSERT_EQ(g.kind, LineKind::kExtended);
  EXPECT_EQ(g.name, "EXCLUDE_OBJECT_START");
  EXPECT_EQ(g.text, "NAME=cube_stl_id_0_copy_0");
  const GcodeLine m = parse_gcode_line("_PRINT_START BED=60");
  ASSERT_EQ(m.kind, LineKind::kExtended);
  EXPECT_EQ(m.name, "_PRINT_START");
}

TEST(ParseGcodeLine, BlankLinesAreEmpty) {
  for (const char* s : {"", "   ", "\r", "\t ", "(only a comment)", ";"}) {
    EXPECT_EQ(parse_gcode_line(s).kind, LineKind::kEmpty) << s;
  }
}

TEST(ParseGcodeLine, RejectsGarbageWithAColumn) {
  struct Case {
    const char* text;
    std::size_t column;
  };
  for (const Case c : {Case{"hello world", 1}, Case{"solid cube", 1}, Case{"G1 X1.2.3", 5},
                       Case{"G1 X-", 5}, Case{"G1 X--1", 5}, Case{"G1 X1 #", 7}, Case{"123", 1},
                       Case{"G1 X99999999999999999999", 5}, Case{"G1 ?", 4}}) {
    const GcodeLine g = parse_gcode_line(c.text);
    EXPECT_EQ(g.kind, LineKind::kError) << c.text;
    EXPECT_NE(g.error, nullptr) << c.text;
    EXPECT_EQ(g.error_column, c.column) << c.text;
  }
  const std::string binary(
      "\x7f"
      "ELF\x02\x01\x01\x00",
      8);
  EXPECT_EQ(parse_gcode_line(binary).kind, LineKind::kError);
  const std::string nul("G1 X1\0Y2", 8);
  EXPECT_EQ(parse_gcode_line(nul).kind, LineKind::kError);
}

TEST(ParseGcodeLine, NeverReadsPastTheGivenText) {
  // The view stops inside a number: the digits after it must not be read.
  const std::string buffer = "G1 X12345 Y6";
  const GcodeLine g = parse_gcode_line(std::string_view(buffer.data(), 6));
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 12);
  EXPECT_FALSE(g.has('Y'));
  // Every prefix of tricky lines parses without touching bytes beyond it (ASan checks).
  for (const std::string& line :
       {std::string("N12 G1 X1.5 Y-2 E.5*97 ; comment"), std::string("M862.3 P \"MK3S\""),
        std::string("G2 X10 Y0 I-5 J0 E1 (arc)"), std::string("EXCLUDE_OBJECT_START NAME=a")}) {
    for (std::size_t n = 0; n <= line.size(); ++n) {
      const std::string copy = line.substr(0, n);  // exact-size allocation
      (void)parse_gcode_line(copy);
    }
  }
}

TEST(ParseGcodeLine, SurvivesRandomBytes) {
  std::mt19937 rng(7);
  const std::string alphabet = "GMTNXYZEFIJKRPS0123456789.-+ ;*()\"\t\r_=abc\x01\xff";
  for (int i = 0; i < 20000; ++i) {
    std::string s(rng() % 40, ' ');
    for (char& c : s) c = alphabet[rng() % alphabet.size()];
    const GcodeLine g = parse_gcode_line(s);
    if (g.kind == LineKind::kError) {
      EXPECT_NE(g.error, nullptr);
      EXPECT_LE(g.error_column, s.size() + 1);
    }
    for (unsigned b = 0; b < 26; ++b) {
      if ((g.numeric >> b) & 1u) {
        EXPECT_LE(std::abs(g.values[b]), 1e12);
      }
    }
  }
}

TEST(ParseGcodeLine, HandlesVeryLongLines) {
  const std::string comment = "; " + std::string(10'000'000, 'x');
  const GcodeLine c = parse_gcode_line(comment);
  EXPECT_EQ(c.kind, LineKind::kEmpty);
  EXPECT_EQ(c.comment.size(), 10'000'000u);

  std::string many = "G1";
  for (int i = 0; i < 200000; ++i) many += " X1.25";
  const GcodeLine g = parse_gcode_line(many);
  ASSERT_EQ(g.kind, LineKind::kCommand);
  EXPECT_DOUBLE_EQ(g.value_or('X', 0), 1.25);

  const std::string digits = "G1 X" + std::string(1'000'000, '7');
  EXPECT_EQ(parse_gcode_line(digits).kind, LineKind::kError);
}

// parse_gcode_line reads "G<n> X.. Y.. E.." lines (most of a file) by a shorter way; a second
// space after the command word sends the same line the general way: both must agree.
TEST(ParseGcodeLine, TheCommonMoveReadsAsTheGeneralWay) {
  std::mt19937 rng(11);
  const std::string letters = "XYZEFIJRSPN";
  auto same = [](const GcodeLine& a, const GcodeLine& b) {
    if (a.kind != b.kind || a.letter != b.letter || a.number != b.number ||
        a.subcode != b.subcode || a.present != b.present || a.numeric != b.numeric ||
        !a.comment.empty() || !b.comment.empty() || a.line_number || b.line_number || a.checksum ||
        b.checksum)
      return false;
    for (unsigned k = 0; k < 26; ++k)
      if (((a.numeric >> k) & 1u) && a.values[k] != b.values[k]) return false;
    return true;
  };
  for (int round = 0; round < 20000; ++round) {
    std::string tail;
    const int words = static_cast<int>(rng() % 6);
    for (int w = 0; w < words; ++w) {
      tail += ' ';
      tail += letters[rng() % letters.size()];
      if (rng() % 4 == 0) tail += '-';
      const int digits = static_cast<int>(rng() % 9);
      for (int d = 0; d < digits; ++d) tail += static_cast<char>('0' + rng() % 10);
      if (rng() % 2) {
        tail += '.';
        const int fraction = static_cast<int>(rng() % (rng() % 8 == 0 ? 14 : 6));
        for (int d = 0; d < fraction; ++d) tail += static_cast<char>('0' + rng() % 10);
      }
    }
    std::string word = "G";
    word += std::to_string(rng() % 4 == 0 ? rng() % 200000 : rng() % 4);
    const std::string line = word + tail;
    GcodeLine fast, general;
    parse_gcode_line(line, fast);
    parse_gcode_line(word + " " + tail, general);
    if (general.kind == LineKind::kError) {
      EXPECT_EQ(fast.kind, LineKind::kError) << line;
      continue;
    }
    EXPECT_TRUE(same(fast, general)) << line;
    EXPECT_TRUE(same(parse_gcode_line(line), general)) << line;
  }
}

}  // namespace
}  // namespace rolypoly::gcode

// read_parsed_lines (a file read in blocks on a second thread, its lines parsed there into
// compact records) hands the caller the same lines, numbers, parses and errors as
// split_parsed_lines over the same text on one thread.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "gcode/line_reader.h"
#include "support/run_command.h"

namespace rolypoly::gcode {
namespace {

struct Seen {
  std::string text, comment, name, free_text;
  std::size_t number = 0;
  LineKind kind = LineKind::kEmpty;
  char letter = 0;
  int code = -1, subcode = -1;
  std::uint32_t present = 0, numeric = 0;
  std::vector<double> values;
  bool has_line_number = false, has_checksum = false;
  std::size_t error_column = 0;

  static Seen of(const ParsedLine& l) {
    Seen s;
    const GcodeLine& g = l.parsed;
    s.text = std::string(l.text);
    s.comment = std::string(g.comment);
    s.name = std::string(g.name);
    s.free_text = std::string(g.text);
    s.number = l.number;
    s.kind = g.kind;
    s.letter = g.letter;
    s.code = g.number;
    s.subcode = g.subcode;
    s.present = g.present;
    s.numeric = g.numeric;
    for (unsigned k = 0; k < 26; ++k)
      if ((g.numeric >> k) & 1u) s.values.push_back(g.values[k]);
    s.has_line_number = g.line_number.has_value();
    s.has_checksum = g.checksum.has_value();
    s.error_column = g.error_column;
    return s;
  }
  bool operator==(const Seen&) const = default;
};

// Lines of every kind, many blocks' worth (a block is 256 KB), with over-long comments.
std::string mixed_text(std::size_t bytes, unsigned seed) {
  std::mt19937 rng(seed);
  std::string t;
  while (t.size() < bytes) {
    switch (rng() % 12) {
      case 0:
        t += ";TYPE:Perimeter\n";
        break;
      case 1:
        t += "; " + std::string(rng() % 3000, 'c') + "\n";  // over max_line_bytes at times
        break;
      case 2:
        t += "G1 X1.5 Y2 E.3 ; moved\r\n";
        break;
      case 3:
        t += "N12 G1 X3*" + std::to_string(rng() % 100) + "\n";
        break;
      case 4:
        t += "\n";
        break;
      case 5:
        t += "M117 hello there\n";
        break;
      case 6:
        t += "EXCLUDE_OBJECT_START NAME=a\n";
        break;
      case 7:
        t += "G1 X#\n";  // an error line
        break;
      default:
        t += "G1 X" + std::to_string(rng() % 300) + "." + std::to_string(rng() % 1000) + " Y" +
             std::to_string(rng() % 300) + " E" + std::to_string(rng() % 50) + ".12345\n";
    }
  }
  return t + "G1 X9 E1";  // the last line without its newline
}

std::vector<Seen> in_memory(const std::string& text, const LineLimits& limits,
                            std::size_t* truncated) {
  std::vector<Seen> out;
  Status s = split_parsed_lines(
      text, limits,
      [&](const ParsedLine& l) {
        out.push_back(Seen::of(l));
        return ok_status();
      },
      truncated);
  EXPECT_TRUE(s.ok());
  return out;
}

TEST(ReadParsedLines, HandsOverWhatTheInMemoryReaderReads) {
  test::TempDir dir;
  for (unsigned seed : {1u, 2u}) {
    const std::string text = mixed_text(std::size_t{3} << 20, seed);
    const std::string path = dir.file("mixed.gcode");
    std::ofstream(path, std::ios::binary) << text;
    LineLimits limits;
    limits.max_line_bytes = 1000;
    std::size_t truncated_memory = 0, truncated_file = 0;
    const std::vector<Seen> expected = in_memory(text, limits, &truncated_memory);
    std::vector<Seen> got;
    Status s = read_parsed_lines(
        path, limits,
        [&](const ParsedLine& l) {
          got.push_back(Seen::of(l));
          return ok_status();
        },
        {}, &truncated_file);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    EXPECT_GT(truncated_memory, 0u);
    EXPECT_EQ(truncated_file, truncated_memory);
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      ASSERT_TRUE(got[i] == expected[i]) << "line " << i + 1 << ": " << expected[i].text;
  }
}

TEST(ReadParsedLines, AnOverLongLineStopsAfterTheLinesBeforeIt) {
  test::TempDir dir;
  std::string text = mixed_text(std::size_t{1} << 20, 3);
  const std::size_t lines_before =
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  text += "\nG1" + std::string(5000, ' ') + "X1\nG1 X2\n";
  const std::string path = dir.file("long.gcode");
  std::ofstream(path, std::ios::binary) << text;
  LineLimits limits;
  limits.max_line_bytes = 1000;
  std::size_t seen = 0;
  Status s = read_parsed_lines(path, limits, [&](const ParsedLine& l) {
    seen = l.number;
    return ok_status();
  });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kLimit);
  EXPECT_EQ(s.error().where, "line " + std::to_string(lines_before + 1));
  EXPECT_EQ(seen, lines_before);
}

TEST(ReadParsedLines, TheCallersErrorStopsTheReading) {
  test::TempDir dir;
  const std::string path = dir.file("stop.gcode");
  std::ofstream(path, std::ios::binary) << mixed_text(std::size_t{4} << 20, 4);
  std::size_t calls = 0;
  Status s = read_parsed_lines(path, LineLimits{}, [&](const ParsedLine& l) -> Status {
    ++calls;
    if (l.number == 12345) return make_error(ErrorCode::kParse, "enough", "line 12345");
    return ok_status();
  });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "enough");
  EXPECT_EQ(calls, 12345u);
}

}  // namespace
}  // namespace rolypoly::gcode

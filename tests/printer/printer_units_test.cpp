// Unit tests of the pieces under the protocol engine: framing, reply parsing, the profile
// data in profiles/printers/ (every file there is loaded here), jobs and journals.
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "printer/gcode_line.h"
#include "printer/job.h"
#include "printer/journal.h"
#include "printer/profiles.h"
#include "printer/reply.h"

namespace rolypoly::printer {
namespace {

const std::filesystem::path kProfiles =
    std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles/printers";

TEST(PrinterFraming, ChecksumsMatchTheDocumentedExamples) {
  EXPECT_EQ(frame_line(0, "M110 N0"), "N0 M110 N0*125\n");
  EXPECT_EQ(frame_line(1, "G28"), "N1 G28*18\n");
  EXPECT_EQ(frame_line(3, "M105"), "N3 M105*36\n");
}

TEST(PrinterFraming, CommentsAreStrippedBeforeTheChecksum) {
  EXPECT_EQ(strip_comment("G1 X10 ; move"), "G1 X10");
  EXPECT_EQ(strip_comment("  G1 (travel) X10  "), "G1  X10");
  EXPECT_EQ(strip_comment("; only a comment"), "");
  EXPECT_EQ(strip_comment("M117 Hi\r"), "M117 Hi");
}

TEST(PrinterFraming, LinesOverNinetyFiveBytesAreRefused) {
  EXPECT_TRUE(check_sendable("G1 X1").ok());
  const std::string long_line = "M117 " + std::string(85, 'a');
  EXPECT_FALSE(check_sendable(long_line).ok());
  EXPECT_LE(frame_line(9999999, "M117 " + std::string(70, 'a')).size(), kMaxFramedBytes);
  EXPECT_TRUE(check_sendable("M117 " + std::string(70, 'a')).ok());
  EXPECT_FALSE(check_sendable("M117 caf\xc3\xa9").ok());
  EXPECT_FALSE(check_sendable("M117 a*b").ok());
  EXPECT_FALSE(check_sendable("").ok());
}

TEST(PrinterFraming, CommandWordIgnoresCaseAndMissingSpaces) {
  EXPECT_EQ(command_word("g1x10"), "G1");
  EXPECT_EQ(command_word("M109 S200"), "M109");
  EXPECT_EQ(command_word("M862.3 P \"MK3S\""), "M862.3");
}

TEST(PrinterReply, ClassifiesEveryDocumentedLine) {
  EXPECT_EQ(parse_reply("ok").kind, ReplyKind::kOk);
  auto adv = parse_reply("ok N12 P15 B3");
  EXPECT_EQ(adv.number, 12);
  EXPECT_EQ(adv.planner_free, 15);
  EXPECT_EQ(adv.buffer_free, 3);
  auto t = parse_reply("ok T:210.5 /210.0 B:60.1 /60.0 @:127 B@:0");
  ASSERT_TRUE(t.temperatures.hotend_c.has_value());
  EXPECT_DOUBLE_EQ(*t.temperatures.hotend_c, 210.5);
  EXPECT_DOUBLE_EQ(*t.temperatures.bed_target_c, 60.0);
  for (const char* s : {"Resend: 7", "Resend:7", "rs 7", "rs N7", "RESEND: 7"}) {
    auto r = parse_reply(s);
    EXPECT_EQ(r.kind, ReplyKind::kResend) << s;
    EXPECT_EQ(r.number, 7) << s;
  }
  EXPECT_EQ(parse_reply("Error:checksum mismatch, Last Line: 5").error, ErrorKind::kChecksum);
  EXPECT_EQ(parse_reply("Error:Line Number is not Last Line Number+1, Last Line: 5").error,
            ErrorKind::kLineNumber);
  EXPECT_EQ(parse_reply("Error:No Checksum with line number, Last Line: 5").error,
            ErrorKind::kNoChecksum);
  EXPECT_EQ(parse_reply("Error:No Line Number with checksum, Last Line: 5").error,
            ErrorKind::kNoLineNumber);
  for (const char* s :
       {"Error:Printer halted. kill() called!",
        "Error:Printer stopped due to errors. Fix the error and use M999 to restart.",
        "Error:MAXTEMP triggered", "Error:MINTEMP", "Error:Thermal Runaway, system stopped!",
        "Error:Heating failed", "!! Shutdown due to webhooks request"}) {
    EXPECT_EQ(parse_reply(s).kind, ReplyKind::kFatal) << s;
  }
  EXPECT_EQ(parse_reply("echo:Unknown command: \"M9\"").kind, ReplyKind::kEcho);
  EXPECT_EQ(parse_reply("echo:busy: processing").kind, ReplyKind::kBusy);
  EXPECT_EQ(parse_reply("busy: paused for user").kind, ReplyKind::kBusy);
  EXPECT_EQ(parse_reply(" T:20.0 /0.0 B:20.0 /0.0 @:0 B@:0").kind, ReplyKind::kTemperature);
  EXPECT_EQ(parse_reply("start").kind, ReplyKind::kStart);
  auto a = parse_reply("//action:cancel");
  EXPECT_EQ(a.kind, ReplyKind::kAction);
  EXPECT_EQ(a.name, "cancel");
  auto cap = parse_reply("Cap:AUTOREPORT_TEMP:1");
  EXPECT_EQ(cap.kind, ReplyKind::kCapability);
  EXPECT_EQ(cap.name, "AUTOREPORT_TEMP");
  EXPECT_TRUE(cap.flag);
  auto fw =
      parse_reply("FIRMWARE_NAME:Marlin 2.1.2.1 (Jan 1) SOURCE_CODE_URL:x PROTOCOL_VERSION:1.0");
  EXPECT_EQ(fw.kind, ReplyKind::kFirmware);
  EXPECT_EQ(fw.name, "Marlin 2.1.2.1 (Jan 1)");
}

TEST(PrinterReply, GarbageNeverParsesAsOkOrResend) {
  for (const char* s : {"o\x81", "okok", "Resend: 1x", "rs", "Resend:", "ok\x80", "\xff\xfe"}) {
    auto r = parse_reply(s);
    EXPECT_NE(r.kind, ReplyKind::kOk) << s;
    EXPECT_NE(r.kind, ReplyKind::kResend) << s;
  }
}

TEST(PrinterReply, RandomBytesNeverCrash) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20000; ++i) {
    std::string s(rng() % 40, '\0');
    for (char& c : s) c = static_cast<char>(rng());
    (void)parse_reply(s);
    (void)parse_temperatures(s);
  }
  SUCCEED();
}

// The two files of profiles/printers/ that the printer host reads (the printers' bed sizes
// there belong to the slicer side and are loaded by its tests).
TEST(PrinterProfiles, UsbIdsAndFirmwareProfilesLoad) {
  auto t = UsbIdTable::load((kProfiles / "usb_ids.json").string());
  ASSERT_TRUE(t.ok()) << t.error().describe();
  EXPECT_GE(t->devices().size(), 25u);
  auto p = load_firmware_profiles((kProfiles / "firmware.json").string());
  ASSERT_TRUE(p.ok()) << p.error().describe();
  EXPECT_TRUE(p->count("marlin") && p->count("unknown"));
}

TEST(PrinterProfiles, UsbTableMatchesTheDocumentedBoards) {
  auto t = UsbIdTable::load((kProfiles / "usb_ids.json").string());
  ASSERT_TRUE(t.ok());
  ASSERT_NE(t->match(0x2c99, 0x0002), nullptr);
  EXPECT_EQ(t->match(0x2c99, 0x0002)->name, "Prusa i3 MK3(S)");
  EXPECT_TRUE(t->match(0x2341, 0x0042)->resets_on_open);
  EXPECT_EQ(t->match(0x1d50, 0x60ec)->firmware, "reprapfirmware");
  EXPECT_EQ(t->match(0x1234, 0x5678), nullptr);
  auto profiles = load_firmware_profiles((kProfiles / "firmware.json").string());
  ASSERT_TRUE(profiles.ok());
  for (const auto& d : t->devices()) {
    EXPECT_TRUE(profiles->count(d.firmware))
        << d.name << " names an unknown profile " << d.firmware;
  }
  EXPECT_FALSE(profiles->at("reprapfirmware").asks_resend);
  EXPECT_FALSE(profiles->at("prusa-buddy").resend_sends_ok);
}

TEST(PrinterProfiles, MalformedTablesAreErrorsNotExceptions) {
  EXPECT_FALSE(UsbIdTable::parse("{").ok());
  EXPECT_FALSE(UsbIdTable::parse("{\"devices\": [{\"vid\": 1}]}").ok());
  EXPECT_FALSE(UsbIdTable::parse("[]").ok());
}

TEST(PrinterJob, ReadsLayersEstimateAndStripsComments) {
  auto job = parse_job(
      "; generated\nM104 S200\nG28 ; home\n;LAYER_CHANGE\n;Z:0.2\nG1 Z0.2\nG1 X1 E1\n"
      ";LAYER_CHANGE\n;Z:0.4\nG1 Z0.4\nM110 N5\nG1 X2 E2\n"
      "; estimated printing time (normal mode) = 1h 2m 3s\n");
  ASSERT_TRUE(job.ok());
  EXPECT_EQ(job->commands, (std::vector<std::string>{"M104 S200", "G28", "G1 Z0.2", "G1 X1 E1",
                                                     "G1 Z0.4", "G1 X2 E2"}));
  ASSERT_EQ(job->layers.size(), 2u);
  EXPECT_EQ(job->layers[1].first_command, 4);
  EXPECT_DOUBLE_EQ(job->layers[1].z_mm, 0.4);
  ASSERT_TRUE(job->estimated_s.has_value());
  EXPECT_DOUBLE_EQ(*job->estimated_s, 3723);
  EXPECT_EQ(job->source_lines[1], 3);
}

TEST(PrinterJob, AnUnsendableLineIsAnErrorWithItsLineNumber) {
  auto job = parse_job("G28\nM117 " + std::string(100, 'x') + "\n", "toy.gcode");
  ASSERT_FALSE(job.ok());
  EXPECT_NE(job.error().describe().find("toy.gcode:2"), std::string::npos)
      << job.error().describe();
}

TEST(PrinterJob, ResumeRestoresTemperaturesModesAndPosition) {
  auto job = parse_job(
      "M140 S60\nM104 S215\nM190 S60\nM109 S215\nG90\nM83\n;LAYER_CHANGE\n;Z:0.2\nG1 Z0.2 F600\n"
      "G1 X10 Y20 E1 F1200\nM106 S128\n;LAYER_CHANGE\n;Z:0.4\nG1 Z0.4\nG1 X30 Y40 E1\n");
  ASSERT_TRUE(job.ok());
  auto r = resume_from_layer(*job, 1, 0.4);
  ASSERT_TRUE(r.ok());
  const auto& c = r->job.commands;
  const std::vector<std::string> preamble(c.begin(), c.begin() + static_cast<long>(r->preamble));
  EXPECT_EQ(preamble, (std::vector<std::string>{"M140 S60", "M104 S215", "M190 S60", "M109 S215",
                                                "G92 Z0.400", "G91", "G1 Z2 F600", "G90", "G28 X Y",
                                                "M83", "M106 S128", "G1 X10.000 Y20.000 F7800",
                                                "G1 Z0.400 F600", "G1 F1200"}));
  EXPECT_EQ(std::vector<std::string>(c.begin() + static_cast<long>(r->preamble), c.end()),
            (std::vector<std::string>{"G1 Z0.4", "G1 X30 Y40 E1"}));
  EXPECT_EQ(r->skipped, 9);
  EXPECT_FALSE(resume_from_layer(*job, 5).ok());
}

// Resume from the first unacknowledged command: the expected state is worked out by hand
// from the file (position and E after "G1 X15 Y20 E2.0"), not by the code under test.
TEST(PrinterJob, ResumeFromACommandRestoresItsPositionAndExtrusionExactly) {
  auto job = parse_job(
      "M140 S60\nM104 S215\nG28\nG90\nM82\nG92 E0\n;LAYER_CHANGE\n;Z:0.2\nG1 Z0.2 F600\n"
      "G1 X10 Y20 E1.5 F1200\nG1 X15 Y20 E2.0\nG1 X15 Y25 E2.25\nG1 X10 Y25 E2.75\n");
  ASSERT_TRUE(job.ok());
  ASSERT_EQ(job->commands[9], "G1 X15 Y25 E2.25");
  auto r = resume_from_command(*job, 9);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const auto& c = r->job.commands;
  const std::vector<std::string> preamble(c.begin(), c.begin() + static_cast<long>(r->preamble));
  EXPECT_EQ(preamble, (std::vector<std::string>{
                          "M140 S60", "M104 S215", "M190 S60", "M109 S215", "G92 Z0.200", "G91",
                          "G1 Z2 F600", "G90", "G28 X Y", "M82", "G92 E2.000", "M107",
                          "G1 X15.000 Y20.000 F7800", "G1 Z0.200 F600", "G1 F1200"}));
  EXPECT_EQ(std::vector<std::string>(c.begin() + static_cast<long>(r->preamble), c.end()),
            (std::vector<std::string>{"G1 X15 Y25 E2.25", "G1 X10 Y25 E2.75"}));
  EXPECT_EQ(r->skipped, 9) << "nothing re-run, nothing skipped";
  ASSERT_EQ(r->job.layers.size(), 1u);
  EXPECT_EQ(r->job.layers[0].first_command, static_cast<std::int64_t>(r->preamble));
  EXPECT_FALSE(resume_from_command(*job, 13).ok());
  EXPECT_FALSE(resume_from_command(*job, -1).ok());
}

TEST(PrinterJob, APauseKeepsTheCommentThatSaysWhatItIsFor) {
  // The block `rolypoly design --weight-pocket` puts in (src/gcode/pause_insert.cpp).
  auto job = parse_job(
      "G1 X1\n; rolypoly: pause to insert the weight (12.7 mm steel ball, 8.42 g) into the "
      "base's cavity\nM117 Insert weight\nM0\n; rolypoly: end of pause\nG1 X2\nM600\n");
  ASSERT_TRUE(job.ok());
  ASSERT_EQ(job->commands[2], "M0");
  ASSERT_EQ(job->pause_notes.count(2), 1u);
  EXPECT_NE(job->pause_notes.at(2).find("insert the weight (12.7 mm steel ball, 8.42 g)"),
            std::string::npos)
      << job->pause_notes.at(2);
  EXPECT_EQ(job->pause_notes.count(4), 0u) << "a pause with no comment before it has no note";
  EXPECT_FALSE(job->has_progress_commands);
  EXPECT_TRUE(parse_job("M73 P0 R10\nG1 X1\n")->has_progress_commands);
}

TEST(PrinterJournal, RoundTripsAndSurvivesATornLastLine) {
  const auto path = std::filesystem::temp_directory_path() / "rolypoly_journal_unit.txt";
  {
    JournalWriter w;
    ASSERT_TRUE(w.open(path.string(), "my toy.gcode", 1000).ok());
    w.ack(100, 2, 0.6);
    w.ack(250, 5, 1.2);
  }
  { std::ofstream(path, std::ios::app) << "ack 3"; }
  auto r = read_journal(path.string());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->job_path, "my toy.gcode");
  EXPECT_EQ(r->commands, 1000);
  EXPECT_EQ(r->acknowledged, 250);
  EXPECT_EQ(r->layer, 5);
  EXPECT_DOUBLE_EQ(r->z_mm, 1.2);
  EXPECT_TRUE(r->outcome.empty());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rolypoly::printer

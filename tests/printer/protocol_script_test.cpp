// Replays a scripted printer conversation against the protocol engine. Script lines:
//   # comment                       config key=value ...        @ <ms>   (set the clock, tick)
//   ! connect | job A | B | C | cancel | pause | resume | estop | send CMD | query CMD |
//     answer N | disconnect
//   ! handshake [firmware name]     (connect, M110, M115 answered by that firmware)
//   > N5 G1 X1     the host sent this line next (framed with its checksum unless it holds *)
//   < ok           the printer says this
//   ? kind [text]  an event of that kind follows (others are skipped); text must be contained
//                  in its text, number and (kPrompt, kQueryDone) its lines joined by '|'
//   = state        the engine is in this state;  = acked N   N job lines are acknowledged
// Strict: everything the host sends must be expected by a `>` line before the next step.

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "printer/gcode_line.h"
#include "printer/protocol.h"

namespace rolypoly::printer::testing {
namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && s[i] == ' ') ++i;
  return s.substr(i);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(trim(item));
  return out;
}

// "\x81" in a `<` line stands for that byte.
std::string unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 3 < s.size() && s[i + 1] == 'x') {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 2, 2), nullptr, 16)));
      i += 3;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

long to_long(const std::string& s) {
  long v = 0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

// "N5 G1 X1" → framed with checksum; anything holding '*' or not numbered is literal.
std::string expected_line(const std::string& text) {
  if (text.find('*') != std::string::npos || text.empty() || text[0] != 'N') return text;
  const std::size_t space = text.find(' ');
  if (space == std::string::npos) return text;
  std::string framed = frame_line(to_long(text.substr(1, space - 1)), text.substr(space + 1));
  framed.pop_back();
  return framed;
}

void apply_config(ProtocolConfig& c, const std::string& key, const std::string& value) {
  if (key == "flow") {
    c.flow = value == "window" ? FlowMode::kWindow
             : value == "stop" ? FlowMode::kStopAndWait
                               : FlowMode::kAuto;
  } else if (key == "command_buffer") {
    c.command_buffer = static_cast<int>(to_long(value));
  } else if (key == "rx") {
    c.rx_buffer_bytes = static_cast<int>(to_long(value));
  } else if (key == "resend_ok") {
    c.resend_sends_ok = value == "1";
  } else if (key == "asks_resend") {
    c.asks_resend = value == "1";
  } else if (key == "detect") {
    c.detect_firmware = value == "1";
  } else if (key == "timeout") {
    c.ok_timeout_ms = to_long(value);
  } else if (key == "long_timeout") {
    c.long_ok_timeout_ms = to_long(value);
  } else if (key == "probes") {
    c.max_probes = static_cast<int>(to_long(value));
  } else if (key == "max_resends") {
    c.max_resends_per_line = static_cast<int>(to_long(value));
  } else if (key == "episodes") {
    c.max_resend_episodes = static_cast<int>(to_long(value));
  } else if (key == "temp_interval") {
    c.temperature_interval_s = static_cast<int>(to_long(value));
  } else if (key == "handshake_retry") {
    c.handshake_retry_ms = to_long(value);
  } else if (key == "handshake_attempts") {
    c.handshake_attempts = static_cast<int>(to_long(value));
  } else if (key == "quiet") {
    c.connect_quiet_ms = to_long(value);
  } else if (key == "drain_max") {
    c.connect_drain_max_ms = to_long(value);
  } else if (key == "grace") {
    c.error_grace_ms = to_long(value);
  } else if (key == "resyncs") {
    c.max_resyncs = static_cast<int>(to_long(value));
  }
}

class Replay {
 public:
  explicit Replay(std::string path) : path_(std::move(path)) {}

  ::testing::AssertionResult run() {
    std::ifstream in(path_);
    if (!in) return ::testing::AssertionFailure() << "cannot open " << path_;
    std::string raw;
    std::vector<std::string> lines;
    while (std::getline(in, raw)) lines.push_back(raw);
    for (line_no_ = 1; line_no_ <= lines.size(); ++line_no_) {
      std::string line = lines[line_no_ - 1];
      while (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      if (!step(line)) return failure_;
    }
    collect();
    if (!pending_.empty()) {
      fail("unexpected line sent at end: " + pending_.front());
      return failure_;
    }
    return ::testing::AssertionSuccess();
  }

 private:
  bool step(const std::string& line) {
    const char op = line[0];
    const std::string arg = trim(line.substr(line.size() > 1 ? 2 : 1));
    if (op == '>') {
      collect();
      const std::string want = expected_line(arg);
      if (pending_.empty())
        return fail("expected the host to send '" + want + "', it sent nothing");
      if (pending_.front() != want) {
        return fail("expected the host to send '" + want + "', it sent '" + pending_.front() + "'");
      }
      pending_.erase(pending_.begin());
      return true;
    }
    // The host may not send anything unexpected before the printer speaks or time passes.
    if ((op == '<' || op == '@' || op == '!') && !check_drained()) return false;
    switch (op) {
      case '<': {
        if (!protocol_) return fail("'<' before any engine exists");
        protocol_->receive(unescape(arg) + "\n", now_);
        return true;
      }
      case '@':
        now_ = to_long(arg);
        engine().tick(now_);
        return true;
      case '!':
        return action(arg);
      case '?':
        return expect_event(arg);
      case '=':
        return expect_state(arg);
      case 'c':
        if (line.rfind("config", 0) == 0) {
          if (protocol_) return fail("config after the engine started");
          for (const auto& kv : split(trim(line.substr(6)), ' ')) {
            const std::size_t eq = kv.find('=');
            if (eq != std::string::npos) apply_config(config_, kv.substr(0, eq), kv.substr(eq + 1));
          }
          return true;
        }
        [[fallthrough]];
      default:
        return fail("unknown script line: " + line);
    }
  }

  Protocol& engine() {
    if (!protocol_) protocol_ = std::make_unique<Protocol>(config_);
    return *protocol_;
  }

  bool action(const std::string& arg) {
    const std::size_t space = arg.find(' ');
    const std::string verb = arg.substr(0, space);
    const std::string rest = space == std::string::npos ? "" : trim(arg.substr(space + 1));
    Protocol& p = engine();
    if (verb == "connect") {
      p.connect(now_);
    } else if (verb == "handshake") {
      p.connect(now_);
      const std::string name = rest.empty() ? "Marlin 2.1.2.1" : rest;
      return step("> N0 M110 N0*125") && step("< ok") && step("> N1 M115") &&
             step("< FIRMWARE_NAME:" + name + " SOURCE_CODE_URL:example PROTOCOL_VERSION:1.0") &&
             step("< ok") && step("? connected") && step("= ready");
    } else if (verb == "job") {
      std::vector<std::string> commands;
      for (const auto& c : split(rest, '|')) commands.push_back(strip_comment(c));
      Status s = p.start_job(std::move(commands), now_);
      if (!s.ok()) return fail("start_job failed: " + s.error().message);
    } else if (verb == "cancel") {
      p.cancel(now_);
    } else if (verb == "pause") {
      p.pause();
    } else if (verb == "resume") {
      p.resume(now_);
    } else if (verb == "estop") {
      p.emergency_stop(now_);
    } else if (verb == "send") {
      p.send_command(rest, now_);
    } else if (verb == "query") {
      p.query(rest, now_);
    } else if (verb == "answer") {
      p.answer_prompt(static_cast<int>(to_long(rest)), now_);
    } else if (verb == "disconnect") {
      p.disconnected(rest);
    } else {
      return fail("unknown action: " + verb);
    }
    return true;
  }

  bool expect_event(const std::string& arg) {
    const std::size_t space = arg.find(' ');
    const std::string kind = arg.substr(0, space);
    const std::string text = space == std::string::npos ? "" : trim(arg.substr(space + 1));
    for (auto& e : engine().take_events()) events_.push_back(std::move(e));
    while (!events_.empty()) {
      Event e = std::move(events_.front());
      events_.erase(events_.begin());
      if (kind != to_string(e.kind)) continue;
      std::string full =
          e.text + " " + std::to_string(e.number) + " " +
          (e.kind == EventKind::kFailed ? std::string(to_string(engine().failure().error().code))
                                        : std::string());
      for (const std::string& l : e.lines) full += "|" + l;
      if (!text.empty() && full.find(text) == std::string::npos) {
        return fail("event " + kind + " was '" + full + "', expected it to hold '" + text + "'");
      }
      return true;
    }
    return fail("expected an event '" + arg + "'");
  }

  bool expect_state(const std::string& arg) {
    if (arg.rfind("acked ", 0) == 0) {
      const long want = to_long(arg.substr(6));
      if (engine().job_acked() != want) {
        return fail("expected " + std::to_string(want) + " acked job lines, have " +
                    std::to_string(engine().job_acked()));
      }
      return true;
    }
    if (arg == "window" || arg == "stop-and-wait") {
      const bool window = engine().flow() == FlowMode::kWindow;
      if (window != (arg == "window")) return fail("flow is not " + arg);
      return true;
    }
    if (arg != to_string(engine().state())) {
      return fail("expected state " + arg + ", is " + to_string(engine().state()));
    }
    return true;
  }

  void collect() {
    if (!protocol_) return;
    partial_ += protocol_->take_output();
    std::size_t nl;
    while ((nl = partial_.find('\n')) != std::string::npos) {
      pending_.push_back(partial_.substr(0, nl));
      partial_.erase(0, nl + 1);
    }
  }

  bool check_drained() {
    collect();
    if (!pending_.empty()) return fail("unexpected line sent: '" + pending_.front() + "'");
    return true;
  }

  bool fail(const std::string& why) {
    failure_ = ::testing::AssertionFailure() << path_ << ":" << line_no_ << ": " << why;
    return false;
  }

  std::string path_;
  std::size_t line_no_ = 0;
  ProtocolConfig config_ = [] {
    ProtocolConfig c;
    c.temperature_interval_s = 0;  // scripts poll temperatures only when they say so
    c.connect_quiet_ms = 0;        // and read a banner before M110 only when they say so
    return c;
  }();
  std::unique_ptr<Protocol> protocol_;
  TimeMs now_ = 0;
  std::string partial_;
  std::vector<std::string> pending_;
  std::vector<Event> events_;
  ::testing::AssertionResult failure_ = ::testing::AssertionSuccess();
};

}  // namespace

::testing::AssertionResult run_conversation(const std::string& path) { return Replay(path).run(); }

}  // namespace rolypoly::printer::testing

namespace {

std::vector<std::string> conversation_files() {
  std::vector<std::string> files;
  const std::filesystem::path dir =
      std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "tests/printer/data/conversations";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".txt") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

class ProtocolConversation : public ::testing::TestWithParam<std::string> {};

TEST_P(ProtocolConversation, ReplaysExactly) {
  EXPECT_TRUE(rolypoly::printer::testing::run_conversation(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(ProtocolScripts, ProtocolConversation,
                         ::testing::ValuesIn(conversation_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = std::filesystem::path(info.param).stem().string();
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

TEST(ProtocolConversation, EveryRuleHasAScript) { EXPECT_GE(conversation_files().size(), 15u); }

}  // namespace

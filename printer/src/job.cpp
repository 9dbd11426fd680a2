#include "printer/job.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "printer/gcode_line.h"

namespace rolypoly::printer {
namespace {

std::optional<double> number_after(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc()) return std::nullopt;
  return v;
}

std::optional<double> word(const std::string& command, char letter) {
  for (std::size_t i = 0; i < command.size(); ++i) {
    const char c = command[i];
    if ((c == letter || c == letter + ('a' - 'A')) &&
        (i == 0 || command[i - 1] == ' ' || (command[i - 1] >= '0' && command[i - 1] <= '9'))) {
      if (i == 0) continue;  // the command letter itself
      return number_after(std::string_view(command).substr(i + 1));
    }
  }
  return std::nullopt;
}

// "1d 2h 3m 4s" → seconds.
std::optional<double> parse_duration(std::string_view s) {
  double total = 0;
  bool any = false;
  while (!s.empty()) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc()) break;
    s.remove_prefix(static_cast<std::size_t>(p - s.data()));
    if (s.empty()) break;
    const char unit = s.front();
    s.remove_prefix(1);
    total += v * (unit == 'd' ? 86400 : unit == 'h' ? 3600 : unit == 'm' ? 60 : 1);
    any = true;
  }
  if (!any) return std::nullopt;
  return total;
}

bool is_pause_word(const std::string& w) {
  return w == "M0" || w == "M1" || w == "M25" || w == "M125" || w == "M226" || w == "M600" ||
         w == "M601";
}

}  // namespace

Result<Job> parse_job(std::string_view text, std::string_view name) {
  Job job;
  long line_no = 0;
  std::string last_comment;  // the latest comment line, while only a few lines old
  long last_comment_line = -10;
  bool marker_layers = false;
  double max_z = -1;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (raw.starts_with(";LAYER_CHANGE") || raw.starts_with(";LAYER:")) {
      marker_layers = true;
      job.layers.push_back({static_cast<std::int64_t>(job.commands.size()), max_z < 0 ? 0 : max_z});
      continue;
    }
    if (raw.starts_with(";Z:") && marker_layers && !job.layers.empty()) {
      if (auto z = number_after(raw.substr(3))) job.layers.back().z_mm = *z;
      continue;
    }
    if (raw.starts_with("; estimated printing time")) {
      const std::size_t eq = raw.find('=');
      if (eq != std::string_view::npos && !job.estimated_s) {
        job.estimated_s = parse_duration(raw.substr(eq + 1));
      }
      continue;
    }
    if (raw.starts_with(";TIME:") && !job.estimated_s) {
      job.estimated_s = number_after(raw.substr(6));
      continue;
    }
    std::string command = strip_comment(raw);
    if (command.empty()) {
      std::size_t semi = raw.find(';');
      if (semi != std::string_view::npos) {
        std::string_view note = raw.substr(semi + 1);
        while (!note.empty() && (note.front() == ' ' || note.front() == ';')) note.remove_prefix(1);
        while (!note.empty() && (note.back() == '\r' || note.back() == ' ')) note.remove_suffix(1);
        if (!note.empty()) {
          last_comment = std::string(note);
          last_comment_line = line_no;
        }
      }
      continue;
    }
    const std::string w = command_word(command);
    if (w == "M110") continue;
    if (w == "M73") job.has_progress_commands = true;
    if (is_pause_word(w) && line_no - last_comment_line <= 3) {
      job.pause_notes[static_cast<std::int64_t>(job.commands.size())] = last_comment;
    }
    // A comment explains the pause right after it; messages (M117) may stand between them.
    if (w != "M117" && w != "M118") last_comment_line = -10;
    Status s = check_sendable(command);
    if (!s.ok()) {
      return make_error(ErrorCode::kParse, s.error().message, fmt::format("{}:{}", name, line_no));
    }
    if ((w == "G0" || w == "G1") && !marker_layers) {
      if (auto z = word(command, 'Z'); z && *z > max_z + 1e-9) {
        max_z = *z;
        job.layers.push_back({static_cast<std::int64_t>(job.commands.size()), *z});
      }
    } else if ((w == "G0" || w == "G1") && marker_layers) {
      if (auto z = word(command, 'Z')) max_z = std::max(max_z, *z);
    }
    job.commands.push_back(std::move(command));
    job.source_lines.push_back(line_no);
  }
  return job;
}

Result<Job> load_job(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, fmt::format("cannot read {}", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_job(ss.str(), path);
}

JobState state_before(const Job& job, std::int64_t index) {
  JobState st;
  apply_commands(job, 0, index, st);
  return st;
}

void apply_commands(const Job& job, std::int64_t from, std::int64_t to, JobState& st) {
  const auto n = std::min<std::int64_t>(to, static_cast<std::int64_t>(job.commands.size()));
  for (std::int64_t i = std::max<std::int64_t>(0, from); i < n; ++i) {
    const std::string& c = job.commands[static_cast<std::size_t>(i)];
    const std::string w = command_word(c);
    if (w == "M104" || w == "M109") {
      if (auto s = word(c, 'S')) st.hotend_c = *s;
    } else if (w == "M140" || w == "M190") {
      if (auto s = word(c, 'S')) st.bed_c = *s;
    } else if (w == "M106") {
      st.fan = word(c, 'S').value_or(255);
    } else if (w == "M107") {
      st.fan = 0;
    } else if (w == "G90") {
      st.absolute = true;
      st.absolute_e = true;
    } else if (w == "G91") {
      st.absolute = false;
      st.absolute_e = false;
    } else if (w == "M82") {
      st.absolute_e = true;
    } else if (w == "M83") {
      st.absolute_e = false;
    } else if (w == "G92") {
      if (auto v = word(c, 'X')) st.x = *v;
      if (auto v = word(c, 'Y')) st.y = *v;
      if (auto v = word(c, 'Z')) st.z = *v;
      if (auto v = word(c, 'E')) st.e = *v;
    } else if (w == "G0" || w == "G1" || w == "G2" || w == "G3") {
      auto apply = [](double& axis, std::optional<double> v, bool absolute) {
        if (v) axis = absolute ? *v : axis + *v;
      };
      apply(st.x, word(c, 'X'), st.absolute);
      apply(st.y, word(c, 'Y'), st.absolute);
      apply(st.z, word(c, 'Z'), st.absolute);
      apply(st.e, word(c, 'E'), st.absolute_e);
      if (auto f = word(c, 'F')) st.feed = *f;
    }
  }
}

int layer_of(const Job& job, std::int64_t index) {
  int layer = 0;
  for (std::size_t i = 0; i < job.layers.size(); ++i) {
    if (job.layers[i].first_command <= index) layer = static_cast<int>(i);
  }
  return layer;
}

namespace {

// The restore preamble and the rest of the file from `index`; `lower_to_mm` is the height
// the nozzle goes back down to.
ResumedJob resumed_from(const Job& job, std::int64_t index, double stopped_z_mm,
                        double lower_to_mm) {
  const JobState st = state_before(job, index);
  ResumedJob r;
  auto& c = r.job.commands;
  auto f = [](double v) { return fmt::format("{:.3f}", v); };
  if (st.bed_c > 0) c.push_back(fmt::format("M140 S{:.0f}", st.bed_c));
  if (st.hotend_c > 0) c.push_back(fmt::format("M104 S{:.0f}", st.hotend_c));
  if (st.bed_c > 0) c.push_back(fmt::format("M190 S{:.0f}", st.bed_c));
  if (st.hotend_c > 0) c.push_back(fmt::format("M109 S{:.0f}", st.hotend_c));
  // The nozzle is where the job stopped; homing Z would drive it into the print.
  c.push_back("G92 Z" + f(stopped_z_mm));
  c.push_back("G91");
  c.push_back("G1 Z2 F600");
  c.push_back("G90");
  c.push_back("G28 X Y");
  c.push_back(st.absolute_e ? "M82" : "M83");
  if (st.absolute_e) c.push_back("G92 E" + f(st.e));
  c.push_back(st.fan > 0 ? fmt::format("M106 S{:.0f}", st.fan) : std::string("M107"));
  c.push_back(fmt::format("G1 X{} Y{} F7800", f(st.x), f(st.y)));
  c.push_back(fmt::format("G1 Z{} F600", f(lower_to_mm)));
  c.push_back(fmt::format("G1 F{:.0f}", st.feed));
  if (!st.absolute) c.push_back("G91");
  r.preamble = c.size();
  r.skipped = index;
  r.job.source_lines.assign(r.preamble, 0);
  for (std::size_t i = static_cast<std::size_t>(index); i < job.commands.size(); ++i) {
    c.push_back(job.commands[i]);
    r.job.source_lines.push_back(job.source_lines[i]);
  }
  const auto shift = static_cast<std::int64_t>(r.preamble) - index;
  if (!job.layers.empty()) {
    // The layer the resume starts in begins, in the resumed job, at its first file command.
    for (std::size_t i = static_cast<std::size_t>(layer_of(job, index)); i < job.layers.size();
         ++i) {
      const Layer& l = job.layers[i];
      r.job.layers.push_back({std::max(l.first_command, index) + shift, l.z_mm});
    }
  }
  for (const auto& [i, note] : job.pause_notes) {
    if (i >= index) r.job.pause_notes[i + shift] = note;
  }
  r.job.estimated_s = job.estimated_s;
  r.job.has_progress_commands = job.has_progress_commands;
  return r;
}

}  // namespace

Result<ResumedJob> resume_from_command(const Job& job, std::int64_t index,
                                       std::optional<double> stopped_z_mm) {
  if (index < 0 || index >= static_cast<std::int64_t>(job.commands.size())) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("command {} does not exist; the file has {} commands", index + 1,
                                  job.commands.size()));
  }
  const double z = state_before(job, index).z;
  return resumed_from(job, index, stopped_z_mm.value_or(z), z);
}

Result<ResumedJob> resume_from_layer(const Job& job, int layer,
                                     std::optional<double> stopped_z_mm) {
  if (layer < 0 || static_cast<std::size_t>(layer) >= job.layers.size()) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("layer {} does not exist; the file has layers 0 to {}", layer,
                                  static_cast<long>(job.layers.size()) - 1));
  }
  const Layer& l = job.layers[static_cast<std::size_t>(layer)];
  const JobState st = state_before(job, l.first_command);
  return resumed_from(job, l.first_command, stopped_z_mm.value_or(l.z_mm), std::max(st.z, l.z_mm));
}

}  // namespace rolypoly::printer

#pragma once
// A print job read from G-code text: the commands to send (comments stripped, ready to
// frame), where each came from, its layers, the slicer's time estimate, and what it takes to
// resume it from a layer (temperatures, modes, fan and position restored).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace rolypoly::printer {

struct Layer {
  std::int64_t first_command = 0;  // index into Job::commands
  double z_mm = 0;
};

struct Job {
  std::vector<std::string> commands;
  std::vector<long> source_lines;      // 1-based line in the file of each command
  std::vector<Layer> layers;           // from ;LAYER_CHANGE / ;LAYER: markers, else Z moves
  std::optional<double> estimated_s;   // "; estimated printing time", ";TIME:"
  bool has_progress_commands = false;  // the file sets the display's progress itself (M73)
  // What a pause (M0, M1, M25, M125, M226, M600, M601) is for, from the comment before it:
  // "; rolypoly: pause to insert the weight (12.7 mm steel ball, 8.42 g) ...". By command.
  std::map<std::int64_t, std::string> pause_notes;
};

// Never throws; an unsendable line (too long framed, non-ASCII, '*') is an error naming
// its line. M110 lines are dropped: they would break the host's numbering.
Result<Job> parse_job(std::string_view text, std::string_view name = "job");
Result<Job> load_job(const std::string& path);

// The machine state just before command `index`, replayed from the file.
struct JobState {
  double hotend_c = 0, bed_c = 0, fan = 0;
  bool absolute = true, absolute_e = true;
  double x = 0, y = 0, z = 0, e = 0, feed = 1500;
};
JobState state_before(const Job& job, std::int64_t index);
// Moves `state` from before command `from` to before command `to` (from <= to).
void apply_commands(const Job& job, std::int64_t from, std::int64_t to, JobState& state);

// A job that resumes at `layer` (0-based): heat up, restore the Z the printer stopped at
// (`stopped_z_mm`, from the journal; the layer's Z when unknown), lift, home X and Y only,
// restore extrusion mode, E, fan and modes, move over the layer's start and lower onto it,
// then the rest of the file. first_command of the result's layer 0 is the layer's first
// original command; `skipped` is how many original commands are not resent.
struct ResumedJob {
  Job job;
  std::int64_t skipped = 0;
  std::size_t preamble = 0;  // commands before the original ones
};
Result<ResumedJob> resume_from_layer(const Job& job, int layer,
                                     std::optional<double> stopped_z_mm = std::nullopt);
// The same from command `index` (0-based), the first one the printer had not acknowledged:
// the nozzle goes back to where the command before it left it, with the extrusion state
// of that moment, and the file goes on from `index` — nothing re-run, nothing skipped.
Result<ResumedJob> resume_from_command(const Job& job, std::int64_t index,
                                       std::optional<double> stopped_z_mm = std::nullopt);

// The layer holding command `index` (0 before the first layer marker).
int layer_of(const Job& job, std::int64_t index);

}  // namespace rolypoly::printer

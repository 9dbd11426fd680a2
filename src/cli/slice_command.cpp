// rolypoly slice: runs a real slicer on a design folder. PrusaSlicer slices toy.3mf (the
// modifiers travel inside it); CuraEngine slices STL copies of the plate meshes written
// to a temporary folder, each with its per-mesh settings (slicer/slice_job.h). The G-code
// frame is the plate's (design.json "plate"), so `rolypoly verify` can register it.
//
// Exit codes: 0, 2 (usage), 3 (a missing design file or slicer binary: the message names
// the Debian package), 5 (the plate does not fit the printer), 1 (the slicer failed: its
// stderr is shown), 9 (no G-code written).

#include <fcntl.h>
#include <fmt/core.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "cli/terminal.h"
#include "mesh/write_stl.h"
#include "slicer/design_folder.h"
#include "slicer/slice_job.h"

extern char** environ;

namespace rolypoly::cli {
namespace {

namespace fs = std::filesystem;

struct SliceArgs {
  std::string slicer;
  std::string folder;
  std::string output;
  std::string program;
  std::string config;
  std::string cura_definitions = "/usr/share/cura/resources/definitions";
  std::string cura_extruders = "/usr/share/cura/resources/extruders";
  std::string cura_definition = "fdmprinter";
  double filament_diameter_mm = 1.75;
  bool keep_temp = false;
  bool quiet = false;
};

bool is_executable(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

// The program's path: as given when it holds a '/', else the first match on PATH.
std::optional<fs::path> find_program(const std::string& program) {
  if (program.find('/') != std::string::npos)
    return is_executable(program) ? std::optional<fs::path>(program) : std::nullopt;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / program;
    if (is_executable(candidate)) return candidate;
  }
  return std::nullopt;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The last `max_lines` lines of a text.
std::string tail_lines(const std::string& text, std::size_t max_lines) {
  std::size_t at = text.size(), lines = 0;
  while (at > 0 && lines <= max_lines) {
    at = text.rfind('\n', at - 1);
    if (at == std::string::npos) return text;
    ++lines;
  }
  return text.substr(at + 1);
}

// A temporary folder removed when the object goes, unless kept.
class WorkDir {
 public:
  WorkDir() {
    std::string pattern = (fs::temp_directory_path() / "rolypoly-slice-XXXXXX").string();
    if (::mkdtemp(pattern.data())) path_ = pattern;
  }
  ~WorkDir() {
    std::error_code ec;
    if (!path_.empty() && !keep_) fs::remove_all(path_, ec);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const fs::path& path() const { return path_; }
  void keep() { keep_ = true; }

 private:
  fs::path path_;
  bool keep_ = false;
};

struct RunResult {
  int exit_code = -1;  // -1: did not start or was killed
  std::string error;   // why it did not run
};

// Runs the program without a shell, its stdout and stderr going to files.
RunResult run_program(const fs::path& program, const std::vector<std::string>& args,
                      const std::vector<std::pair<std::string, std::string>>& env,
                      const fs::path& out_file, const fs::path& err_file) {
  std::vector<std::string> argv_text{program.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const auto& [key, value] : env) replaced |= entry.rfind(key + "=", 0) == 0;
    if (!replaced) env_text.push_back(entry);
  }
  for (const auto& [key, value] : env) env_text.push_back(key + "=" + value);
  std::vector<char*> envp;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return {-1, std::strerror(rc)};
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return {-1, std::strerror(errno)};
  if (WIFEXITED(status)) return {WEXITSTATUS(status), {}};
  return {-1, fmt::format("killed by signal {}", WTERMSIG(status))};
}

int run_slice(const SliceArgs& a) {
  Terminal term(detect_terminal(a.quiet));
  Result<slicer::SlicerKind> kind = slicer::parse_slicer_kind(a.slicer);
  if (!kind) {
    term.error(kind.error());
    return kExitUsage;
  }
  const fs::path folder = a.folder;
  Result<slicer::Plate> plate = slicer::read_design_plate(folder);
  if (!plate) {
    term.error(plate.error(), "give the folder `rolypoly design` wrote (it holds design.json)");
    return kExitInput;
  }
  if (Status fits = slicer::check_fits_bed(*plate); !fits) {
    term.error(fits.error());
    return kExitNotSelfRighting;
  }
  const std::string program = a.program.empty() ? slicer::default_program(*kind) : a.program;
  const std::optional<fs::path> binary = find_program(program);
  if (!binary) {
    term.error(
        make_error(ErrorCode::kIo,
                   fmt::format("the slicer {} is not installed (or not on PATH)", program)),
        fmt::format(
            "install the Debian package {}: sudo apt-get install --no-install-recommends {}",
            slicer::debian_package(*kind),
            *kind == slicer::SlicerKind::kPrusaSlicer ? "prusa-slicer" : "cura-engine cura"));
    return kExitInput;
  }
  const fs::path output =
      a.output.empty()
          ? folder / (*kind == slicer::SlicerKind::kPrusaSlicer ? "toy.gcode" : "toy.cura.gcode")
          : fs::path(a.output);
  WorkDir work;
  if (work.path().empty()) {
    term.error(make_error(ErrorCode::kIo, "cannot create a temporary folder",
                          fs::temp_directory_path().string()));
    return kExitOutput;
  }
  if (a.keep_temp) work.keep();

  slicer::SliceJob job;
  if (*kind == slicer::SlicerKind::kPrusaSlicer) {
    const fs::path project = folder / "toy.3mf";
    if (!fs::exists(project)) {
      term.error(make_error(ErrorCode::kIo, "the design folder has no toy.3mf", project.string()),
                 "run rolypoly design again");
      return kExitInput;
    }
    slicer::PrusaJobOptions o;
    o.project_3mf = project;
    o.output_gcode = output;
    if (!a.config.empty()) o.config_ini = fs::path(a.config);
    o.program = binary->string();
    job = slicer::prusa_slicer_job(*plate, o);
  } else {
    const fs::path definition = fs::path(a.cura_definitions) / (a.cura_definition + ".def.json");
    if (!fs::exists(definition)) {
      term.error(
          make_error(ErrorCode::kIo, "Cura's printer definition is missing", definition.string()),
          "install the Debian package cura (it ships CuraEngine's definitions), or give "
          "--cura-definitions");
      return kExitInput;
    }
    slicer::CuraJobOptions o;
    o.work_dir = work.path();
    o.output_gcode = output;
    o.definitions_dir = a.cura_definitions;
    o.extruders_dir = a.cura_extruders;
    o.definition = a.cura_definition;
    o.filament_diameter_mm = a.filament_diameter_mm;
    o.program = binary->string();
    Result<slicer::SliceJob> j = slicer::cura_engine_job(*plate, o);
    if (!j) {
      term.error(j.error());
      return exit_code_for(j.error().code);
    }
    job = std::move(*j);
  }
  for (const slicer::StlInput& input : job.inputs)
    if (Status s =
            mesh::write_stl(input.mesh, work.path() / input.file_name, "rolypoly slice input");
        !s) {
      term.error(s.error());
      return kExitOutput;
    }
  std::error_code ec;
  fs::remove(output, ec);
  term.info(fmt::format("slicing with {} ...", binary->string()));
  const RunResult r = run_program(*binary, job.args, job.env, work.path() / "stdout.txt",
                                  work.path() / "stderr.txt");
  if (r.exit_code != 0) {
    const std::string err = read_text(work.path() / "stderr.txt");
    const std::string out = read_text(work.path() / "stdout.txt");
    const std::string shown = tail_lines(err.empty() ? out : err, 30);
    term.error(
        make_error(ErrorCode::kIo,
                   r.exit_code < 0
                       ? fmt::format("{} did not run: {}", binary->string(), r.error)
                       : fmt::format("{} failed with exit code {}", binary->string(), r.exit_code)),
        shown.empty() ? std::string_view("it printed nothing") : std::string_view(shown));
    return kExitFailure;
  }
  if (!fs::exists(output) || fs::file_size(output, ec) == 0) {
    term.error(make_error(ErrorCode::kIo, fmt::format("{} wrote no G-code", binary->string()),
                          output.string()),
               tail_lines(read_text(work.path() / "stderr.txt"), 30));
    return kExitOutput;
  }
  if (!a.quiet) fmt::print("{}\n", output.string());
  return kExitOk;
}

}  // namespace

void add_slice_command(CLI::App& app, CommandContext& context) {
  auto args = std::make_shared<SliceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "slice",
      "Slice a design folder with a real slicer (PrusaSlicer or CuraEngine), modifiers and the "
      "print "
      "settings the design assumed included; G-code in the plate frame of design.json");
  cmd->add_option("--slicer", args->slicer, "prusa-slicer or cura-engine")->required();
  cmd->add_option("design_folder", args->folder, "The folder rolypoly design wrote")->required();
  cmd->add_option("-o,--output", args->output,
                  "G-code file (default: <folder>/toy.gcode or toy.cura.gcode)");
  cmd->add_option("--program", args->program,
                  "The slicer binary (default: prusa-slicer or CuraEngine on PATH)");
  cmd->add_option("--config", args->config,
                  "PrusaSlicer: a config .ini (printer, filament) loaded first");
  cmd->add_option("--cura-definitions", args->cura_definitions, "CuraEngine: definitions folder")
      ->capture_default_str();
  cmd->add_option("--cura-extruders", args->cura_extruders,
                  "CuraEngine: extruder definitions folder")
      ->capture_default_str();
  cmd->add_option("--cura-definition", args->cura_definition, "CuraEngine: printer definition name")
      ->capture_default_str();
  cmd->add_option("--filament-diameter", args->filament_diameter_mm,
                  "CuraEngine: filament diameter, mm")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--keep-temp", args->keep_temp,
                "Keep the temporary folder with the slicer's inputs and logs");
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  cmd->callback([args, &context] { context.exit_code = run_slice(*args); });
}

}  // namespace rolypoly::cli

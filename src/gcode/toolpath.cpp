#include "gcode/toolpath.h"

#include <fmt/core.h>
#include <sys/mman.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_map>

#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

class Recorder final : public ExtrusionSink {
 public:
  Recorder(Toolpath& out, const ToolpathOptions& options) : out_(out), options_(options) {
    out_.features.emplace_back();
    out_.feature_class.push_back(FeatureClass::kUnlabelled);
    out_.feature_outer_wall.push_back(false);
    out_.objects.emplace_back();
    feature_index_.emplace("", 0);
    object_index_.emplace("", 0);
  }

  void attach(const Interpreter* in) { in_ = in; }

  void deposit(const Vec3& from, const Vec3& to, double e, bool vol) override {
    add(from, to, e, vol, MoveKind::kDeposit);
  }
  void retract(const Vec3& from, const Vec3& to, double e, bool vol) override {
    add(from, to, e, vol, MoveKind::kRetract);
  }
  void unretract(const Vec3& at, double e, bool vol) override {
    add(at, at, e, vol, MoveKind::kUnretract);
  }

  const std::optional<Error>& error() const { return error_; }

 private:
  void add(const Vec3& from, const Vec3& to, double e, bool vol, MoveKind kind) {
    if (error_) return;
    if (in_->labels_version() != version_ || out_.runs.empty()) relabel();
    if (error_) return;
    if (out_.moves.size() >= options_.max_moves) {
      error_ = make_error(ErrorCode::kLimit,
                          fmt::format("more than {} extruder moves", options_.max_moves));
      return;
    }
    out_.moves.push_back({static_cast<float>(from.x()), static_cast<float>(from.y()),
                          static_cast<float>(to.x()), static_cast<float>(to.y()),
                          static_cast<float>(to.z()), static_cast<float>(e), kind,
                          static_cast<std::uint8_t>(vol ? ToolMove::kVolumetric : 0)});
  }

  std::uint32_t index_of(const std::string& label,
                         std::unordered_map<std::string, std::uint32_t>& map,
                         std::vector<std::string>& names, bool feature) {
    auto it = map.find(label);
    if (it != map.end()) return it->second;
    if (names.size() >= options_.max_labels) {
      error_ = make_error(ErrorCode::kLimit,
                          fmt::format("more than {} distinct {} labels", options_.max_labels,
                                      feature ? "feature" : "object"));
      return 0;
    }
    const auto index = static_cast<std::uint32_t>(names.size());
    names.push_back(label);
    if (feature) {
      out_.feature_class.push_back(classify_feature(label));
      out_.feature_outer_wall.push_back(is_outer_wall(label));
    }
    map.emplace(label, index);
    return index;
  }

  void relabel() {
    version_ = in_->labels_version();
    const std::uint32_t f = index_of(in_->feature(), feature_index_, out_.features, true);
    const std::uint32_t o = index_of(in_->object(), object_index_, out_.objects, false);
    if (!out_.runs.empty() && out_.runs.back().feature == f && out_.runs.back().object == o) return;
    if (!out_.runs.empty() && out_.runs.back().first == out_.moves.size()) {
      out_.runs.back().feature = f;
      out_.runs.back().object = o;
      return;
    }
    out_.runs.push_back({out_.moves.size(), f, o});
  }

  Toolpath& out_;
  const ToolpathOptions& options_;
  const Interpreter* in_ = nullptr;
  std::uint64_t version_ = ~std::uint64_t{0};
  std::unordered_map<std::string, std::uint32_t> feature_index_, object_index_;
  std::optional<Error> error_;
};

// Tens of megabytes of moves written once: in 2 MB pages where the kernel has them (transparent
// huge pages on request), one page fault for 512 of 4 KB each (a fault costs microseconds in a
// virtual machine: 8,000 of them for the 34 MB toolpath of the benchmark's toy).
void in_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data, (void)bytes;
#endif
}

// G-code has about one extruder move per 30 bytes (28.6 in the benchmark's PrusaSlicer toy,
// which overflowed a room for one per 30): room for one per 20 from the start saves the copy
// of a growing array and costs only address space (pages never written are never allocated).
constexpr std::size_t kBytesPerMove = 20;

template <class Read>
Result<Toolpath> record(const ToolpathOptions& options, std::string_view name,
                        std::uint64_t size_bytes, Read read) {
  Toolpath out;
  out.moves.reserve(std::min<std::uint64_t>(size_bytes / kBytesPerMove + 1024, options.max_moves));
  in_huge_pages(out.moves.data(), out.moves.capacity() * sizeof(ToolMove));
  Recorder recorder(out, options);
  InterpreterOptions io;
  io.arc_tolerance_mm = options.arc_tolerance_mm > 0 ? options.arc_tolerance_mm : 0.001;
  Interpreter interpreter(recorder, io);
  recorder.attach(&interpreter);
  LineLimits limits;
  limits.max_line_bytes = options.max_line_bytes;
  limits.max_file_bytes = options.max_file_bytes;
  Status s = read(
      limits,
      [&](const ParsedLine& line) -> Status {
        Status fed = interpreter.feed(line.parsed);
        if (!fed.ok()) return fed;
        if (recorder.error()) {
          Error copy = *recorder.error();
          copy.where = fmt::format("line {}", interpreter.lines());
          return copy;
        }
        return ok_status();
      },
      &out.truncated_comment_lines);
  if (!s.ok()) return placed_in(s.error(), name);
  if (interpreter.moves() == 0)
    return make_error(ErrorCode::kParse, "no G-code moves (G0/G1/G2/G3): is this a G-code file?",
                      std::string(name));
  out.info = interpreter.info();
  out.events = interpreter.events();
  out.lines = interpreter.lines();
  out.gcode_moves = interpreter.moves();
  return out;
}

}  // namespace

const LabelRun& Toolpath::run_of(std::size_t move) const {
  assert(!runs.empty() && "run_of on a toolpath without moves");
  auto it = std::upper_bound(runs.begin(), runs.end(), move,
                             [](std::size_t m, const LabelRun& r) { return m < r.first; });
  return it == runs.begin() ? runs.front() : *(it - 1);
}

LayerTable::LayerTable(const Toolpath& path) {
  // Deposits come layer after layer: only a change of height is a candidate.
  float last = 0.0f;
  bool any = false;
  for (const ToolMove& m : path.moves) {
    if (m.kind != MoveKind::kDeposit || (any && m.z == last)) continue;
    z_.push_back(std::round(static_cast<double>(m.z) * 1e4) / 1e4);
    last = m.z, any = true;
  }
  std::sort(z_.begin(), z_.end());
  z_.erase(std::unique(z_.begin(), z_.end()), z_.end());
}

std::size_t LayerTable::index_of(double z) const {
  if (z_.empty()) return 0;
  auto it = std::lower_bound(z_.begin(), z_.end(), z);
  if (it == z_.end()) return z_.size() - 1;
  if (it != z_.begin() && z - *(it - 1) < *it - z) --it;
  return static_cast<std::size_t>(it - z_.begin());
}

double LayerTable::height_at(std::size_t i) const {
  if (i >= z_.size()) return 0.0;
  const double h = i == 0 ? z_[0] : z_[i] - z_[i - 1];
  return std::clamp(h, 0.0, 2.0);
}

Result<Toolpath> read_toolpath(const std::filesystem::path& path, const ToolpathOptions& options,
                               const ProgressFn& progress) {
  const std::string name = path.string();
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  return record(options, name, ec ? 0 : size,
                [&](const LineLimits& limits, const ParsedLineFn& fn, std::size_t* t) {
                  return read_parsed_lines(path, limits, fn, progress, t);
                });
}

Result<Toolpath> read_toolpath_text(std::string_view gcode, const ToolpathOptions& options,
                                    std::string_view name) {
  return record(options, name, gcode.size(),
                [&](const LineLimits& limits, const ParsedLineFn& fn, std::size_t* t) {
                  return split_parsed_lines(gcode, limits, fn, t);
                });
}

}  // namespace rolypoly::gcode

#include "gcode/measure.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <utility>

#include "gcode/interpreter.h"
#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

// Raw sums in E units about a local origin: e, e·m, e·(m mᵀ + d dᵀ/12). Plain doubles in
// blocks, folded into Kahan-compensated totals (docs/style.md, "Numerics").
class RawSums {
 public:
  // Midpoint m and span d by coordinates: a deposit's points come from stores of single
  // coordinates, which a load of two at once could not take from the store buffer (a stall of
  // about a dozen cycles a deposit).
  void add(double e, double mx, double my, double mz, double dx, double dy, double dz) {
    block_[0] += e;
    block_[1] += e * mx;
    block_[2] += e * my;
    block_[3] += e * mz;
    const double k = e / 12.0;
    block_[4] += e * mx * mx + k * dx * dx;
    block_[5] += e * my * my + k * dy * dy;
    block_[6] += e * mz * mz + k * dz * dz;
    block_[7] += e * mx * my + k * dx * dy;
    block_[8] += e * mx * mz + k * dx * dz;
    block_[9] += e * my * mz + k * dy * dz;
    if (++count_ == 512) fold();
  }

  bool empty() const { return sum_[0] == 0.0 && block_[0] == 0.0; }

  // Moments about the frame's origin, scaled (E units → mm³).
  mass::Moments moments(const Vec3& origin, double scale) const {
    RawSums copy = *this;
    copy.fold();
    const auto& s = copy.sum_;
    mass::Moments m;
    m.zeroth = s[0];
    m.first = Vec3(s[1], s[2], s[3]);
    m.second << s[4], s[7], s[8],  //
        s[7], s[5], s[9],          //
        s[8], s[9], s[6];
    return (scale * m).translated(origin);
  }

 private:
  void fold() {
    for (std::size_t i = 0; i < sum_.size(); ++i) {
      const double y = block_[i] - carry_[i];
      const double t = sum_[i] + y;
      carry_[i] = (t - sum_[i]) - y;
      sum_[i] = t;
      block_[i] = 0.0;
    }
    count_ = 0;
  }

  std::array<double, 10> block_{}, sum_{}, carry_{};
  int count_ = 0;
};

struct Accumulator {
  RawSums linear, volumetric;
  double e_linear = 0.0, e_volumetric = 0.0, path_mm = 0.0;
  std::size_t moves = 0;

  void add(const Vec3& a, const Vec3& b, double e, bool vol, const Vec3& origin) {
    add(a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), e, vol, origin);
  }
  void add(double ax, double ay, double az, double bx, double by, double bz, double e, bool vol,
           const Vec3& origin) {
    const double dx = bx - ax, dy = by - ay, dz = bz - az;
    const double mx = 0.5 * (ax + bx) - origin.x(), my = 0.5 * (ay + by) - origin.y(),
                 mz = 0.5 * (az + bz) - origin.z();
    if (vol) {
      volumetric.add(e, mx, my, mz, dx, dy, dz);
      e_volumetric += e;
    } else {
      linear.add(e, mx, my, mz, dx, dy, dz);
      e_linear += e;
    }
    path_mm += std::sqrt(dx * dx + dy * dy + dz * dz);  // as Eigen's norm(): (x² + y²) + z²
    ++moves;
  }
};

// How E units become mm³ and filament mm at the end, when the trailing config is known.
struct Conversion {
  double area_mm2 = 0.0;              // 0 when no diameter is known
  bool linear_is_volumetric = false;  // ; use_volumetric_e = 1

  double linear_scale() const { return linear_is_volumetric ? 1.0 : area_mm2; }
  double mm3(double e_linear, double e_volumetric) const {
    return e_linear * linear_scale() + e_volumetric;
  }
  double filament_mm(double e_linear, double e_volumetric) const {
    if (linear_is_volumetric) return area_mm2 > 0 ? (e_linear + e_volumetric) / area_mm2 : 0.0;
    return e_linear + (area_mm2 > 0 ? e_volumetric / area_mm2 : 0.0);
  }
  FeatureTotals totals(const Accumulator& a, const Vec3& origin) const {
    FeatureTotals t;
    if (!a.linear.empty()) t.volume += a.linear.moments(origin, linear_scale());
    if (!a.volumetric.empty()) t.volume += a.volumetric.moments(origin, 1.0);
    t.filament_mm = filament_mm(a.e_linear, a.e_volumetric);
    t.path_mm = a.path_mm;
    t.moves = a.moves;
    return t;
  }
};

class Measurer final : public ExtrusionSink {
 public:
  explicit Measurer(const ReadOptions& options) : options_(options) {}

  void attach(const Interpreter* interpreter) { interpreter_ = interpreter; }

  void deposit(const Vec3& nozzle_from, const Vec3& nozzle_to, double e, bool vol) override {
    if (interpreter_->labels_version() != version_ || current_ == nullptr) relabel();
    // By coordinates (RawSums::add says why).
    const double ax = nozzle_from.x(), ay = nozzle_from.y(), bx = nozzle_to.x(), by = nozzle_to.y();
    double az = nozzle_from.z(), bz = nozzle_to.z();
    if (options_.bead_below_nozzle) {
      const double shift = 0.5 * layer_height(az);
      az -= shift;
      bz -= shift;
    }
    if (current_ == nullptr) return;  // label limit reached: error_ is set
    if (!has_origin_) {
      origin_ = Vec3(ax, ay, az);
      has_origin_ = true;
      min_ = max_ = origin_;
    }
    any_linear_ = any_linear_ || !vol;
    any_volumetric_ = any_volumetric_ || vol;
    current_->add(ax, ay, az, bx, by, bz, e, vol, origin_);
    if (is_model(class_)) {
      if (!has_bounds_) min_ = max_ = Vec3(ax, ay, az), has_bounds_ = true;
      // cwiseMin(from).cwiseMin(to): std::min(m, v) keeps m unless v < m.
      min_.x() = std::min(std::min(min_.x(), ax), bx);
      min_.y() = std::min(std::min(min_.y(), ay), by);
      min_.z() = std::min(std::min(min_.z(), az), bz);
      max_.x() = std::max(std::max(max_.x(), ax), bx);
      max_.y() = std::max(std::max(max_.y(), ay), by);
      max_.z() = std::max(std::max(max_.z(), az), bz);
    }
    if (options_.region_of) split_into_regions(Vec3(ax, ay, az), Vec3(bx, by, bz), e, vol);
  }

  const Error* error() const { return error_ ? &*error_ : nullptr; }

  Result<ExtrusionReport> finish(const Interpreter& in, std::size_t truncated) const {
    const FileInfo& info = in.info();
    ExtrusionReport r;
    Conversion conv;
    conv.linear_is_volumetric = info.config_volumetric_e;
    if (options_.filament_diameter_mm) {
      r.filament_diameter_mm = *options_.filament_diameter_mm;
      r.filament_diameter_source = "caller";
    } else if (info.filament_diameter_mm) {
      r.filament_diameter_mm = *info.filament_diameter_mm;
      r.filament_diameter_source = "file";
    }
    conv.area_mm2 = std::numbers::pi * 0.25 * r.filament_diameter_mm * r.filament_diameter_mm;
    const ExtruderEvents& ev = in.events();
    const bool linear_used = any_linear_ || ev.retracted.linear > 0 || ev.primed.linear > 0;
    if (linear_used && !conv.linear_is_volumetric && conv.area_mm2 <= 0.0) {
      return make_error(ErrorCode::kInvalidArgument,
                        "the file does not state its filament diameter (Cura's Marlin flavour "
                        "does not): give it with --filament-diameter MM (1.75 or 2.85)");
    }
    r.volumetric = any_volumetric_ || (conv.linear_is_volumetric && any_linear_);

    for (const auto& [object, features] : accumulators_) {
      for (const auto& [feature, acc] : features) {
        const FeatureTotals t = conv.totals(acc.totals, origin_);
        r.by_object_and_feature[object][feature] = t;
        const FeatureClass cls = classify_feature(feature);
        r.by_class[static_cast<std::size_t>(cls)] += t;
        (is_model(cls) ? r.model_total : r.excluded_total) += t;
        if (!is_known_feature(feature) && t.volume.zeroth > 0) {
          r.warnings.push_back(
              fmt::format("unknown feature label '{}' ({:.1f} mm³) counted as model", feature,
                          t.volume.zeroth));
        }
      }
    }
    const auto& unlabelled = r.by_class[static_cast<std::size_t>(FeatureClass::kUnlabelled)];
    if (unlabelled.volume.zeroth > 0) {
      r.warnings.push_back(fmt::format(
          "{:.1f} mm³ extruded before any feature label: counted as excluded (start code?)",
          unlabelled.volume.zeroth));
    }
    if (options_.region_of) {
      r.by_region.resize(regions_.size());
      for (std::size_t i = 0; i < regions_.size(); ++i) {
        for (std::size_t c = 0; c < kFeatureClassCount; ++c) {
          r.by_region[i][c] = conv.totals(regions_[i][c], origin_);
        }
      }
      for (std::size_t c = 0; c < kFeatureClassCount; ++c) {
        r.outside_regions[c] = conv.totals(outside_[c], origin_);
      }
    }
    r.non_depositing.retracted_mm = conv.filament_mm(ev.retracted.linear, ev.retracted.volumetric);
    r.non_depositing.primed_mm = conv.filament_mm(ev.primed.linear, ev.primed.volumetric);
    r.non_depositing.wiped_mm = conv.filament_mm(ev.wiped.linear, ev.wiped.volumetric);
    r.non_depositing.blobbed_mm = conv.filament_mm(ev.blobbed.linear, ev.blobbed.volumetric);
    r.non_depositing.blobs = ev.blobs;
    r.non_depositing.retracts = ev.retracts;
    r.non_depositing.primes = ev.primes;
    r.non_depositing.wipes = ev.wipes;
    r.non_depositing.firmware_retracts = ev.firmware_retracts;
    r.non_depositing.firmware_unretracts = ev.firmware_unretracts;

    if (info.time_normal_s) {
      r.estimated_time_s = info.time_normal_s;
    } else if (info.time_elapsed_s) {  // CuraEngine's command line leaves ;TIME:6666
      r.estimated_time_s = info.time_elapsed_s;
    } else {
      r.estimated_time_s = info.time_header_s;
    }
    r.lines = in.lines();
    r.layers = std::max(info.layer_changes, info.layer_markers);
    r.moves = in.moves();
    r.truncated_comment_lines = truncated;
    r.slicer = info.slicer;
    r.flavor = info.flavor;
    r.footer_filament_mm = info.footer_filament_mm;
    r.footer_filament_cm3 = info.footer_filament_cm3;
    if (has_bounds_) r.model_min = min_, r.model_max = max_;
    if (truncated > 0) {
      r.warnings.push_back(fmt::format("{} over-long comment lines were cut", truncated));
    }
    return r;
  }

 private:
  struct Labelled {
    Accumulator totals;
  };

  void relabel() {
    version_ = interpreter_->labels_version();
    const std::string& object = interpreter_->object();
    const std::string& feature = interpreter_->feature();
    auto& features = accumulators_[object];
    auto it = features.find(feature);
    if (it == features.end()) {
      if (++labels_ > options_.max_labels) {
        error_ = make_error(
            ErrorCode::kLimit,
            fmt::format("more than {} distinct object and feature labels", options_.max_labels));
        current_ = nullptr;
        return;
      }
      it = features.emplace(feature, Labelled{}).first;
    }
    current_ = &it->second.totals;
    class_ = classify_feature(feature);
  }

  // Height of the layer a deposit at nozzle height z belongs to: z minus the nozzle height
  // of the layer before (0 below the first).
  double layer_height(double z) {
    constexpr double kSame = 1e-6;
    if (std::fabs(z - layer_z_) > kSame) {
      if (z > layer_z_) {
        below_z_ = layer_z_;
      } else {
        // Lower again (sequential printing of objects): keep the last height.
        below_z_ = std::max(0.0, z - (layer_z_ - below_z_));
      }
      layer_z_ = z;
    }
    return std::clamp(layer_z_ - below_z_, 0.0, 2.0);
  }

  void split_into_regions(const Vec3& from, const Vec3& to, double e, bool vol) {
    const Vec3 d = to - from;
    const double len = d.norm();
    const double step = options_.region_step_mm > 0 ? options_.region_step_mm : len;
    const double wanted = std::ceil(len / step);
    const std::size_t n = wanted < 1        ? 1
                          : wanted > 100000 ? 100000
                                            : static_cast<std::size_t>(wanted);
    const std::size_t c = static_cast<std::size_t>(class_);
    Vec3 a = from;
    for (std::size_t k = 1; k <= n; ++k) {
      const Vec3 b = k == n ? to : Vec3(from + d * (static_cast<double>(k) / n));
      const int region = options_.region_of(0.5 * (a + b));
      if (region < 0) {
        outside_[c].add(a, b, e / n, vol, origin_);
      } else if (static_cast<std::size_t>(region) < options_.max_regions) {
        if (static_cast<std::size_t>(region) >= regions_.size()) regions_.resize(region + 1);
        regions_[static_cast<std::size_t>(region)][c].add(a, b, e / n, vol, origin_);
      } else if (!error_) {
        error_ = make_error(
            ErrorCode::kInvalidArgument,
            fmt::format("region index {} is beyond the limit of {}", region, options_.max_regions));
      }
      a = b;
    }
  }

  const ReadOptions& options_;
  const Interpreter* interpreter_ = nullptr;
  std::map<std::string, std::map<std::string, Labelled>> accumulators_;
  std::size_t labels_ = 0;
  Accumulator* current_ = nullptr;
  FeatureClass class_ = FeatureClass::kUnlabelled;
  std::uint64_t version_ = 0;
  Vec3 origin_ = Vec3::Zero();
  bool has_origin_ = false;
  Vec3 min_ = Vec3::Zero(), max_ = Vec3::Zero();
  bool has_bounds_ = false;
  bool any_linear_ = false, any_volumetric_ = false;
  double layer_z_ = 0.0, below_z_ = 0.0;
  std::vector<std::array<Accumulator, kFeatureClassCount>> regions_;
  std::array<Accumulator, kFeatureClassCount> outside_{};
  std::optional<Error> error_;
};

template <class Read>
Result<ExtrusionReport> measure(const ReadOptions& options, std::string_view name, Read read) {
  if (options.filament_diameter_mm &&
      !(*options.filament_diameter_mm > 0.0 && *options.filament_diameter_mm < 100.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "the filament diameter must be a positive number of millimetres");
  }
  Measurer measurer(options);
  InterpreterOptions io;
  io.arc_tolerance_mm = options.arc_tolerance_mm > 0 ? options.arc_tolerance_mm : 0.001;
  Interpreter interpreter(measurer, io);
  measurer.attach(&interpreter);
  LineLimits limits;
  limits.max_line_bytes = options.max_line_bytes;
  limits.max_file_bytes = options.max_file_bytes;
  std::size_t truncated = 0;
  Status s = read(
      limits,
      [&](const ParsedLine& line) -> Status {
        Status fed = interpreter.feed(line.parsed);
        if (!fed.ok()) return fed;
        if (const Error* e = measurer.error()) {
          Error copy = *e;
          copy.where = fmt::format("line {}", interpreter.lines());
          return copy;
        }
        return ok_status();
      },
      &truncated);
  if (!s.ok()) return placed_in(s.error(), name);
  if (interpreter.moves() == 0) {
    return make_error(ErrorCode::kParse, "no G-code moves (G0/G1/G2/G3): is this a G-code file?",
                      std::string(name));
  }
  auto report = measurer.finish(interpreter, truncated);
  if (!report.ok()) return placed_in(report.error(), name);
  return report;
}

}  // namespace

FeatureTotals& FeatureTotals::operator+=(const FeatureTotals& o) {
  volume += o.volume;
  filament_mm += o.filament_mm;
  path_mm += o.path_mm;
  moves += o.moves;
  return *this;
}

FeatureTotals model_sum(const ClassTotals& totals) {
  FeatureTotals sum;
  for (std::size_t c = 0; c < kFeatureClassCount; ++c) {
    if (is_model(static_cast<FeatureClass>(c))) sum += totals[c];
  }
  return sum;
}

Result<ExtrusionReport> measure_gcode(const std::filesystem::path& path, const ReadOptions& options,
                                      const ProgressFn& progress) {
  const std::string name = path.string();
  return measure(options, name,
                 [&](const LineLimits& limits, const ParsedLineFn& fn, std::size_t* t) {
                   return read_parsed_lines(path, limits, fn, progress, t);
                 });
}

Result<ExtrusionReport> measure_gcode_text(std::string_view gcode, const ReadOptions& options,
                                           std::string_view name) {
  return measure(options, name,
                 [&](const LineLimits& limits, const ParsedLineFn& fn, std::size_t* t) {
                   return split_parsed_lines(gcode, limits, fn, t);
                 });
}

RegionClassifier box_classifier(std::vector<RegionBox> boxes) {
  auto shared = std::make_shared<const std::vector<RegionBox>>(std::move(boxes));
  return [shared](const Vec3& p) {
    for (const RegionBox& b : *shared) {
      if ((p.array() >= b.min_mm.array()).all() && (p.array() <= b.max_mm.array()).all()) {
        return b.region;
      }
    }
    return -1;
  };
}

}  // namespace rolypoly::gcode

#include "slicer/design_folder.h"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "mesh/mesh_reader.h"
#include "mesh/write_stl.h"
#include "slicer/cura_project.h"
#include "slicer/prusa_project.h"

namespace rolypoly::slicer {
namespace {

using nlohmann::json;

std::string file_of_level(int level, const std::vector<std::string>& region_files) {
  return level >= 0 && static_cast<std::size_t>(level) < region_files.size() ? region_files[level]
                                                                             : std::string();
}

record::PlateObjectRecord object_record(const PlateObject& o,
                                        const std::vector<std::string>& region_files) {
  record::PlateObjectRecord r{
      o.name, o.fill_percent, file_of_level(o.level, region_files), o.toy_to_plate, {}};
  for (const Modifier& m : o.modifiers)
    r.modifiers.push_back(
        {m.name, m.nominal_percent, file_of_level(static_cast<int>(m.level), region_files)});
  return r;
}

std::vector<RegionLevel> region_levels(const design::Design& d) {
  std::vector<RegionLevel> levels;
  for (const design::InfillLevel& level : d.levels)
    levels.push_back(
        {level.nominal_percent, level.fraction, level.infill_volume_mm3, level.region});
  return levels;
}

}  // namespace

record::PlateRecord plate_record(const Plate& plate, const std::vector<std::string>& region_files) {
  record::PlateRecord r;
  r.bed_x_mm = plate.printer.bed_x_mm;
  r.bed_y_mm = plate.printer.bed_y_mm;
  for (const PlateObject& o : plate.objects) {
    if (o.name == "upper") r.upper = object_record(o, region_files);
    if (o.name == "base") r.base = object_record(o, region_files);
  }
  return r;
}

json regions_json(const Plate& plate, const std::vector<RegionLevel>& levels,
                  const std::vector<std::string>& region_files) {
  const PlateObject& upper = plate.objects.front();
  json regions = json::array();
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const bool own = upper.level == static_cast<int>(i);
    regions.push_back({{"file", i < region_files.size() ? json(region_files[i]) : json(nullptr)},
                       {"infill_density_percent", levels[i].nominal_percent},
                       {"volume_fraction", levels[i].fraction},
                       {"infill_volume_mm3", levels[i].infill_volume_mm3},
                       {"role", own ? "the upper part's own density (no modifier needed)"
                                    : "modifier: infill density only"}});
  }
  return {{"frame",
           "toy: z up, floor z = 0, mm; the same frame as upper.stl: load each region as a "
           "modifier of upper.stl without moving it"},
          {"upper_file", "upper.stl"},
          {"upper_infill_density_percent", upper.fill_percent},
          {"base_file", "base.stl"},
          {"base_infill_density_percent", 100},
          {"print",
           {{"layer_height_mm", plate.print.layer_height_mm},
            {"perimeters", plate.print.perimeters},
            {"top_layers", plate.print.top_layers},
            {"bottom_layers", plate.print.bottom_layers},
            {"line_width_mm", plate.print.line_width_mm},
            {"infill_pattern", plate.print.infill_pattern}}},
          {"regions", regions}};
}

std::vector<std::pair<std::string, mesh::TriangleMesh>> print_plate(
    const design::Design& d, const print_model::PrinterProfile& printer) {
  const Placement p = place_on_bed(d.upper_toy, d.base_toy, d.base.height_mm(), printer);
  return {{"upper", transformed(d.upper_toy, p.upper)}, {"base", transformed(d.base_toy, p.base)}};
}

Status write_design_folder(const design::Design& d, const record::DesignInputs& in,
                           const mesh::ValidationReport& v, const std::filesystem::path& folder,
                           const record::DesignFiles& files) {
  std::error_code ec;
  std::filesystem::create_directories(files.printable ? folder / files.region_folder : folder, ec);
  if (ec)
    return make_error(ErrorCode::kIo, "cannot create the output folder: " + ec.message(),
                      folder.string());
  if (!files.printable)
    return record::write_design_record(record::make_design_record(d, in, v, files),
                                       folder / files.design_json);
  if (Status s = mesh::write_stl(d.upper_toy, folder / files.upper_stl,
                                 "rolypoly upper part U, toy frame, mm");
      !s)
    return s;
  if (Status s =
          mesh::write_stl(d.base_toy, folder / files.base_stl, "rolypoly base L, toy frame, mm");
      !s)
    return s;
  std::vector<std::string> region_files;
  for (const design::InfillLevel& level : d.levels) {
    const std::string header =
        fmt::format("rolypoly infill region {:.1f} %, toy frame, mm", level.nominal_percent);
    region_files.push_back(files.region_stl(level));
    if (Status s = mesh::write_stl(level.region, folder / files.region_stl(level), header); !s)
      return s;
  }
  const design::DesignSettings& s = in.settings;
  const std::vector<RegionLevel> levels = region_levels(d);
  const Placement placement = place_on_bed(d.upper_toy, d.base_toy, d.base.height_mm(), s.printer);
  Plate plate = make_plate(d.upper_toy, d.base_toy, levels, placement, s.print, s.printer);
  plate.objects[0].material = s.upper_material();
  plate.objects[1].material = s.lower_material();
  // Each slicer gets its own flavour: neither reads the other's settings.
  Result<std::string> prusa = prusa_project_bytes(plate);
  if (!prusa) return prusa.error();
  if (Status w = write_file_atomically(folder / files.plate_3mf, *prusa); !w) return w;
  Result<std::string> cura = cura_project_bytes(plate);
  if (!cura) return cura.error();
  if (Status w = write_file_atomically(folder / files.cura_3mf, *cura); !w) return w;
  if (Status w = write_file_atomically(folder / files.region_folder / "regions.json",
                                       regions_json(plate, levels, region_files).dump(2) + "\n");
      !w)
    return w;
  record::DesignRecord record = record::make_design_record(d, in, v, files);
  record.plate = plate_record(plate, region_files);
  record.plate->prusa_slicer_file = files.plate_3mf;
  record.plate->cura_file = files.cura_3mf;
  return record::write_design_record(record, folder / files.design_json);
}

Result<Plate> read_design_plate(const std::filesystem::path& folder) {
  const std::filesystem::path json_path = folder / "design.json";
  Result<record::DesignRecord> r = record::read_design_record(json_path);
  if (!r) return r.error();
  if (!r->plate)
    return make_error(ErrorCode::kParse,
                      "design.json has no \"plate\" entry (it was printed by rolypoly design "
                      "--json, not written into a folder): run rolypoly design -o FOLDER",
                      json_path.string());
  const record::SettingsRecord& s = r->settings;
  print_model::PrinterProfile printer = s.printer;
  printer.nozzle_mm = s.print.nozzle_mm;
  const Placement placement{r->plate->upper.toy_to_plate, r->plate->base.toy_to_plate};
  Result<mesh::TriangleMesh> upper = mesh::read_mesh(folder / r->upper.file);
  if (!upper) return upper.error();
  Result<mesh::TriangleMesh> base = mesh::read_mesh(folder / r->base.file);
  if (!base) return base.error();
  std::vector<RegionLevel> levels;
  for (const record::RegionRecord& region : r->regions) {
    RegionLevel level{region.nominal_percent, region.fraction, region.infill_volume_mm3, {}};
    if (region.file.empty())
      return make_error(ErrorCode::kParse, "a region of design.json names no file",
                        json_path.string());
    Result<mesh::TriangleMesh> mesh = mesh::read_mesh(folder / region.file);
    if (!mesh) return mesh.error();
    level.region = std::move(*mesh);
    levels.push_back(std::move(level));
  }
  Plate plate = make_plate(*upper, *base, levels, placement, s.print, printer);
  plate.objects[0].material = s.material;
  plate.objects[1].material = s.base_material;
  return plate;
}

}  // namespace rolypoly::slicer

// report.html from a real design, rendered in Debian's headless Chromium.
#include "report/toy_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <vector>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/toy_analysis.h"
#include "design/design_toy.h"
#include "support/design_settings.h"
#include "support/run_command.h"
#include "support/solids.h"

namespace rolypoly::report {
namespace {

namespace fs = std::filesystem;

const design::Design& cylinder_design() {
  static const design::Design d = [] {
    const mesh::TriangleMesh cylinder = test::cylinder_mesh(14.0, 0.0, 50.0, 96);
    Result<design::PreparedUpper> upper = design::prepare_upper(cylinder, {});
    Result<design::Design> r = design::design_toy(*upper, test::pla_settings());
    EXPECT_TRUE(r) << r.error().describe();
    return *r;
  }();
  return d;
}

const analysis::ToyAnalysis& cylinder_analysis() {
  static const analysis::ToyAnalysis a =
      analysis::analyse_toy(cylinder_design(), test::pla_settings(), {});
  return a;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ToyReport, PageIsSelfContainedWithEveryPlotAndUnits) {
  const ToyReport r = toy_report(cylinder_design(), cylinder_analysis(), "cylinder.stl");
  EXPECT_EQ(r.svgs.size(), 6u);
  EXPECT_EQ(r.svgs.back().first, "assembly.svg");
  // The tilt plot's legend is right of its plot area, never over a curve: the area ends at
  // x = W − 196 and every legend entry starts after it.
  const std::string& tilt = r.svgs[0].second;
  std::smatch box;
  ASSERT_TRUE(std::regex_search(tilt, box, std::regex("viewBox=\"0 0 ([0-9.]+) ")));
  const double plot_right = std::stod(box[1]) - 196;
  const std::regex legend_text("<text x=\"([0-9.]+)\" y=\"[0-9.]+\">azimuth");
  int entries = 0;
  for (auto it = std::sregex_iterator(tilt.begin(), tilt.end(), legend_text);
       it != std::sregex_iterator(); ++it, ++entries)
    EXPECT_GT(std::stod((*it)[1]), plot_right);
  EXPECT_EQ(entries, 5);
  // The histogram's ticks are round leans in degrees: 0, then steps of 1, 2 or 5 × 10^k.
  const std::string& tol = r.svgs[4].second;
  const std::regex tick(">([0-9.]+)°</text>");
  std::vector<double> ticks;
  for (auto it = std::sregex_iterator(tol.begin(), tol.end(), tick); it != std::sregex_iterator();
       ++it)
    ticks.push_back(std::stod((*it)[1]));
  ASSERT_GE(ticks.size(), 2u) << tol;
  EXPECT_EQ(ticks[0], 0.0);
  const double step = ticks[1] - ticks[0];
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
              std::abs(mantissa - 5) < 1e-6)
      << step;
  for (std::size_t i = 1; i < ticks.size(); ++i)
    EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-6 * step);
  EXPECT_NE(r.html.find("<h2>Assembly</h2>"), std::string::npos);
  for (const auto& [name, svg] : r.svgs) {
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
    EXPECT_NE(r.html.find(svg.substr(0, 200)), std::string::npos) << name << " is inlined";
  }
  for (const char* unit : {" g", " mm", "°", " mJ", " s", " %", "g·mm²"})
    EXPECT_NE(r.html.find(unit), std::string::npos) << unit;
  // Nothing is fetched: no external scripts, styles or images.
  for (const char* ref : {"src=\"http", "href=\"http", "<link", "src=\"//"})
    EXPECT_EQ(r.html.find(ref), std::string::npos) << ref;
  EXPECT_NE(r.html.find("id=\"view3d\""), std::string::npos);
}

TEST(ToyReport, WritesTheReportAndPlotsIntoTheFolder) {
  test::TempDir dir;
  ASSERT_TRUE(write_toy_report(cylinder_design(), cylinder_analysis(), "cylinder.stl", dir.path()));
  for (const char* f :
       {"report.html", "tilt.svg", "tilt_polar.svg", "rocking.svg", "section.svg", "tolerance.svg"})
    EXPECT_TRUE(fs::exists(fs::path(dir.path()) / f)) << f;
}

std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

std::vector<std::string> chromium_args(const std::string& exe, const std::string& profile) {
  return {exe,
          "--headless",
          "--no-sandbox",
          "--disable-gpu",
          "--disable-background-networking",
          "--disable-component-update",
          "--disable-sync",
          "--no-first-run",
          "--user-data-dir=" + profile,
          "--window-size=1200,900"};
}

TEST(ToyReport, RendersInHeadlessChromiumWithoutConsoleErrorsAndDrawsThe3dView) {
  const std::string exe = chromium();
  if (exe.empty()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
  test::TempDir dir;
  ASSERT_TRUE(write_toy_report(cylinder_design(), cylinder_analysis(), "cylinder.stl", dir.path()));
  const std::string url = "file://" + dir.file("report.html");

  std::vector<std::string> shot = chromium_args(exe, dir.file("profile1"));
  shot.push_back("--screenshot=" + dir.file("report.png"));
  shot.push_back(url);
  const test::CommandResult s = test::run_command(shot);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  ASSERT_TRUE(fs::exists(dir.file("report.png")));
  EXPECT_GT(fs::file_size(dir.file("report.png")), 20000u);  // a page, not a blank
  const std::string png = read(dir.file("report.png"));
  EXPECT_EQ(png.substr(1, 3), "PNG");

  std::vector<std::string> dom = chromium_args(exe, dir.file("profile2"));
  dom.insert(dom.end(), {"--enable-logging=stderr", "--v=0", "--dump-dom", url});
  const test::CommandResult d = test::run_command(dom);
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.out.find("data-view3d=\"drawn\""), std::string::npos) << "the 3D view did not draw";
  // The opaque base's back faces are culled, so the painter's sort cannot put them over its
  // front (the rim artefacts): fewer triangles are painted than the parts have.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(d.out, m, std::regex("([0-9]+) of ([0-9]+) triangles drawn")))
      << d.out.substr(0, 2000);
  const long painted = std::stol(m[1]), total = std::stol(m[2]);
  EXPECT_GT(painted, total / 3);
  EXPECT_LT(painted, total);
  EXPECT_EQ(d.err.find("Uncaught"), std::string::npos) << d.err;
  EXPECT_EQ(d.err.find(":ERROR:CONSOLE"), std::string::npos) << d.err;
}

TEST(AnalysisOfADesign, RefinedBaseStallsUnderOneDegreeAndIsReverified) {
  design::Design d = cylinder_design();
  const design::DesignSettings s = test::pla_settings();
  Result<design::BaseTessellation> t = analysis::refine_base_for_flat_spots(d, s);
  ASSERT_TRUE(t);
  const double c = d.check.whole.center_of_mass_mm.z();
  EXPECT_LT(analysis::stall_tilt_deg(analysis::tessellated_meridian(d.base, *t), c), 1.0);
  const analysis::FlatSpots f = analysis::analyse_flat_spots(d.base_toy, d.base, *t, c, 0.2);
  EXPECT_TRUE(f.facets_ok) << f.facet_stall_deg;
  EXPECT_NEAR(d.check.whole.mass_g, cylinder_design().check.whole.mass_g,
              1e-3 * d.check.whole.mass_g);
  EXPECT_TRUE(d.check.rights_itself());
}

TEST(AnalysisOfADesign, CylinderDesignRightsItselfInEveryDirection) {
  const analysis::ToyAnalysis& a = cylinder_analysis();
  EXPECT_TRUE(a.tilt.upright) << a.tilt.rest_tilt_deg;
  EXPECT_EQ(a.tilt.curves.size(), 360u);
  EXPECT_GT(a.tilt.min_righting_tilt_deg, 45.0);
  EXPECT_GT(a.tilt.min_barrier_mj, 0.0);
  EXPECT_GT(a.rocking.period_s, 0.0);
  EXPECT_NEAR(a.rocking.period_s / a.rocking.formula_period_s, 1.0, 0.1);
  EXPECT_EQ(a.tolerance.samples, 1000);
}

TEST(AnalysisOfADesign, UpperPartOverhangingTheRimReportsTheReducedSwing) {
  // A wide, low disc on a thin stem: the base cannot be as wide as U's footprint... so a
  // footprint wider than the rim (the design core notes it) touches the floor first.
  const mesh::TriangleMesh stem = test::cylinder_mesh(12.0, 0.0, 10.0, 96);
  mesh::TriangleMesh disc = test::cylinder_mesh(45.0, 10.0, 16.0, 128);
  mesh::TriangleMesh toy = stem;
  const auto offset = static_cast<std::uint32_t>(toy.vertices.size());
  toy.vertices.insert(toy.vertices.end(), disc.vertices.begin(), disc.vertices.end());
  for (mesh::Triangle t : disc.triangles)
    toy.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  Result<design::PreparedUpper> upper = design::prepare_upper(toy, {});
  ASSERT_TRUE(upper) << upper.error().describe();
  Result<design::Design> d = design::design_toy(*upper, test::pla_settings());
  ASSERT_TRUE(d) << d.error().describe();
  const analysis::ToyAnalysis a = analysis::analyse_toy(*d, test::pla_settings(), {});
  EXPECT_EQ(a.tilt.min_leaves_base_to, analysis::ContactPart::kUpper);
  EXPECT_LT(a.tilt.min_leaves_base_deg, d->check.amplitude_deg - 1.0);
  bool warned = false;
  for (const std::string& w : a.warnings)
    warned |= w.find("upper part touches") != std::string::npos;
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace rolypoly::report

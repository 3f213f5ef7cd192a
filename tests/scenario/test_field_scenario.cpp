// The field scenarios end to end: the column's stresses and verdicts against the rheology library at each
// depth, the paper's field example (Melosh says fluidised, the law says not), the law's uncertainty carried
// to the weakened depth range, the seismic slope against Newmark, the report's sections, and bad scenes.
#include <cstdio>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>


#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/scenario/field_report.hpp"
#include "vibrheo/scenario/field_scenario.hpp"
#include "test_support.hpp"

using namespace vibrheo;
using scenario::FieldScene;

namespace {

std::string write_text(const std::string& dir, const std::string& name, const std::string& text) {
  const auto p = (std::filesystem::path(dir) / name).string();
  std::ofstream(p) << text;
  return p;
}

// A small shallow-fault scene: coarse grains near the surface under a strong 50 Hz, 5 g sinusoid (the near
// field of an impact), so that the top centimetre weakens under the law. Under gravity Gamma = a rho_s d /
// sigma' = (a/g) d / [(1 - n) z]: a layer deeper than a few grains is weakened only where a >> g.
const char* kShallowScene = R"(
[scenario]
kind = "shallow_fault"
[material]
d = 2e-3
E = 70e9
rho_s = 2650.0
porosity = 0.4
e_n = 0.5
[site]
depth_min = 1e-5
depth_max = 1.0
depth_points = 41
[motion]
a_peak = 50.0
f = 50.0
start = 0.2
duration = 1.0
[gouge]
depth = 1e-4
thickness = 2e-3
prestress = 0.9
[fem]
lambda = 1e-2
after = 0.5
[uncertainty]
samples = 100
)";

// Writes P with its calibration record `rec` into DIR/law.json; returns the path.
std::string write_calibrated_law(const std::string& dir, rheology::VibrationLawParameters P,
                                 const rheology::CalibrationRecord& rec) {
  P.calibration = rec;
  const auto law_path = (std::filesystem::path(dir) / "law.json").string();
  rheology::write_law_file(law_path, P);
  return law_path;
}

// A seismic slope of dry sand at 26 deg, 2 m deep, mu_s0 = 0.6, under a 2 m/s^2, 2 Hz sine of `duration`
// seconds from t = 0.2 s; `fem_tail` ends the [fem] table (after lambda = 1e-4) and may add tables.
std::string slope_scene(double duration, const std::string& fem_tail, const std::string& law_file = "") {
  return "[scenario]\nkind = \"seismic_slope\"\n[material]\nd = 1e-3\n[site]\ndepth_max = 2.0\ndepth_points = 11\n"
         "[motion]\na_peak = 2.0\nf = 2.0\nstart = 0.2\nduration = " + std::to_string(duration) +
         "\n[slope]\nangle_deg = 26.0\ndepth = 2.0\n[law]\nmu_s0 = 0.6\n" +
         (law_file.empty() ? std::string() : "file = \"" + law_file + "\"\n") + "[fem]\nlambda = 1e-4\n" + fem_tail;
}

}  // namespace

TEST_CASE("effective stress follows the overburden and the water table", "[scenario][field]") {
  auto s = scenario::parse_field_scene(kShallowScene, "test");
  const double g = s.g, rho_dry = 0.6 * 2650.0;
  CHECK(scenario::effective_stress(s, 3.0) == Approx(rho_dry * g * 3.0));
  s.pore_pressure = "hydrostatic";
  s.water_table = 1.0;
  // Below the water table the buoyant weight: sigma' = rho_dry g z_w + (1 - n)(rho_s - rho_w) g (z - z_w).
  CHECK(scenario::effective_stress(s, 3.0) == Approx(rho_dry * g * 1.0 + 0.6 * (2650.0 - 1000.0) * g * 2.0));
  CHECK(scenario::effective_stress(s, 0.5) == Approx(rho_dry * g * 0.5));
  s.pore_pressure = "ratio";
  s.pore_pressure_ratio = 0.4;
  CHECK(scenario::effective_stress(s, 3.0) == Approx(0.6 * rho_dry * g * 3.0));
}

TEST_CASE("the paper's field example: Melosh fluidises the whole column and the law nowhere", "[scenario][field]") {
  const auto scene = scenario::default_field_scene();
  const auto r = scenario::run_field_scenario(scene);
  REQUIRE(r.column.size() == scene.depth_points);
  // Around 10 m the paper quotes Gamma ~ 4e-6 and a Melosh ratio ~ 3 at 0.25 MPa; here sigma' = 0.156 MPa.
  const auto& row = *std::min_element(r.column.begin(), r.column.end(),
                                      [](const auto& a, const auto& b) { return std::abs(a.z - 10.0) < std::abs(b.z - 10.0); });
  CHECK(row.point.groups.Gamma == Approx(1.05 / row.sigma_eff).epsilon(0.02));
  CHECK(row.point.groups.melosh_ratio > 1.0);
  REQUIRE(r.melosh.size() == 1);
  CHECK(r.melosh.front().first == Approx(scene.depth_min));
  CHECK(r.melosh.front().second == Approx(scene.depth_max));
  CHECK(r.vibrheo.empty());
  CHECK(r.dijksman.empty());
  // The gouge at 10 m is not weakened: it slips no more than the regularisation's creep.
  REQUIRE(r.fem.converged);
  CHECK(r.fem.final_slip < 2.0 * r.fem.creep_floor);
  CHECK(r.fem.base_mu_s_ratio_min == Approx(1.0));
  CHECK_FALSE(r.envelope_notes.empty());  // p_tilde ~ 1e-10 is far outside the calibrated envelope
}

TEST_CASE("every depth's verdicts are the rheology library's for its weakest shaking state", "[scenario][field]") {
  const auto scene = scenario::parse_field_scene(kShallowScene, "test");
  const auto r = scenario::run_field_scenario(scene);
  const rheology::VibrationLaw law(r.law);
  REQUIRE(r.motion.states.size() == 1);
  bool any = false, none = false;
  for (const auto& row : r.column) {
    rheology::PhysicalInputs in;
    in.A = r.motion.states[0].A;
    in.f = r.motion.states[0].f;
    in.d = scene.d;
    in.rho = scene.rho_s;
    in.E = scene.E;
    in.p = row.sigma_eff;
    in.e_n = scene.e_n;
    const auto pt = rheology::evaluate_scenario(in, law);
    CHECK(row.vibrheo == pt.verdicts.vibrheo);
    CHECK(row.melosh == pt.verdicts.melosh);
    CHECK(row.dijksman == pt.verdicts.dijksman);
    any = any || row.vibrheo;
    none = none || !row.vibrheo;
  }
  CHECK(any);   // the shallowest depths weaken
  CHECK(none);  // the deep ones do not
  // Weakening is shallow: one interval from the top.
  REQUIRE(r.vibrheo.size() == 1);
  CHECK(r.vibrheo.front().first == Approx(scene.depth_min));
  // The gouge sits inside the weakened range: it slips while shaken, far above its creep floor, and stops.
  REQUIRE(r.fem.converged);
  CHECK(r.fem.base_mu_s_ratio_min < 0.5);
  CHECK(r.fem.slip_during > 10.0 * r.fem.creep_floor);
  CHECK(r.fem.slip_after < 0.1 * r.fem.slip_during);
}

TEST_CASE("the report names the parameters the law's calibration did not determine", "[scenario][field]") {
  // A calibrated law whose fit left the frequency gate undetermined (kept at the paper's value): a verdict that
  // rests on it is the paper's, and the report and summary.json must say so; a determined one is not listed.
  const vibrheo::test::TempDir tmp("vibrheo-field-undetermined");
  const auto dir = tmp.path().string();
  auto P = rheology::VibrationLawParameters::paper_figures();
  rheology::CalibrationRecord rec;
  rec.method = "test";
  rheology::ParameterUncertainty off;
  off.name = "gates.f_tilde_off";
  off.identifiable = false;
  rec.parameters.push_back(off);
  rheology::ParameterUncertainty mu;
  mu.name = "mu_s0";
  mu.value = P.mu_s0;
  mu.ci95 = rheology::Range{0.11, 0.13};
  rec.parameters.push_back(mu);
  auto scene = scenario::parse_field_scene(kShallowScene, "test");
  scene.law_file = write_calibrated_law(dir, P, rec);
  const auto r = scenario::run_field_scenario(scene);
  const auto report = scenario::field_report_markdown(r, {});
  CHECK(report.find("did not determine gates.f_tilde_off = 1 (") != std::string::npos);
  CHECK(report.find("mu_s0 = 0.12 (") == std::string::npos);
  const auto summary = nlohmann::json::parse(scenario::field_summary_json(r));
  REQUIRE(summary["law"]["undetermined"].size() == 1);
  CHECK(summary["law"]["undetermined"][0].get<std::string>() == "gates.f_tilde_off = 1");
}

TEST_CASE("the law's calibrated intervals spread the weakened depth range around the nominal one", "[scenario][field]") {
  const vibrheo::test::TempDir tmp("vibrheo-field-unc");
  const auto dir = tmp.path().string();
  // A law with a calibration record: beta and A2_over_p_half of each anchor with 95 % intervals.
  auto P = rheology::VibrationLawParameters::paper_figures();
  rheology::CalibrationRecord rec;
  rec.method = "test";
  for (std::size_t i = 0; i < P.anchors.size(); ++i) {
    const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
    rheology::ParameterUncertainty h;
    h.name = key + ".A2_over_p_half";
    h.value = P.anchors[i].A2_over_p_half;
    h.ci95 = rheology::Range{P.anchors[i].A2_over_p_half / 10.0, P.anchors[i].A2_over_p_half * 10.0};
    rec.parameters.push_back(h);
  }
  rheology::ParameterUncertainty g;
  g.name = "gates.Gamma_on";
  g.value = P.Gamma_on;
  g.ci95 = rheology::Range{P.Gamma_on / 3.0, P.Gamma_on * 3.0};
  rec.parameters.push_back(g);
  auto scene = scenario::parse_field_scene(kShallowScene, "test");
  scene.law_file = write_calibrated_law(dir, P, rec);
  const auto r = scenario::run_field_scenario(scene);
  const auto& u = r.uncertainty;
  REQUIRE(u.samples > 50);
  CHECK(u.parameters.size() == P.anchors.size() + 1);
  REQUIRE(u.bottom_lo);
  REQUIRE(!r.vibrheo.empty());
  const double nominal_bottom = r.vibrheo.front().second;
  CHECK(*u.bottom_lo <= nominal_bottom);
  CHECK(*u.bottom_hi >= nominal_bottom);
  CHECK(*u.bottom_hi > *u.bottom_lo);  // the intervals matter here
  // The probability of weakening falls with depth from 1 at the top.
  CHECK(r.column.front().weakened_probability > 0.9);
  CHECK(r.column.back().weakened_probability < 0.1);
  // And to the FEM slip: the 2.5 % and 97.5 % draws bracket the nominal law's slip.
  REQUIRE(r.fem.slip_95);
  CHECK(r.fem.slip_95->first <= r.fem.final_slip * 1.001);
  CHECK(r.fem.slip_95->second >= r.fem.final_slip * 0.999);
}

TEST_CASE("a seismic slope slides as Newmark's block does when the law sees no weakening", "[scenario][field]") {
  const vibrheo::test::TempDir tmp("vibrheo-field-slope");
  const auto dir = tmp.path().string();
  const auto scene = scenario::read_field_scene(write_text(dir, "slope.toml", slope_scene(2.0, "after = 1.0\n")));
  const auto r = scenario::run_field_scenario(scene);
  REQUIRE(r.slope);
  const auto& c = *r.slope;
  CHECK(c.factor_of_safety == Approx(0.6 / std::tan(26.0 * M_PI / 180.0)));
  CHECK(c.critical_acceleration == Approx((c.factor_of_safety - 1.0) * scene.g * std::sin(26.0 * M_PI / 180.0)));
  REQUIRE(r.fem.converged);
  REQUIRE(c.newmark.final_displacement > 0.0);
  // No weakening where the layer slides (Gamma ~ 1e-4 at its base): the layer slides when the block does, a
  // little less for the rate part of mu(I), a little more for the creep.
  CHECK(r.fem.base_mu_s_ratio_min == Approx(1.0));
  // The surface moves more, by the shear of the shaken surface skin over the layer (p -> 0, Gamma large: the
  // law weakens the grains there), which the block does not have.
  CHECK(r.fem.final_slip >= r.fem.final_bulk_displacement);
  CHECK(r.fem.final_slip - r.fem.final_bulk_displacement < 0.5 * c.newmark.final_displacement);
  // The layer's bulk is the block's analogue: it rides on the basal band and slides as the block does.
  CHECK(r.fem.final_bulk_displacement == Approx(c.newmark.final_displacement).epsilon(0.1));
  CHECK(r.fem.final_bulk_displacement <= r.fem.final_slip * (1.0 + 1e-9));
  CHECK(c.departure.find("the layer's bulk") != std::string::npos);
  REQUIRE(c.jibson);
  CHECK(c.jibson->lower < c.newmark.final_displacement);
  CHECK(c.jibson->upper > c.newmark.final_displacement);
  CHECK(c.departure.find("rate part") != std::string::npos);
  // The default law is calibrated: its draws carry its uncertainty to the slip, but the scene's mu_s0 (a field
  // sand's 0.6) is not replaced by the DEM's calibrated interval (~0.11, FS < 1: a slide of hundreds of metres).
  CHECK(std::find(r.uncertainty.parameters.begin(), r.uncertainty.parameters.end(), "mu_s0") ==
        r.uncertainty.parameters.end());
  REQUIRE(r.fem.slip_95);
  CHECK(r.fem.slip_95->first <= r.fem.final_slip * 1.001);
  CHECK(r.fem.slip_95->second >= r.fem.final_slip * 0.999);
  CHECK(r.fem.slip_95->second < 2.0 * c.newmark.final_displacement);
}

TEST_CASE("a shaken slope's weakened surface skin that no friction holds is diagnosed, and the bulk is compared",
          "[scenario][field]") {
  // The same slope, its mesh graded toward the surface so that the top points lie where p -> 0 and the
  // shaking weakens the grains fully: there mu_s0 w + (mu_2 - mu_s0) < tan(theta), and the law lets that skin
  // accelerate without bound. The top's slip is then the skin's; the layer's bulk still slides as the block.
  // The skin needs a rate part with a bound: the default law with a JFP rate part of mu_2 - mu_s0 = 0.13 (a power
  // law's rate part grows without bound, and some shear rate then holds every skin).
  const vibrheo::test::TempDir tmp("vibrheo-field-skin");
  const auto dir = tmp.path().string();
  auto bounded = rheology::default_law();
  bounded.rate.form = "jfp";
  bounded.rate.mu_2 = bounded.mu_s0 + 0.13;
  bounded.rate.I_0 = 0.043;
  bounded.calibration.reset();
  const std::string law_path = (tmp.path() / "bounded-rate-law.json").string();
  rheology::write_law_file(law_path, bounded);
  const auto scene = scenario::read_field_scene(write_text(
      dir, "slope.toml", slope_scene(1.0, "grading = 2.0\nafter = 0.5\n[uncertainty]\nsamples = 0\n", law_path)));
  CHECK(scene.fem_grading == 2.0);
  const auto r = scenario::run_field_scenario(scene);
  REQUIRE(r.slope);
  REQUIRE(r.fem.converged);
  const auto& c = *r.slope;
  INFO("top " << r.fem.final_slip << " m, bulk " << r.fem.final_bulk_displacement << " m, Newmark "
              << c.newmark.final_displacement << " m, skin " << r.fem.unbounded_skin << " m");
  CHECK(r.fem.unbounded_skin > 0.0);
  CHECK(r.fem.unbounded_skin < 0.01 * 2.0);  // a skin, not the layer
  CHECK(r.law.mu_s0 * r.fem.unbounded_skin_w + 0.13 < std::tan(26.0 * M_PI / 180.0));
  bool warned = false;
  for (const auto& w : r.warnings) warned = warned || (w.find("no friction left") != std::string::npos &&
                                                       w.find("tan(theta)") != std::string::npos);
  CHECK(warned);
  CHECK(r.fem.final_slip > 2.0 * r.fem.final_bulk_displacement);
  CHECK(r.fem.final_bulk_displacement == Approx(c.newmark.final_displacement).epsilon(0.1));
}

TEST_CASE("the report has every section and the data files are written", "[scenario][field]") {
  const vibrheo::test::TempDir tmp("vibrheo-field-report");
  const auto dir = tmp.path().string();
  const auto scene = scenario::parse_field_scene(kShallowScene, "test");
  const auto r = scenario::run_field_scenario(scene);
  const auto files = scenario::write_field_data(r, dir);
  for (const char* f : {"summary.json", "column.csv", "fem.csv", "motion.csv", "phase.csv"})
    CHECK(std::filesystem::exists(std::filesystem::path(dir) / f));
  const auto md = scenario::field_report_markdown(r, {"depth-profile.png"});
  for (const char* section : {"## Inputs", "## Dimensionless groups down the column", "## Verdicts", "## Uncertainty",
                              "## Law and validity envelope", "## FEM response", "## What was active and why",
                              "## Figures", "Dijksman", "Melosh", "vibrheo", "![depth-profile.png]"})
    CHECK(md.find(section) != std::string::npos);
}

TEST_CASE("bad scene files are refused with the key and the line", "[scenario][field]") {
  CHECK_THROWS_WITH(scenario::parse_field_scene("[material]\nd = 1e-3\ncolour = 3\n", "s.toml"),
                    Catch::Contains("material.colour") && Catch::Contains("s.toml:3"));
  CHECK_THROWS_WITH(scenario::parse_field_scene("[motion]\nA = 1e-3\nf = 10\nrecord = \"r.csv\"\n", "s.toml"),
                    Catch::Contains("motion.record") && Catch::Contains("not both"));
  CHECK_THROWS_WITH(scenario::parse_field_scene("[material]\ne_n = 1.5\n[motion]\nA = 1e-3\nf = 10\n", "s.toml"),
                    Catch::Contains("material.e_n"));
  CHECK_THROWS_WITH(scenario::parse_field_scene("[scenario]\nkind = \"volcano\"\n", "s.toml"),
                    Catch::Contains("scenario.kind") && Catch::Contains("shallow_fault"));
  CHECK_THROWS_WITH(scenario::parse_field_scene("[motion]\nA = 1e-3\nf = 10\n[slope]\nangle_deg = 5\n", "s.toml"),
                    Catch::Contains("slope") && Catch::Contains("shallow_fault"));
  CHECK_THROWS_WITH(scenario::parse_field_scene("[motion\nA = 1\n", "s.toml"), Catch::Contains("malformed TOML"));
  // A record with a NaN is refused by the record reader, naming its line.
  const vibrheo::test::TempDir tmp("vibrheo-field-bad");
  const auto dir = tmp.path().string();
  write_text(dir, "r.csv", "t_s,a_m_s2\n0,0\n0.01,1\n0.02,nan\n");
  const auto scene_path = write_text(dir, "s.toml", "[motion]\nrecord = \"r.csv\"\n");
  const auto scene = scenario::read_field_scene(scene_path);
  CHECK_THROWS_WITH(scenario::run_field_scenario(scene), Catch::Contains("r.csv:4"));
  // A slope steeper than the law's friction fails without shaking: refused with the allowed angle.
  const auto steep = scenario::parse_field_scene(
      "[scenario]\nkind = \"seismic_slope\"\n[motion]\na_peak = 1\nf = 2\n[slope]\nangle_deg = 10\n", "s.toml");
  CHECK_THROWS_WITH(scenario::run_field_scenario(steep), Catch::Contains("slope.angle_deg") && Catch::Contains("FS"));
}

TEST_CASE("a record that ends moving is flagged, and motion.baseline corrects it for everything downstream",
          "[scenario][field][baseline]") {
  const vibrheo::test::TempDir tmp("vibrheo-field-baseline");
  const auto dir = tmp.path().string();
  // 4 s of a 5 Hz, 2 m/s^2 tone with a 0.1 m/s^2 offset: the raw ground ends at ~0.4 m/s against a peak of
  // ~0.1 m/s from the tone alone.
  std::string csv = "t_s,a_m_s2\n";
  for (int k = 0; k <= 800; ++k) {
    const double t = k * 5e-3;
    csv += std::to_string(t) + "," + std::to_string(2.0 * std::sin(2.0 * 3.141592653589793 * 5.0 * t) + 0.1) + "\n";
  }
  write_text(dir, "offset.csv", csv);
  const auto raw_path = write_text(dir, "raw.toml", "[motion]\nrecord = \"offset.csv\"\n");
  const auto raw = scenario::prepare_ground_motion(scenario::read_field_scene(raw_path));
  CHECK(raw.baseline == "none");
  CHECK(raw.end_velocity == Approx(0.4).epsilon(0.05));
  REQUIRE(raw.notes.size() == 1);
  CHECK_THAT(raw.notes[0], Catch::Contains("ends with the ground moving") && Catch::Contains("motion.baseline"));
  const auto fixed_path = write_text(dir, "fixed.toml", "[motion]\nrecord = \"offset.csv\"\nbaseline = \"mean\"\n");
  const auto fixed = scenario::prepare_ground_motion(scenario::read_field_scene(fixed_path));
  CHECK(fixed.baseline == "mean");
  CHECK(std::abs(fixed.end_velocity) < 1e-9);
  CHECK(fixed.end_velocity_raw == Approx(raw.end_velocity));
  CHECK(fixed.notes.empty());
  CHECK_THAT(fixed.description, Catch::Contains("baseline mean corrected"));
  // Corrected before anything reads it: the record every consumer gets has the offset removed.
  CHECK(raw.acceleration.a[10] - fixed.acceleration.a[10] == Approx(0.1).epsilon(0.02));
  // A sinusoid has no baseline to correct; an unknown correction is refused by name.
  CHECK_THROWS_WITH(scenario::parse_field_scene("[motion]\nA = 1e-3\nf = 10\nbaseline = \"mean\"\n", "s.toml"),
                    Catch::Contains("motion.baseline") && Catch::Contains("sinusoid"));
  CHECK_THROWS_WITH(scenario::read_field_scene(write_text(dir, "bad.toml", "[motion]\nrecord = \"offset.csv\"\nbaseline = \"detrend\"\n")),
                    Catch::Contains("motion.baseline") && Catch::Contains("velocity-linear"));
}

TEST_CASE("law draws outside the parameters' ranges are drawn again, counted and reported", "[scenario][field]") {
  const vibrheo::test::TempDir tmp("vibrheo-field-trunc");
  const auto dir = tmp.path().string();
  // beta = 0.1 with a 95 % interval reaching below zero (as the first reference calibration's does).
  auto P = rheology::VibrationLawParameters::paper_figures();
  P.anchors[0].beta = 0.1;
  rheology::CalibrationRecord rec;
  rec.method = "test";
  rheology::ParameterUncertainty b;
  b.name = "amplitude.by_en[0].beta";
  b.value = 0.1;
  b.ci95 = rheology::Range{-0.2, 0.4};
  rec.parameters.push_back(b);
  auto scene = scenario::parse_field_scene(kShallowScene, "test");
  scene.law_file = write_calibrated_law(dir, P, rec);
  const auto r = scenario::run_field_scenario(scene);
  // A normal draw from [-0.2, 0.4] (mean 0.1, sd 0.6 / 3.92 = 0.153) falls at or below 0 with probability 26 %: those are
  // drawn again, so every sample is a valid law, and the note counts the redrawn ones.
  CHECK(r.uncertainty.samples == scene.samples);
  CHECK_THAT(r.uncertainty.note, Catch::Contains("drawn again") && Catch::Contains("amplitude.by_en[0].beta"));
  const auto counted = r.uncertainty.note.find("truncated to valid laws: ");
  REQUIRE(counted != std::string::npos);
  unsigned rejected = 0, attempts = 0;
  REQUIRE(std::sscanf(r.uncertainty.note.c_str() + counted, "truncated to valid laws: %u of %u", &rejected, &attempts) == 2);
  CHECK(attempts == scene.samples + rejected);
  const double fraction = static_cast<double>(rejected) / attempts;
  INFO(r.uncertainty.note);
  CHECK(fraction > 0.15);  // 100 samples: the count of redraws is within ~3 sigma of 26 %
  CHECK(fraction < 0.37);
  for (const auto& w : r.warnings) CHECK(w.find("law draws were valid") == std::string::npos);
}

TEST_CASE("the weakened range under uncertainty says whether the column weakens at all", "[scenario][field]") {
  // The ends' 95 % ranges are over the draws that weaken: a range quoted for 4 % of the draws is not a
  // "weakens (95 %)" statement.
  scenario::DepthUncertainty u;
  CHECK(scenario::weakened_range_text(u).empty());  // no draws
  u.samples = 100;
  CHECK(scenario::weakened_range_text(u) == "does not weaken (95 %): no draw weakens anywhere in the column");
  u.top_lo = u.top_hi = 0.001;
  u.bottom_lo = 0.002;
  u.bottom_hi = 0.004;
  u.weakened_fraction = 1.0;
  CHECK(scenario::weakened_range_text(u) ==
        "weakens (95 %) from a top between 0.001 and 0.001 m to a bottom between 0.002 and 0.004 m depth");
  u.weakened_fraction = 0.04;
  CHECK(scenario::weakened_range_text(u).rfind("may weaken: 4 % of the draws weaken, from a top", 0) == 0);
  u.weakened_fraction = 0.02;
  CHECK(scenario::weakened_range_text(u).rfind("does not weaken (95 %): 2 % of the draws weaken somewhere", 0) == 0);
}

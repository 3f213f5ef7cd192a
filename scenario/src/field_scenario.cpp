#include "vibrheo/scenario/field_scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "vibrheo/rheology/toml_table.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/order_statistics.hpp"
#include "vibrheo/scenario/synthetic_record.hpp"

namespace vibrheo::scenario {

using rheology::InputError;

// ---------------------------------------------------------------------------------------------------------
// The scene file.

void FieldScene::validate() const {
  rheology::require_positive("material.d", d, "m");
  rheology::require_positive("material.E", E, "Pa");
  rheology::require_positive("material.rho_s", rho_s, "kg/m^3");
  rheology::require_in_interval("material.porosity", porosity, 0.0, true, 1.0, false);
  rheology::require_restitution("material.e_n", e_n);
  rheology::require_positive("site.depth_min", depth_min, "m");
  rheology::require_in_interval("site.depth_max", depth_max, depth_min, false, 1e5, true);
  if (depth_points < 2 || depth_points > 100000)
    throw InputError("site.depth_points", "got " + std::to_string(depth_points) + "; allowed: 2 - 100000");
  if (pore_pressure != "dry" && pore_pressure != "hydrostatic" && pore_pressure != "ratio")
    throw InputError("site.pore_pressure", "got '" + pore_pressure + "'; allowed: \"dry\", \"hydrostatic\", \"ratio\"");
  if (pore_pressure == "hydrostatic") rheology::require_non_negative("site.water_table", water_table, "m");
  if (pore_pressure == "ratio") rheology::require_in_interval("site.pore_pressure_ratio", pore_pressure_ratio, 0.0, true, 1.0, false);
  rheology::require_positive("site.rho_w", rho_w, "kg/m^3");
  rheology::require_positive("site.g", g, "m/s^2");
  if (has_record()) {
    if (A > 0.0 || a_peak > 0.0 || f > 0.0)
      throw InputError("motion.record", "give either a record or a sinusoid (A or a_peak, and f), not both");
    if (method != "window" && method != "band")
      throw InputError("motion.method", "got '" + method + "'; allowed: \"window\", \"band\"");
    rheology::require_positive("motion.window", window, "s");
    parse_baseline_correction(baseline, "motion.baseline");
  } else {
    if (baseline != "none")
      throw InputError("motion.baseline", "got '" + baseline + "'; a sinusoid is synthesised without an offset: "
                                          "allowed only \"none\" (baseline correction is for a record)");
    if ((A > 0.0) == (a_peak > 0.0))
      throw InputError("motion.A", "give the sinusoid's displacement amplitude A [m] or its peak acceleration a_peak "
                                   "[m/s^2] (exactly one, > 0), or a record file");
    rheology::require_positive("motion.f", f, "Hz");
    rheology::require_non_negative("motion.start", start, "s");
    rheology::require_positive("motion.duration", duration, "s");
  }
  if (kind == FieldKind::shallow_fault) {
    rheology::require_positive("gouge.depth", gouge_depth, "m");
    rheology::require_positive("gouge.thickness", gouge_thickness, "m");
    rheology::require_in_interval("gouge.prestress", prestress, 0.0, true, 1.0, false);
  } else {
    rheology::require_in_interval("slope.angle_deg", slope_angle_deg, 0.0, false, 60.0, false);
    rheology::require_positive("slope.depth", slope_depth, "m");
    if (pore_pressure != "dry")
      throw InputError("site.pore_pressure", "the seismic slope is dry in this version (its 1D layer has no pore "
                                             "pressure); allowed: \"dry\"");
  }
  if (fem_degree < 1 || fem_degree > 4)
    throw InputError("fem.degree", "got " + std::to_string(fem_degree) + "; allowed: 1 - 4");
  if (fem_cells < 2 || fem_cells > 2000)
    throw InputError("fem.cells", "got " + std::to_string(fem_cells) + "; allowed: 2 - 2000");
  rheology::require_in_interval("fem.grading", fem_grading, 1.0, true, 4.0, true);
  rheology::require_positive("fem.lambda", fem_lambda, "1/s");
  rheology::require_non_negative("fem.after", fem_after, "s");
  rheology::require_positive("fem.output_every", fem_output_every, "s");
  // Sizes, before anything is allocated: the synthesised sinusoid's samples and the FEM's outputs.
  if (!has_record())
    rheology::require_count_at_most("motion.duration",
                                    "got " + rheology::format_short(duration) + " s at 40 samples a cycle of " +
                                        rheology::format_short(f) + " Hz",
                                    (start + duration) * 40.0 * f, 1e7, "ground-motion samples");
  const double t_fem = (has_record() ? 0.0 : start + duration) + fem_after;
  rheology::require_count_at_most(fem_after > t_fem - fem_after ? "fem.after" : "fem.output_every",
                                  "the FEM runs " + rheology::format_short(t_fem) +
                                      " s (the motion, then fem.after) with outputs every " +
                                      rheology::format_short(fem_output_every) + " s",
                                  t_fem / fem_output_every, fem::Layer1DScene::max_outputs, "outputs");
  if (law_mu_s0) rheology::require_in_interval("law.mu_s0", *law_mu_s0, 0.0, false, 2.0, true);
  if (samples > 100000) throw InputError("uncertainty.samples", "got " + std::to_string(samples) + "; allowed: 0 - 100000");
}

FieldScene parse_field_scene(const std::string& text, const std::string& origin) {
  const toml::table root = rheology::parse_toml(text, origin, "scene");
  rheology::require_known_tables(
      root, {"scenario", "material", "site", "motion", "gouge", "slope", "fem", "law", "uncertainty"}, origin);
  FieldScene s;
  s.path = origin;
  const auto sc = rheology::TomlTable::in(root, "scenario", origin);
  sc.allow({"kind", "name"});
  std::string kind = "shallow_fault";
  sc.read("kind", kind);
  if (kind == "shallow_fault") s.kind = FieldKind::shallow_fault;
  else if (kind == "seismic_slope") s.kind = FieldKind::seismic_slope;
  else
    throw InputError("scenario.kind", sc.where("kind") + ": got '" + kind +
                                          "'; allowed: \"shallow_fault\", \"seismic_slope\"");
  sc.read("name", s.name);

  const auto m = rheology::TomlTable::in(root, "material", origin);
  m.allow({"d", "E", "rho_s", "porosity", "e_n"});
  m.read("d", s.d);
  m.read("E", s.E);
  m.read("rho_s", s.rho_s);
  m.read("porosity", s.porosity);
  m.read("e_n", s.e_n);

  const auto site = rheology::TomlTable::in(root, "site", origin);
  site.allow({"depth_min", "depth_max", "depth_points", "pore_pressure", "water_table", "pore_pressure_ratio", "rho_w", "g"});
  site.read("depth_min", s.depth_min);
  site.read("depth_max", s.depth_max);
  site.read("depth_points", s.depth_points);
  site.read("pore_pressure", s.pore_pressure);
  site.read("water_table", s.water_table);
  site.read("pore_pressure_ratio", s.pore_pressure_ratio);
  site.read("rho_w", s.rho_w);
  site.read("g", s.g);

  const auto mo = rheology::TomlTable::in(root, "motion", origin);
  mo.allow({"A", "a_peak", "f", "start", "duration", "record", "method", "window", "baseline"});
  mo.read("A", s.A);
  mo.read("a_peak", s.a_peak);
  mo.read("f", s.f);
  mo.read("start", s.start);
  mo.read("duration", s.duration);
  mo.read("record", s.record);
  mo.read("method", s.method);
  mo.read("window", s.window);
  mo.read("baseline", s.baseline);
  if (s.has_record()) {
    std::filesystem::path p(s.record);
    if (p.is_relative() && origin.front() != '(') p = std::filesystem::path(origin).parent_path() / p;
    s.record_resolved = p.string();
  }

  const auto go = rheology::TomlTable::in(root, "gouge", origin);
  go.allow({"depth", "thickness", "prestress"});
  go.read("depth", s.gouge_depth);
  go.read("thickness", s.gouge_thickness);
  go.read("prestress", s.prestress);
  const auto sl = rheology::TomlTable::in(root, "slope", origin);
  sl.allow({"angle_deg", "depth"});
  sl.read("angle_deg", s.slope_angle_deg);
  sl.read("depth", s.slope_depth);
  if (s.kind == FieldKind::shallow_fault && sl.present())
    throw InputError("slope", origin + ": a [slope] table in a shallow_fault scene (scenario.kind)");
  if (s.kind == FieldKind::seismic_slope && go.present())
    throw InputError("gouge", origin + ": a [gouge] table in a seismic_slope scene (scenario.kind)");

  const auto fe = rheology::TomlTable::in(root, "fem", origin);
  fe.allow({"cells", "degree", "grading", "lambda", "after", "output_every"});
  fe.read("cells", s.fem_cells);
  fe.read("grading", s.fem_grading);
  fe.read("degree", s.fem_degree);
  fe.read("lambda", s.fem_lambda);
  fe.read("after", s.fem_after);
  fe.read("output_every", s.fem_output_every);

  const auto law = rheology::TomlTable::in(root, "law", origin);
  law.allow({"file", "mu_s0", "temperature"});
  law.read("file", s.law_file);
  law.read("temperature", s.temperature_law);
  if (law.has("temperature") && s.temperature_law.empty())
    throw InputError("law.temperature", law.where("temperature") + ": empty; allowed: builtin:temperature or a "
                                                                   "temperature law file's path");
  if (!s.temperature_law.empty() && !rheology::names_builtin_law(s.temperature_law)) {
    std::filesystem::path p(s.temperature_law);
    if (p.is_relative() && origin.front() != '(') p = std::filesystem::path(origin).parent_path() / p;
    s.temperature_law = p.string();
  }
  if (!s.law_file.empty() && !rheology::names_builtin_law(s.law_file)) {
    std::filesystem::path p(s.law_file);
    if (p.is_relative() && origin.front() != '(') p = std::filesystem::path(origin).parent_path() / p;
    s.law_file = p.string();
  }
  if (law.has("mu_s0")) {
    double v = 0.0;
    law.read("mu_s0", v);
    s.law_mu_s0 = v;
  }
  const auto un = rheology::TomlTable::in(root, "uncertainty", origin);
  un.allow({"samples", "seed"});
  un.read("samples", s.samples);
  unsigned int seed = 1;
  un.read("seed", seed);
  s.seed = seed;
  s.validate();
  return s;
}

FieldScene read_field_scene(const std::string& path) {
  return parse_field_scene(rheology::read_text_file("scene", path, "scene file (TOML)"), path);
}

FieldScene default_field_scene() { return parse_field_scene(default_field_scene_text(), "(embedded default)"); }

// ---------------------------------------------------------------------------------------------------------
// The ground motion.

GroundMotionInput prepare_ground_motion(const FieldScene& s) {
  GroundMotionInput g;
  if (!s.has_record()) {
    // A sinusoid: a_peak = A (2 pi f)^2; sampled at 40 points per cycle with short (half-cycle) ramps so that
    // Newmark and the FEM see the same motion the depth column does.
    const double A = s.A > 0.0 ? s.A : displacement_amplitude(s.a_peak, s.f);
    const double a = peak_acceleration(A, s.f);
    SineBurst b;
    b.pga = a;
    b.frequency = s.f;
    b.duration = s.duration;
    b.taper = std::min(0.5 / s.f, 0.5 * s.duration);
    b.lead = s.start;
    b.tail = 0.0;
    b.time_step = 1.0 / (40.0 * s.f);
    g.acceleration = make_sine_burst(b);
    g.pga = peak_ground_acceleration(g.acceleration);
    g.states.push_back({"sinusoid", s.start, s.start + s.duration, a, A, s.f});
    g.series.t = {s.start, s.start + s.duration};
    g.series.A = {A, A};
    g.series.f = {s.f, s.f};
    g.description = "sinusoid A = " + rheology::format_short(A) + " m, f = " + rheology::format_short(s.f) +
                    " Hz (a_peak = " + rheology::format_short(a) + " m/s^2) from t = " + rheology::format_short(s.start) +
                    " s for " + rheology::format_short(s.duration) + " s";
    return g;
  }
  {
    // Baseline: an acceleration offset integrates to a ground that keeps moving; the correction the scene
    // asks for is applied before anything reads the record, so the column, Newmark and the FEM share it.
    const auto raw = read_acceleration_record(s.record_resolved, "motion.record");
    const auto correction = parse_baseline_correction(s.baseline, "motion.baseline");
    g.baseline = to_string(correction);
    g.end_velocity_raw = integrate_record(raw).velocity.back();
    g.acceleration = correct_baseline(raw, correction);
    const auto kin = integrate_record(g.acceleration);
    g.end_velocity = kin.velocity.back();
    g.peak_velocity = kin.peak_velocity;
    if (std::abs(g.end_velocity) > 0.1 * g.peak_velocity)
      g.notes.push_back("the record ends with the ground moving at " + rheology::format_short(g.end_velocity) +
                        " m/s (" + rheology::format_short(100.0 * std::abs(g.end_velocity) / g.peak_velocity) +
                        " % of its peak velocity" +
                        (correction == BaselineCorrection::none ? "): an uncorrected baseline offset? set motion.baseline = "
                                                                  "\"mean\" or \"velocity-linear\" (docs/scenarios.md)"
                                                                : ") after the " + g.baseline + " baseline correction"));
  }
  g.pga = peak_ground_acceleration(g.acceleration);
  if (s.method == "window") {
    WindowOptions wo;
    wo.length = s.window;
    const auto windows = estimate_per_window(g.acceleration, wo, "motion.record");
    for (std::size_t i = 0; i < windows.size(); ++i) {
      const auto& w = windows[i];
      if (w.f <= 0.0) continue;  // a silent window
      g.states.push_back({"window " + std::to_string(i + 1) + " (" + rheology::format_short(w.t_start) + " - " +
                              rheology::format_short(w.t_end) + " s)",
                          w.t_start, w.t_end, w.a_peak, w.A, w.f});
    }
    g.series = shaking_series(windows);
    g.description = "record " + s.record + " (" + std::to_string(g.acceleration.size()) + " samples, " +
                    rheology::format_short(g.acceleration.duration()) + " s, PGA " + rheology::format_short(g.pga) +
                    " m/s^2) in " + std::to_string(windows.size()) + " windows of ~" + rheology::format_short(s.window) +
                    " s: per window a_peak, the Fourier peak f and A = a_peak / (2 pi f)^2";
  } else {
    const auto bands = split_into_octave_bands(g.acceleration, BandOptions{}, "motion.record");
    double best = -1.0;
    for (const auto& b : bands) {
      g.states.push_back({"band " + rheology::format_short(b.f_centre) + " Hz", g.acceleration.t.front(),
                          g.acceleration.t.back(), b.a_peak, b.A, b.f_centre});
      // The FEM takes one (A, f) at a time: the band with the largest Gamma (the largest peak acceleration)
      // drives its weakening.
      if (b.a_peak > best) {
        best = b.a_peak;
        g.series = band_shaking_series(b, s.window);
      }
    }
    g.description = "record " + s.record + " (" + std::to_string(g.acceleration.size()) + " samples, PGA " +
                    rheology::format_short(g.pga) + " m/s^2) in " + std::to_string(bands.size()) +
                    " octave bands: per band its peak acceleration at its centre frequency";
  }
  if (g.states.empty()) throw InputError("motion.record", s.record_resolved + ": the record is silent (a = 0 throughout)");
  g.description += "; baseline " + (g.baseline == "none" ? std::string("not corrected") : g.baseline + " corrected") +
                   " (ground velocity at the end " +
                   (g.baseline == "none" ? rheology::format_short(g.end_velocity)
                                         : rheology::format_short(g.end_velocity_raw) + " -> " + rheology::format_short(g.end_velocity)) +
                   " m/s, peak " + rheology::format_short(g.peak_velocity) + " m/s)";
  return g;
}

// ---------------------------------------------------------------------------------------------------------
// The column.

rheology::PhysicalInputs inputs_at(const FieldScene& s, const ShakingState& st, double sigma) {
  rheology::PhysicalInputs in;
  in.A = st.A;
  in.f = st.f;
  in.d = s.d;
  in.rho = s.rho_s;
  in.E = s.E;
  in.p = sigma;
  in.e_n = s.e_n;
  return in;
}

double effective_stress(const FieldScene& s, double z) {
  // Vertical total stress of a dry (above the water table) or saturated (below it) packing of porosity n:
  // rho_dry = (1 - n) rho_s, rho_sat = rho_dry + n rho_w; pore pressure hydrostatic below the water table,
  // or u = r_u sigma_v (a ratio, Bishop's r_u).
  const double rho_dry = (1.0 - s.porosity) * s.rho_s;
  if (s.pore_pressure == "dry") return rho_dry * s.g * z;
  if (s.pore_pressure == "ratio") return (1.0 - s.pore_pressure_ratio) * rho_dry * s.g * z;
  const double zw = s.water_table;
  if (z <= zw) return rho_dry * s.g * z;
  const double rho_sat = rho_dry + s.porosity * s.rho_w;
  const double sigma_v = rho_dry * s.g * zw + rho_sat * s.g * (z - zw);
  return sigma_v - s.rho_w * s.g * (z - zw);
}

namespace {

// The FEM solver's advice names its own scene keys (numerics.*); a field scene has them under [fem].
std::string in_field_keys(const std::string& diagnosis) {
  return std::regex_replace(diagnosis, std::regex("numerics\\."), "fem.");
}

std::vector<double> column_depths(const FieldScene& s) {
  std::vector<double> z(s.depth_points);
  const double l0 = std::log10(s.depth_min), l1 = std::log10(s.depth_max);
  for (unsigned int i = 0; i < s.depth_points; ++i)
    z[i] = std::pow(10.0, l0 + (l1 - l0) * static_cast<double>(i) / static_cast<double>(s.depth_points - 1));
  return z;
}


// The lowest mu_s/mu_s0 over the states at one depth, and which state gives it.
std::pair<double, std::size_t> weakest(const FieldScene& s, const GroundMotionInput& g, double sigma,
                                       const rheology::VibrationLaw& law) {
  double w = 2.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < g.states.size(); ++i) {
    const auto groups = rheology::DimensionlessGroups::from(inputs_at(s, g.states[i], sigma));
    const double wi = law.weakening(rheology::VibrationState::from(groups)).value;
    if (wi < w) {
      w = wi;
      k = i;
    }
  }
  return {w, k};
}

// A copy of the law with one calibrated parameter drawn from its 95 % interval: normal with sigma = width /
// 3.92, in log space for a positive parameter (its interval is then asymmetric, as fitted), independent of
// the others (the law file keeps no covariances: docs/scenarios.md says what this leaves out).
struct Draw {
  std::string name;
  double value = 0.0, lo = 0.0, hi = 0.0;
  bool log = false;
};

std::vector<Draw> drawable_parameters(const rheology::VibrationLawParameters& P) {
  std::vector<Draw> out;
  if (!P.calibration) return out;
  for (const auto& u : P.calibration->parameters) {
    if (!u.identifiable || !u.value || !u.ci95) continue;
    if (!(u.ci95->hi > u.ci95->lo)) continue;
    Draw d{u.name, *u.value, u.ci95->lo, u.ci95->hi, u.ci95->lo > 0.0 && *u.value > 0.0};
    out.push_back(d);
  }
  return out;
}

// The scene's law.mu_s0 in place of the law's: the weakening ratios mu_s/mu_s0 are kept, and a JFP rate part keeps
// mu_2 - mu_s0. Applied to the nominal law and, after each draw, to every drawn law (a field sand's mu_s0 is the
// scene's, not the DEM's: its calibrated interval is not drawn).
void replace_mu_s0(rheology::VibrationLawParameters& P, double mu_s0) {
  if (P.rate.form == "jfp") P.rate.mu_2 += mu_s0 - P.mu_s0;
  P.mu_s0 = mu_s0;
}

// The law: the scene's law file (or the default), with the scene's mu_s0 in its place when it gives one.
// Returns the law as its file gives it (the uncertainty draws start from it); r.law is the law the scene uses.
rheology::VibrationLawParameters load_scene_law(const FieldScene& scene, FieldResult& r) {
  r.law = rheology::load_law(scene.law_file);
  const rheology::VibrationLawParameters calibrated = r.law;  // as its file gives it: the draws start from it
  r.law_origin = rheology::law_origin(scene.law_file);
  if (!rheology::names_builtin_law(scene.law_file) && !scene.law_file.empty())
    r.law_origin += " (\"" + r.law.label + "\")";
  if (scene.law_mu_s0) {
    r.active.push_back("law: mu_s0 = " + rheology::format_short(*scene.law_mu_s0) + " from the scene (law.mu_s0) instead of " +
                       rheology::format_short(r.law.mu_s0) + "; the law's weakening ratios mu_s/mu_s0 are kept");
    replace_mu_s0(r.law, *scene.law_mu_s0);
  }
  return calibrated;
}

// The column: groups and verdicts at every depth, in every shaking state.
void evaluate_column(const FieldScene& scene, const rheology::VibrationLaw& law, FieldResult& r) {
  const auto z = column_depths(scene);
  for (double zi : z) {
    ColumnRow row;
    row.z = zi;
    row.sigma_eff = effective_stress(scene, zi);
    if (!(row.sigma_eff > 0.0)) {
      r.warnings.push_back("depth " + rheology::format_short(zi) + " m: no effective stress (sigma' <= 0); skipped");
      continue;
    }
    for (std::size_t k = 0; k < r.motion.states.size(); ++k) {
      const auto pt = rheology::evaluate_scenario(inputs_at(scene, r.motion.states[k], row.sigma_eff), law);
      row.dijksman = row.dijksman || pt.verdicts.dijksman;
      row.melosh = row.melosh || pt.verdicts.melosh;
      row.vibrheo = row.vibrheo || pt.verdicts.vibrheo;
      // The controlling state: the lowest mu_s/mu_s0; where none weakens (all 1), the largest Gamma, the
      // state closest to weakening, so that the column's groups show the strongest shaking.
      if (k == 0 || pt.weakening.value < row.point.weakening.value ||
          (pt.weakening.value == row.point.weakening.value && pt.groups.Gamma > row.point.groups.Gamma)) {
        row.point = pt;
        row.controlling_state = k;
      }
    }
    r.column.push_back(std::move(row));
  }
}

// The validity envelope: the law says which groups of each depth lie outside it (ScenarioPoint's notes);
// the report gives, per group, how many depths and the column's span.
void note_envelope(FieldResult& r) {
  std::map<std::string, std::size_t> outside;
  for (const auto& row : r.column)
    for (const auto& note : row.point.envelope_notes) ++outside[note.substr(0, note.find(" = "))];
  using G = rheology::DimensionlessGroups;
  const std::map<std::string, std::pair<double (*)(const G&), const rheology::Range*>> groups{
      {"Gamma", {[](const G& g) { return g.Gamma; }, &r.law.envelope.Gamma}},
      {"f_tilde", {[](const G& g) { return g.f_tilde; }, &r.law.envelope.f_tilde}},
      {"A_tilde", {[](const G& g) { return g.A_tilde; }, &r.law.envelope.A_tilde}},
      {"p_tilde", {[](const G& g) { return g.p_tilde; }, &r.law.envelope.p_tilde}},
      {"A_tilde^2/p_tilde", {[](const G& g) { return g.A2_over_p; }, &r.law.envelope.A2_over_p}},
      {"e_n", {[](const G& g) { return g.e_n; }, &r.law.envelope.e_n}}};
  for (const auto& [name, count] : outside) {
    std::string span;
    if (const auto it = groups.find(name); it != groups.end()) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& row : r.column) {
        const double v = it->second.first(row.point.groups);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      span = ": the column spans " + rheology::format_short(lo) + " - " + rheology::format_short(hi) +
             ", the law's envelope is [" + rheology::format_short(it->second.second->lo) + ", " +
             rheology::format_short(it->second.second->hi) + "]";
    }
    r.envelope_notes.push_back(name + span + "; outside at " + std::to_string(count) + " of " +
                               std::to_string(r.column.size()) + " depths");
  }
}

// The weakened depth ranges of the three frameworks, and the column's line in "what was active".
void summarise_column(const FieldScene& scene, FieldResult& r) {
  std::vector<double> zs;
  for (const auto& row : r.column) zs.push_back(row.z);
  r.dijksman = intervals_of(zs, [&](std::size_t i) { return r.column[i].dijksman; });
  r.melosh = intervals_of(zs, [&](std::size_t i) { return r.column[i].melosh; });
  r.vibrheo = intervals_of(zs, [&](std::size_t i) { return r.column[i].vibrheo; });
  r.active.push_back("column: " + std::to_string(r.column.size()) + " depths, log-spaced " +
                     rheology::format_short(scene.depth_min) + " - " + rheology::format_short(scene.depth_max) +
                     " m; sigma' from a packing of porosity " + rheology::format_short(scene.porosity) + ", pore pressure " +
                     scene.pore_pressure +
                     (scene.pore_pressure == "hydrostatic" ? " below " + rheology::format_short(scene.water_table) + " m"
                      : scene.pore_pressure == "ratio"     ? " (r_u = " + rheology::format_short(scene.pore_pressure_ratio) + ")"
                                                           : std::string()));
}

// The law's uncertainty carried to the weakened depth range: the calibrated parameters drawn from their
// intervals (redrawn outside their allowed ranges), each draw's weakened depths. Returns the valid draws.
std::vector<rheology::VibrationLawParameters> draw_laws(const FieldScene& scene,
                                                        const rheology::VibrationLawParameters& calibrated,
                                                        FieldResult& r) {
  auto draws = drawable_parameters(calibrated);
  if (scene.law_mu_s0)
    std::erase_if(draws, [](const Draw& d) { return d.name == "mu_s0"; });
  std::vector<rheology::VibrationLawParameters> drawn_laws;  // the valid draws, for the FEM's interval
  if (draws.empty() || scene.samples == 0) {
    r.uncertainty.note = r.law.calibration ? "the law's calibration record gives no interval to draw from"
                                           : "the law has no calibration record (no parameter intervals): the ranges "
                                             "below are the nominal law's only";
    for (auto& row : r.column) row.weakened_probability = row.vibrheo ? 1.0 : 0.0;
  } else {
    std::mt19937_64 rng(scene.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<double> tops, bottoms;
    std::vector<unsigned int> count(r.column.size(), 0);
    unsigned int weakened = 0, valid = 0, rejected = 0;
    std::string first_rejection;
    for (const auto& d : draws) r.uncertainty.parameters.push_back(d.name);
    // Draws outside the parameters' allowed ranges are redrawn, up to 20 attempts per sample: the ranges below
    // are then those of the distribution truncated to valid laws, from the full number of samples.
    const unsigned long max_attempts = 20ul * scene.samples;
    unsigned long attempts = 0;
    while (valid < scene.samples && attempts < max_attempts) {
      ++attempts;
      auto P = calibrated;
      for (const auto& d : draws) {
        const double x = normal(rng);
        const double v = d.log ? std::exp(std::log(d.value) + x * (std::log(d.hi) - std::log(d.lo)) / 3.92)
                               : d.value + x * (d.hi - d.lo) / 3.92;
        rheology::set_law_parameter(P, d.name, v);
      }
      if (scene.law_mu_s0) replace_mu_s0(P, *scene.law_mu_s0);
      std::optional<rheology::VibrationLaw> drawn;
      try {
        drawn.emplace(P);
      } catch (const InputError& e) {
        // A draw outside the parameters' allowed ranges (a beta <= 0 from an interval that reaches below
        // zero, say): redrawn.
        if (rejected++ == 0) first_rejection = e.what();
        continue;
      }
      ++valid;
      drawn_laws.push_back(P);
      std::optional<double> top, bottom;
      for (std::size_t i = 0; i < r.column.size(); ++i) {
        const auto [w, k] = weakest(scene, r.motion, r.column[i].sigma_eff, *drawn);
        (void)k;
        if (drawn->is_weakened(w)) {
          ++count[i];
          if (!top) top = r.column[i].z;
          bottom = r.column[i].z;
        }
      }
      if (top) {
        ++weakened;
        tops.push_back(*top);
        bottoms.push_back(*bottom);
      }
    }
    r.uncertainty.samples = valid;
    for (std::size_t i = 0; i < r.column.size(); ++i)
      r.column[i].weakened_probability = valid ? static_cast<double>(count[i]) / valid : 0.0;
    r.uncertainty.weakened_fraction = valid ? static_cast<double>(weakened) / valid : 0.0;
    const auto q = rheology::quantile;
    if (!tops.empty()) {
      r.uncertainty.top_lo = q(tops, 0.025);
      r.uncertainty.top_hi = q(tops, 0.975);
      r.uncertainty.bottom_lo = q(bottoms, 0.025);
      r.uncertainty.bottom_hi = q(bottoms, 0.975);
    }
    r.uncertainty.note = std::to_string(valid) + " draws of " + std::to_string(draws.size()) +
                         " calibrated parameters, each from its 95 % interval, independently";
    if (rejected > 0) {
      r.uncertainty.note += ", truncated to valid laws: " + std::to_string(rejected) + " of " +
                            std::to_string(attempts) + " draws lay outside the parameters' allowed ranges and were "
                            "drawn again (the first: " + first_rejection + ")";
      if (valid < scene.samples)
        r.warnings.push_back("uncertainty: only " + std::to_string(valid) + " of " + std::to_string(scene.samples) +
                             " law draws were valid after " + std::to_string(attempts) + " attempts (" +
                             first_rejection + "): the law's intervals reach far outside the parameters' ranges, and "
                             "the ranges given rest on fewer samples");
    }
  }

  return drawn_laws;
}

// The 1D FEM scene: a pre-stressed gouge layer (shallow fault) or an infinite slope with its Newmark and
// Jibson comparison (r.slope).
fem::Layer1DScene fem_layer_scene(const FieldScene& scene, FieldResult& r) {
  fem::Layer1DScene L;
  L.material.d = scene.d;
  L.material.rho_s = scene.rho_s;
  L.material.phi = 1.0 - scene.porosity;
  L.material.E = scene.E;
  L.material.e_n = scene.e_n;
  L.degree = scene.fem_degree;
  L.cells = scene.fem_cells;
  L.grading = scene.fem_grading;
  L.steady = false;
  L.regularisation.lambda = scene.fem_lambda;
  L.output_every = scene.fem_output_every;
  L.gravity = scene.g;
  const double t_motion_end = r.motion.acceleration.t.back();
  L.t_end = t_motion_end + scene.fem_after;
  fill_ground_motion(r.motion.series, L.shaking);
  double sigma_layer = 0.0;
  if (scene.kind == FieldKind::shallow_fault) {
    // A gouge layer at depth z_g under sigma' (the overburden's effective stress on the fault, taken as its
    // normal stress), loaded by a shear stress prestress x mu_s0 sigma' (near failure), shaken from below.
    sigma_layer = effective_stress(scene, scene.gouge_depth);
    L.thickness = scene.gouge_thickness;
    L.angle = 0.0;
    L.sigma_top = sigma_layer;
    L.drive = fem::LayerDrive::top_stress;
    L.top_value = scene.prestress * r.law.mu_s0 * sigma_layer;
    r.fem.setup = "a " + rheology::format_short(scene.gouge_thickness) + " m gouge layer at " +
                  rheology::format_short(scene.gouge_depth) + " m depth, sigma' = " + rheology::format_short(sigma_layer) +
                  " Pa, pre-stressed at tau = " + rheology::format_short(scene.prestress) + " mu_s0 sigma' = " +
                  rheology::format_short(L.top_value) + " Pa, shaken by the motion until t = " +
                  rheology::format_short(t_motion_end) + " s, followed " + rheology::format_short(scene.fem_after) + " s after";
  } else {
    // An infinite dry slope: the sliding layer, `slope_depth` deep measured vertically (h = z cos theta normal
    // to the slope), under gravity and the record as the base's slope-parallel inertial forcing.
    const double theta = scene.slope_angle_deg * M_PI / 180.0;
    L.thickness = scene.slope_depth * std::cos(theta);
    L.angle = theta;
    L.sigma_top = 0.0;
    L.drive = fem::LayerDrive::gravity;
    L.base_acceleration_t = r.motion.acceleration.t;
    L.base_acceleration = r.motion.acceleration.a;
    sigma_layer = L.pressure(0.0);
    SlopeComparison c;
    InfiniteSlope slope;
    slope.angle = theta;
    slope.depth = scene.slope_depth;
    slope.density = (1.0 - scene.porosity) * scene.rho_s;
    slope.friction_coefficient = r.law.mu_s0;
    c.factor_of_safety = factor_of_safety(slope, scene.g);
    if (!(c.factor_of_safety > 1.0))
      throw InputError("slope.angle_deg", "the slope fails without shaking: FS = mu_s0 / tan(theta) = " +
                                              rheology::format_short(c.factor_of_safety) +
                                              " <= 1 (mu_s0 = " + rheology::format_short(r.law.mu_s0) +
                                              "); allowed: theta < atan(mu_s0) = " +
                                              rheology::format_short(std::atan(r.law.mu_s0) * 180.0 / M_PI) + " deg");
    c.critical_acceleration = critical_acceleration(c.factor_of_safety, theta, scene.g);
    c.a_max = r.motion.pga;
    // Both polarities of the record (which way is downslope is rarely known): the larger is the estimate.
    c.newmark = newmark_displacement(r.motion.acceleration, c.critical_acceleration, Polarity::as_recorded, "motion.record");
    c.newmark_reversed = newmark_displacement(r.motion.acceleration, c.critical_acceleration, Polarity::reversed, "motion.record");
    if (c.critical_acceleration < c.a_max) c.jibson = jibson2007_displacement(c.critical_acceleration, c.a_max, 2.0);
    r.slope = c;
    r.fem.setup = "an infinite dry slope at " + rheology::format_short(scene.slope_angle_deg) + " deg, sliding layer " +
                  rheology::format_short(scene.slope_depth) + " m deep (FS = " + rheology::format_short(c.factor_of_safety) +
                  ", a_c = " + rheology::format_short(c.critical_acceleration) + " m/s^2), the record as its base's "
                  "slope-parallel acceleration";
  }
  return L;
}

// The regularisation's creep floor: the same layer under its static load alone (no shaking, no base
// acceleration), solved steady; a regularised yield law creeps there at a rate set by lambda, and that rate
// over the run is the slip a locked layer shows. Slip of that size is no slip.
void find_creep_floor(const fem::Layer1DScene& L, const rheology::VibrationLaw& law, FieldResult& r) {

  auto still = L;
  still.steady = true;
  still.shaking = fem::GroundMotion{};
  still.base_acceleration_t.clear();
  still.base_acceleration.clear();
  still.resolution_check = false;
  fem::Layer1D rest(still, law);
  const auto res = rest.run();
  if (res.converged && !res.history.empty())
    r.fem.creep_floor = std::abs(res.history.back().slip_rate) * L.t_end;
  else
    r.warnings.push_back("the creep floor (the layer at rest, steady) was not found: " + in_field_keys(res.diagnosis));
}

// The nominal law's FEM run: histories, the weakened fraction, and a slope's unbounded surface skin.
void run_nominal_fem(const fem::Layer1DScene& L, const rheology::VibrationLaw& law, double t_motion_end, FieldResult& r) {

  fem::Layer1D layer(L, law);
  const auto res = layer.run();
  r.fem.ran = true;
  r.fem.converged = res.converged;
  r.fem.diagnosis = in_field_keys(res.diagnosis);
  r.fem.active = res.active;
  r.fem.wall_s = res.wall_s;
  for (const auto& m : res.solver_messages) r.fem.solver_messages.push_back("nominal law: " + m);
  double slip_at_end = 0.0;
  for (const auto& h : res.history) {
    r.fem.t.push_back(h.t);
    r.fem.slip.push_back(h.slip);
    r.fem.slip_rate.push_back(h.slip_rate);
    r.fem.bulk_displacement.push_back(h.bulk_displacement);
    r.fem.bulk_velocity.push_back(h.bulk_velocity);
    r.fem.friction.push_back(h.effective_friction);
    if (h.t <= t_motion_end + 1e-12) slip_at_end = h.slip;
  }
  for (const auto& snap : res.snapshots) {
    double m = 1.0, weakened = 0.0, total = 0.0;
    for (std::size_t q = 0; q < snap.mu_s_ratio.size(); ++q) {
      m = std::min(m, snap.mu_s_ratio[q]);
      total += snap.weight[q];
      if (law.is_weakened(snap.mu_s_ratio[q])) weakened += snap.weight[q];
    }
    r.fem.mu_s_ratio_min.push_back(m);
    if (!snap.mu_s_ratio.empty()) r.fem.base_mu_s_ratio_min = std::min(r.fem.base_mu_s_ratio_min, snap.mu_s_ratio.front());
    if (total > 0.0) r.fem.weakened_fraction_max = std::max(r.fem.weakened_fraction_max, weakened / total);
  }
  r.fem.final_slip = res.history.empty() ? 0.0 : res.history.back().slip;
  r.fem.final_bulk_displacement = res.history.empty() ? 0.0 : res.history.back().bulk_displacement;
  // A shaken slope's surface skin, where p -> 0 and Gamma is large, can weaken so far that even the rate
  // part's largest friction cannot hold it on the slope: mu_s0 w + sup_I [mu_0(I) - mu_s0] < tan(theta).
  const double rate_sup = law.rate_part(1e12), tan_theta = std::tan(L.angle);
  if (L.angle > 0.0)
    for (const auto& snap : res.snapshots) {
      double skin = 0.0, w_min = 1.0;
      for (std::size_t q = 0; q < snap.mu_s_ratio.size(); ++q)
        if (r.law.mu_s0 * snap.mu_s_ratio[q] + rate_sup < tan_theta) {
          skin += snap.weight[q];
          w_min = std::min(w_min, snap.mu_s_ratio[q]);
        }
      if (skin > r.fem.unbounded_skin) {
        r.fem.unbounded_skin = skin;
        r.fem.unbounded_skin_w = w_min;
      }
    }
  if (r.fem.unbounded_skin > 0.0)
    r.warnings.push_back(
        "fem: the top " + rheology::format_short(r.fem.unbounded_skin) + " m of the layer, weakened by the shaking to "
        "mu_s/mu_s0 = " + rheology::format_short(r.fem.unbounded_skin_w) + ", has no friction left that can hold it on "
        "the slope (mu_s0 w + the rate part's limit " + rheology::format_short(rate_sup) + " < tan(theta) = " +
        rheology::format_short(tan_theta) + "): the law lets it accelerate without bound while shaken (beyond its "
        "calibrated I and Gamma), so the top's slip (" + rheology::format_short(r.fem.final_slip) +
        " m) is that skin's; the layer's bulk moves " + rheology::format_short(r.fem.final_bulk_displacement) + " m");
  r.fem.slip_during = slip_at_end;
  r.fem.slip_after = r.fem.final_slip - slip_at_end;
  if (!res.converged)
    r.warnings.push_back("the 1D FEM did not finish: " + r.fem.diagnosis);
}

// The law's uncertainty carried to the FEM: the draws ranked by the friction they give at the layer's base in
// its weakest shaking state, at the inertial number of the nominal run's fastest slip (mu_s0 w plus the rate
// part there: the static part alone ties every draw where the base is not weakened, as on a deep slip surface,
// and the rate part then decides the slip); the FEM runs again with the 2.5 % and 97.5 % draws, whose slips
// bound the nominal one's 95 % range.
void run_fem_draws(const FieldScene& scene, const fem::Layer1DScene& L,
                   const std::vector<rheology::VibrationLawParameters>& drawn_laws, FieldResult& r) {
  if (!drawn_laws.empty() && r.fem.converged) {
    const double p_base = L.pressure(0.0);
    // The peak rate of the slipping mass: the top for a gouge layer, the bulk for a slope (whose surface skin
    // may flow over it).
    double peak_rate = 0.0;
    for (double v : r.slope ? r.fem.bulk_velocity : r.fem.slip_rate) peak_rate = std::max(peak_rate, std::abs(v));
    const double I_peak =
        rheology::inertial_number(peak_rate / L.thickness, L.material.d, L.material.rho_s, p_base);
    std::vector<std::pair<double, std::size_t>> ranked;
    for (std::size_t i = 0; i < drawn_laws.size(); ++i) {
      const rheology::VibrationLaw dl(drawn_laws[i]);
      rheology::VibrationState state;  // unshaken without states
      if (!r.motion.states.empty()) {
        const std::size_t k = weakest(scene, r.motion, p_base, dl).second;
        state = rheology::VibrationState::from(
            rheology::DimensionlessGroups::from(inputs_at(scene, r.motion.states[k], p_base)));
      }
      ranked.emplace_back(dl.mu(I_peak, state).value, i);
    }
    std::sort(ranked.begin(), ranked.end());
    const auto pick = [&](double q) { return ranked[rheology::quantile_rank(ranked.size(), q)]; };
    std::vector<double> slips, bulks;
    for (const double q : {0.025, 0.975}) {
      const auto [friction, index] = pick(q);
      const rheology::VibrationLaw dl(drawn_laws[index]);
      fem::Layer1D layer(L, dl);
      const auto res = layer.run();
      for (const auto& m : res.solver_messages)
        r.fem.solver_messages.push_back(rheology::format_short(100.0 * q) + " % law draw: " + m);
      if (res.converged && !res.history.empty()) {
        slips.push_back(res.history.back().slip);
        bulks.push_back(res.history.back().bulk_displacement);
      } else {
        r.fem.draws_finished = false;
        r.warnings.push_back("the FEM with the " + rheology::format_short(100.0 * q) + " % law draw (basal friction " +
                             rheology::format_short(friction) + ") did not finish: " +
                             in_field_keys(res.diagnosis));
      }
    }
    if (slips.size() == 2) {
      r.fem.slip_95 = std::make_pair(std::min(slips[0], slips[1]), std::max(slips[0], slips[1]));
      r.fem.bulk_displacement_95 = std::make_pair(std::min(bulks[0], bulks[1]), std::max(bulks[0], bulks[1]));
      r.fem.slip_95_note = "the FEM with the 2.5 % and 97.5 % draws of " + std::to_string(drawn_laws.size()) +
                           ", ranked by their friction at the layer's base at the nominal run's peak I = " +
                           rheology::format_short(I_peak) + " (" +
                           rheology::format_short(pick(0.025).first) + " - " + rheology::format_short(pick(0.975).first) + ")";
    }
  }
}

// A slope's FEM against Newmark's block: why they differ.
void explain_slope_departure(FieldResult& r) {
  if (r.slope) {
    auto& c = *r.slope;
    // The layer's bulk is what Newmark's block stands for (fem::LayerHistoryRow::bulk_displacement); the
    // surface moves more where a near-surface skin shears over the layer.
    const double D_n = c.newmark.final_displacement, D_f = r.fem.final_bulk_displacement;
    std::string why;
    if (r.fem.base_mu_s_ratio_min < 0.999)
      why = "the shaking weakens the layer at its base (mu_s/mu_s0 down to " + rheology::format_short(r.fem.base_mu_s_ratio_min) +
            "): its critical acceleration drops while it is shaken, which Newmark's fixed a_c cannot see";
    else
      why = "the law sees no weakening where the layer slides (mu_s/mu_s0 = 1 at its base" +
            (r.fem.weakened_fraction_max > 0.0
                 ? "; only the top " + rheology::format_short(100.0 * r.fem.weakened_fraction_max) + " % of the layer, where p -> 0, is weakened"
                 : std::string()) +
            "), so the layer yields when Newmark's block does; what differs is the rate part of mu(I), which resists "
            "fast sliding (the block's friction is rate independent), and the regularisation's creep (" +
            rheology::format_short(r.fem.creep_floor) + " m over the run)";
    const double skin = r.fem.final_slip - D_f;
    if (skin > 0.05 * std::max(D_f, r.fem.creep_floor))
      why += "; the surface moves " + rheology::format_short(skin) + " m more than the bulk (" +
             rheology::format_short(r.fem.final_slip) + " m): the layer shears above its base" +
             (r.fem.weakened_fraction_max > 0.0 ? ", most where the shaking weakens the grains near the surface" : "");
    c.departure = "FEM (the layer's bulk) " + rheology::format_short(D_f) + " m against Newmark " +
                  rheology::format_short(D_n) + " m (" +
                  (D_n > 0.0 ? rheology::format_short(D_f / D_n) + "x" : std::string("Newmark does not slide")) + "): " + why;
  }
}

}  // namespace

// The field scenario as a sequence of named stages; the report's text is field_report.cpp's.
FieldResult run_field_scenario(const FieldScene& scene, const FieldProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  scene.validate();
  FieldResult r;
  r.scene = scene;
  const rheology::VibrationLawParameters calibrated = load_scene_law(scene, r);
  const rheology::VibrationLaw law(r.law);

  say("ground motion");
  r.motion = prepare_ground_motion(scene);
  for (const auto& note : r.motion.notes) r.warnings.push_back("motion: " + note);
  r.active.push_back("ground motion: " + r.motion.description + "; " + std::to_string(r.motion.states.size()) +
                     " shaking state(s); a depth weakens when it weakens in at least one");

  say("depth column");
  evaluate_column(scene, law, r);
  note_envelope(r);
  summarise_column(scene, r);

  say("uncertainty");
  const auto drawn_laws = draw_laws(scene, calibrated, r);

  say("fem");
  const fem::Layer1DScene L = fem_layer_scene(scene, r);
  const double t_motion_end = r.motion.acceleration.t.back();
  find_creep_floor(L, law, r);
  run_nominal_fem(L, law, t_motion_end, r);
  run_fem_draws(scene, L, drawn_laws, r);
  explain_slope_departure(r);
  r.active.push_back("fem: 1D depth-resolved layer (laterally uniform), " + r.fem.setup);

  if (!scene.temperature_law.empty()) {
    say("temperature law");
    r.temperature = evaluate_temperature_verdict(scene, r, L, rheology::load_temperature_law(scene.temperature_law));
    r.active.push_back("temperature law: " + r.temperature->law_origin +
                       " beside the gated law (law.temperature): the column's temperature from its bulk term where the "
                       "column loses its support (lift-off number Lambda = (1 - n) Gamma z / d), the FEM layer again "
                       "with Theta as a second field");
  } else {
    r.active.push_back("temperature law: not asked for (law.temperature): the gated law alone");
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace vibrheo::scenario

#include "vibrheo/scenario/field_report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "vibrheo/fem/solver_messages.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::scenario {

namespace {

using json = nlohmann::ordered_json;
using rheology::format_short;

const char* kind_name(FieldKind k) { return k == FieldKind::shallow_fault ? "shallow_fault" : "seismic_slope"; }

json intervals_json(const DepthIntervals& v) {
  json a = json::array();
  for (const auto& [top, bottom] : v) a.push_back(json::array({top, bottom}));
  return a;
}

std::string csv_number(double v) { return fmt::format("{:.9g}", v); }

// The parameters a calibrated law's data did not determine, each with the value the law keeps ("gates.Gamma_on =
// 0.1"): the scenario's verdicts may rest on them (a gate held at the paper's value, for instance).
std::vector<std::string> undetermined_parameters(const rheology::VibrationLawParameters& law) {
  std::vector<std::string> out;
  if (!law.calibration) return out;
  for (const auto& u : law.calibration->parameters)
    if (!u.identifiable) out.push_back(u.name + " = " + format_short(rheology::law_parameter(law, u.name)));
  return out;
}

// The temperature law's section of the report: its column verdict beside the gated law's, where they differ, the
// lift-off numbers that set the column's temperature, and the FEM layer with each law.
std::string temperature_law_section(const FieldResult& r) {
  const auto& v = *r.temperature;
  std::ostringstream m;
  m << "\n## The temperature law's verdict\n\n"
    << "Law: " << v.law_origin << "; mu = mu_0(I, p_tilde) / [1 + (Theta / (K (I + I_c)))^n] with a heat equation "
    << "for Theta (docs/theory.md). The column is shaken as a whole: no wall vibrates against it, so its temperature at "
    << "rest is the law's bulk term Theta_v taken with the share s_v = Lambda^4 / (1 + Lambda^4) of its lift-off number "
    << "Lambda = (1 - n) Gamma z / d = a sigma_v / (g sigma'), the number at which the project's DEM cells lose their "
    << "support (docs/theory.md, \"The temperature law in a field column\").\n\n";
  double lo = INFINITY, hi = 0.0;
  for (const auto& row : v.column) {
    lo = std::min(lo, row.lift_off);
    hi = std::max(hi, row.lift_off);
  }
  m << "- Lift-off number down the column: "
    << (fmt::format("{:.3g}", lo) == fmt::format("{:.3g}", hi)
            ? fmt::format("{:.3g} at every depth", lo)
            : fmt::format("{:.3g} - {:.3g}", lo, hi))
    << "\n";
  m << "- **Weakened (mu/mu_0 < " << format_short(v.weakened_below) << " at rest)**: " << depth_intervals_text(v.weakened)
    << "\n";
  m << "- The gated law: " << depth_intervals_text(r.vibrheo) << "\n";
  m << "- " << (v.disagreement.empty() ? std::string("The two laws agree at every depth.") : "They differ: " + v.disagreement + ".")
    << "\n\n";
  m << "The FEM layer with the temperature law (the same load and shaking; its bulk term's share " << fmt::format("{:.3g}", v.fem_bulk_share)
    << " at the lift-off number " << fmt::format("{:.3g}", v.fem_lift_off) << " of the layer's base): ";
  if (v.fem_converged)
    m << "final slip " << format_short(v.final_slip) << " m (the gated law: " << format_short(r.fem.final_slip)
      << " m), lowest tau/sigma at the base " << fmt::format("{:.4f}", v.friction_min) << ", largest Theta at the base "
      << fmt::format("{:.3g}", v.Theta_base_max) << ".\n";
  else
    m << "**the solve did not finish:** " << v.fem_diagnosis << "\n";
  return m.str();
}

}  // namespace

std::string weakened_range_text(const DepthUncertainty& u) {
  if (u.samples == 0) return "";
  const std::string percent = fmt::format("{:.0f} %", 100.0 * u.weakened_fraction);
  if (!u.top_lo) return "does not weaken (95 %): no draw weakens anywhere in the column";
  const std::string range = "from a top between " + format_short(*u.top_lo) + " and " + format_short(*u.top_hi) +
                            " m to a bottom between " + format_short(*u.bottom_lo) + " and " +
                            format_short(*u.bottom_hi) + " m depth";
  // The ends' ranges are over the draws that weaken; whether the column weakens at all is the fraction.
  if (u.weakened_fraction >= 0.975) return "weakens (95 %) " + range;
  if (u.weakened_fraction <= 0.025)
    return "does not weaken (95 %): " + percent + " of the draws weaken somewhere, " + range;
  return "may weaken: " + percent + " of the draws weaken, " + range + "; the others nowhere";
}

std::string field_summary_json(const FieldResult& r) {
  const auto& s = r.scene;
  json j;
  j["format"] = "vibrheo-scenario-summary-1";
  j["scene"] = s.path;
  j["name"] = s.name;
  j["kind"] = kind_name(s.kind);
  j["law"] = {{"origin", r.law_origin},
              {"label", r.law.label},
              {"mu_s0", r.law.mu_s0},
              {"calibrated", r.law.calibration.has_value()},
              {"undetermined", undetermined_parameters(r.law)},
              {"outside_envelope", r.envelope_notes}};
  j["motion"] = {{"description", r.motion.description}, {"pga", r.motion.pga}, {"baseline", r.motion.baseline},
                 {"end_velocity_raw", r.motion.end_velocity_raw}, {"end_velocity", r.motion.end_velocity},
                 {"peak_velocity", r.motion.peak_velocity}};
  json states = json::array();
  for (const auto& st : r.motion.states)
    states.push_back({{"label", st.label}, {"t_start", st.t_start}, {"t_end", st.t_end}, {"a_peak", st.a_peak},
                      {"A", st.A}, {"f", st.f}});
  j["motion"]["states"] = states;
  j["weakened_depths"] = {{"dijksman", intervals_json(r.dijksman)},
                          {"melosh", intervals_json(r.melosh)},
                          {"vibrheo", intervals_json(r.vibrheo)}};
  const auto& u = r.uncertainty;
  j["uncertainty"] = {{"samples", u.samples},
                      {"parameters", u.parameters},
                      {"weakened_fraction", u.weakened_fraction},
                      {"top_95", u.top_lo ? json::array({*u.top_lo, *u.top_hi}) : json(nullptr)},
                      {"bottom_95", u.bottom_lo ? json::array({*u.bottom_lo, *u.bottom_hi}) : json(nullptr)},
                      {"note", u.note}};
  json fem;
  fem["setup"] = r.fem.setup;
  fem["converged"] = r.fem.converged;
  fem["diagnosis"] = r.fem.diagnosis;
  fem["final_slip"] = r.fem.final_slip;
  fem["slip_during_motion"] = r.fem.slip_during;
  fem["slip_after_motion"] = r.fem.slip_after;
  fem["wall_s"] = r.fem.wall_s;
  fem["creep_floor"] = r.fem.creep_floor;
  fem["final_slip_95"] = r.fem.slip_95 ? json::array({r.fem.slip_95->first, r.fem.slip_95->second}) : json(nullptr);
  fem["final_bulk_displacement"] = r.fem.final_bulk_displacement;
  fem["unbounded_skin"] = r.fem.unbounded_skin;
  fem["final_bulk_displacement_95"] =
      r.fem.bulk_displacement_95 ? json::array({r.fem.bulk_displacement_95->first, r.fem.bulk_displacement_95->second})
                                 : json(nullptr);
  fem["base_mu_s_ratio_min"] = r.fem.base_mu_s_ratio_min;
  fem["weakened_fraction_max"] = r.fem.weakened_fraction_max;
  fem["active"] = r.fem.active;
  fem["solver_messages"] = r.fem.solver_messages;
  j["fem"] = fem;
  if (r.slope) {
    const auto& c = *r.slope;
    j["slope"] = {{"factor_of_safety", c.factor_of_safety},
                  {"critical_acceleration", c.critical_acceleration},
                  {"a_max", c.a_max},
                  {"newmark_displacement", c.newmark.final_displacement},
                  {"newmark_displacement_reversed", c.newmark_reversed.final_displacement},
                  {"newmark_sliding_time", c.newmark.sliding_time},
                  {"jibson_median", c.jibson ? json(c.jibson->median) : json(nullptr)},
                  {"jibson_2sigma", c.jibson ? json::array({c.jibson->lower, c.jibson->upper}) : json(nullptr)},
                  {"departure", c.departure}};
  }
  if (r.temperature) {
    const auto& v = *r.temperature;
    json column = json::array();
    for (const auto& row : v.column)
      column.push_back({{"z", row.z}, {"lift_off", row.lift_off}, {"bulk_share", row.bulk_share}, {"Theta", row.Theta},
                        {"mu_ratio", row.mu_ratio}, {"weakened", row.weakened}});
    j["temperature_law"] = {{"origin", v.law_origin},
                            {"label", v.law_label},
                            {"weakened_below", v.weakened_below},
                            {"weakened_depths", intervals_json(v.weakened)},
                            {"disagreement", v.disagreement},
                            {"column", column},
                            {"fem", {{"converged", v.fem_converged},
                                     {"diagnosis", v.fem_diagnosis},
                                     {"lift_off", v.fem_lift_off},
                                     {"bulk_share", v.fem_bulk_share},
                                     {"final_slip", v.final_slip},
                                     {"final_bulk_displacement", v.final_bulk_displacement},
                                     {"friction_min", v.friction_min},
                                     {"Theta_base_max", v.Theta_base_max},
                                     {"active", v.fem_active},
                                     {"solver_messages", v.solver_messages}}}};
  }
  j["active"] = r.active;
  j["warnings"] = r.warnings;
  j["wall_s"] = r.wall_s;
  return j.dump(2) + "\n";
}

std::vector<std::string> write_field_data(const FieldResult& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> out;
  auto put = [&](const std::string& name, const auto& text) {  // a string, or a stream checked for failure
    const auto p = (std::filesystem::path(dir) / name).string();
    rheology::write_file_atomically(p, text);
    out.push_back(p);
  };
  put("summary.json", field_summary_json(r));
  {
    std::ostringstream c;
    c << "z_m,sigma_eff_Pa,Gamma,A2_over_p,f_tilde,p_tilde,A_tilde,melosh_ratio,mu_s_ratio,dijksman,melosh,vibrheo,"
         "weakened_probability,controlling_state\n";
    for (const auto& row : r.column) {
      const auto& g = row.point.groups;
      c << csv_number(row.z) << ',' << csv_number(row.sigma_eff) << ',' << csv_number(g.Gamma) << ','
        << csv_number(g.A2_over_p) << ',' << csv_number(g.f_tilde) << ',' << csv_number(g.p_tilde) << ','
        << csv_number(g.A_tilde) << ',' << csv_number(g.melosh_ratio) << ',' << csv_number(row.point.weakening.value)
        << ',' << int(row.dijksman) << ',' << int(row.melosh) << ',' << int(row.vibrheo) << ','
        << csv_number(row.weakened_probability) << ',' << row.controlling_state << '\n';
    }
    put("column.csv", c);
  }
  {
    std::ostringstream c;
    c << "t_s,slip_m,slip_rate_m_s,friction,mu_s_ratio_min,bulk_displacement_m\n";
    for (std::size_t i = 0; i < r.fem.t.size(); ++i)
      c << csv_number(r.fem.t[i]) << ',' << csv_number(r.fem.slip[i]) << ',' << csv_number(r.fem.slip_rate[i]) << ','
        << csv_number(r.fem.friction[i]) << ','
        << csv_number(i < r.fem.mu_s_ratio_min.size() ? r.fem.mu_s_ratio_min[i] : 1.0) << ','
        << csv_number(i < r.fem.bulk_displacement.size() ? r.fem.bulk_displacement[i] : 0.0) << '\n';
    put("fem.csv", c);
  }
  {
    std::ostringstream c;
    c << "t_s,a_m_s2\n";
    const auto& a = r.motion.acceleration;
    for (std::size_t i = 0; i < a.size(); ++i) c << csv_number(a.t[i]) << ',' << csv_number(a.a[i]) << '\n';
    put("motion.csv", c);
  }
  {
    // The law's mu_s/mu_s0 over the paper's phase plane (Gamma, A_tilde^2/p_tilde) at the column's median
    // p_tilde, the scene's e_n and f_tilde = 0.1 (below the frequency cut-off), for the phase diagram plot.
    std::vector<double> pt;
    for (const auto& row : r.column) pt.push_back(row.point.groups.p_tilde);
    std::sort(pt.begin(), pt.end());
    const double p_tilde = pt.empty() ? r.law.p_tilde_ref : pt[pt.size() / 2];
    const rheology::VibrationLaw law(r.law);
    std::ostringstream c;
    c << "# p_tilde = " << csv_number(p_tilde) << ", e_n = " << csv_number(r.scene.e_n) << ", f_tilde = 0.1\n";
    c << "Gamma,A2_over_p,mu_s_ratio,melosh_ratio\n";
    // The plane spans the paper's (Gamma 1e-2 - 1e3, A2/p 1e-3 - 1e4) and the column's points, a decade padded.
    double g_lo = 1e-2, g_hi = 1e3, h_lo = 1e-3, h_hi = 1e4;
    for (const auto& row : r.column) {
      const auto& g = row.point.groups;
      if (g.Gamma > 0.0) g_lo = std::min(g_lo, g.Gamma / 10.0), g_hi = std::max(g_hi, g.Gamma * 10.0);
      if (g.A2_over_p > 0.0) h_lo = std::min(h_lo, g.A2_over_p / 10.0), h_hi = std::max(h_hi, g.A2_over_p * 10.0);
    }
    const double lg0 = std::floor(std::log10(g_lo)), lg1 = std::ceil(std::log10(g_hi));
    const double lh0 = std::floor(std::log10(h_lo)), lh1 = std::ceil(std::log10(h_hi));
    const int n = 80;
    for (int i = 0; i <= n; ++i)
      for (int k = 0; k <= n; ++k) {
        const double Gamma = std::pow(10.0, lg0 + (lg1 - lg0) * i / n), h = std::pow(10.0, lh0 + (lh1 - lh0) * k / n);
        const rheology::VibrationState st{Gamma, 0.1, rheology::A_tilde_from_A2_over_p(h, p_tilde), p_tilde, r.scene.e_n};
        c << csv_number(Gamma) << ',' << csv_number(h) << ',' << csv_number(law.weakening(st).value) << ','
          << csv_number(rheology::melosh_ratio(st.A_tilde, Gamma, p_tilde)) << '\n';
      }
    put("phase.csv", c);
  }
  if (r.slope) {
    auto newmark_csv = [&](const NewmarkResult& n) {
      std::ostringstream c;
      c << "t_s,velocity_m_s,displacement_m\n";
      for (std::size_t i = 0; i < n.t.size(); ++i)
        c << csv_number(n.t[i]) << ',' << csv_number(n.velocity[i]) << ',' << csv_number(n.displacement[i]) << '\n';
      return c.str();
    };
    put("newmark.csv", newmark_csv(r.slope->newmark));
    put("newmark-reversed.csv", newmark_csv(r.slope->newmark_reversed));
  }
  return out;
}

std::string field_report_markdown(const FieldResult& r, const std::vector<std::string>& figures,
                                  const std::string& plot_note) {
  const auto& s = r.scene;
  std::ostringstream m;
  m << "# vibrheo scenario report: " << (s.name.empty() ? kind_name(s.kind) : s.name) << "\n\n";
  m << "Scene " << (s.path.front() == '(' ? s.path : "`" + s.path + "`") << " (" << kind_name(s.kind) << "), run in " << fmt::format("{:.1f}", r.wall_s) << " s.\n\n";

  m << "## Inputs\n\n| quantity | value |\n|---|---|\n";
  m << "| grain diameter d | " << format_short(s.d) << " m |\n| grain modulus E | " << format_short(s.E) << " Pa |\n";
  m << "| grain density rho_s | " << format_short(s.rho_s) << " kg/m^3 |\n| porosity | " << format_short(s.porosity) << " |\n";
  m << "| restitution e_n | " << format_short(s.e_n) << " |\n";
  m << "| pore pressure | " << s.pore_pressure
    << (s.pore_pressure == "hydrostatic" ? " below " + format_short(s.water_table) + " m"
        : s.pore_pressure == "ratio"     ? " r_u = " + format_short(s.pore_pressure_ratio)
                                         : std::string())
    << " |\n";
  m << "| column | " << format_short(s.depth_min) << " - " << format_short(s.depth_max) << " m, " << s.depth_points
    << " depths (log-spaced) |\n";
  m << "| ground motion | " << r.motion.description << " |\n";
  if (s.kind == FieldKind::shallow_fault)
    m << "| gouge | " << format_short(s.gouge_thickness) << " m at " << format_short(s.gouge_depth) << " m, prestress "
      << format_short(s.prestress) << " mu_s0 sigma' |\n";
  else
    m << "| slope | " << format_short(s.slope_angle_deg) << " deg, sliding layer " << format_short(s.slope_depth) << " m deep |\n";
  m << "\nShaking states (A and f the law sees):\n\n| state | t [s] | a_peak [m/s^2] | A [m] | f [Hz] |\n|---|---|---|---|---|\n";
  for (const auto& st : r.motion.states)
    m << "| " << st.label << " | " << format_short(st.t_start) << " - " << format_short(st.t_end) << " | "
      << format_short(st.a_peak) << " | " << format_short(st.A) << " | " << format_short(st.f) << " |\n";

  m << "\n## Dimensionless groups down the column\n\nAt the controlling state of each depth (the one with the lowest "
       "mu_s/mu_s0, or the largest Gamma where none weakens); about ten depths shown, all in `column.csv`.\n\n"
       "| z [m] | sigma' [Pa] | Gamma | A_tilde^2/p_tilde | f_tilde | Melosh ratio | mu_s/mu_s0 | Dijksman | Melosh | vibrheo |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  const std::size_t stride = std::max<std::size_t>(1, r.column.size() / 10);
  for (std::size_t i = 0; i < r.column.size(); ++i) {
    if (i % stride != 0 && i + 1 != r.column.size()) continue;
    const auto& row = r.column[i];
    const auto& g = row.point.groups;
    auto yn = [](bool b) { return b ? "weakens" : "-"; };
    m << "| " << format_short(row.z) << " | " << format_short(row.sigma_eff) << " | " << fmt::format("{:.3g}", g.Gamma)
      << " | " << fmt::format("{:.3g}", g.A2_over_p) << " | " << fmt::format("{:.3g}", g.f_tilde) << " | "
      << fmt::format("{:.3g}", g.melosh_ratio) << " | " << fmt::format("{:.3f}", row.point.weakening.value) << " | "
      << yn(row.dijksman) << " | " << yn(row.melosh) << " | " << yn(row.vibrheo) << " |\n";
  }

  m << "\n## Verdicts\n\nWhere each framework predicts weakening (grid resolution):\n\n";
  m << "- **Dijksman et al. (2011)**, Gamma > 1: " << depth_intervals_text(r.dijksman) << "\n";
  m << "- **Melosh (1979)**, (A_tilde Gamma / p_tilde)^(1/2) > 1: " << depth_intervals_text(r.melosh) << "\n";
  m << "- **vibrheo** (the calibrated law, mu_s/mu_s0 < " << format_short(r.law.weakened_below)
    << "): " << depth_intervals_text(r.vibrheo) << "\n";

  m << "\n## Uncertainty\n\n" << r.uncertainty.note << ".\n";
  const auto& u = r.uncertainty;
  if (u.samples > 0) {
    m << "\nParameters drawn: " << (u.parameters.empty() ? std::string("none") : fmt::format("{}", fmt::join(u.parameters, ", ")))
      << ". Fraction of draws that weaken somewhere: " << fmt::format("{:.2f}", u.weakened_fraction) << ".\n";
    auto text = weakened_range_text(u);
    text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
    m << "\n**" << text << ".**\n";
  }

  m << "\n## Law and validity envelope\n\nLaw: " << r.law_origin << ", mu_s0 = " << format_short(r.law.mu_s0) << ". ";
  if (const auto undetermined = undetermined_parameters(r.law); !undetermined.empty()) {
    m << "Its calibration did not determine ";
    for (std::size_t i = 0; i < undetermined.size(); ++i) m << (i ? ", " : "") << undetermined[i];
    m << " (the values it keeps: the fit's starting point, the paper's for the gates); verdicts that rest on them "
         "are the paper's, not the calibration's. ";
  }
  if (r.envelope_notes.empty())
    m << "Every depth lies inside the law's calibrated envelope.\n";
  else {
    m << "**Parts of the column lie outside the law's calibrated envelope** (the law is extrapolated there):\n\n";
    for (const auto& n : r.envelope_notes) m << "- " << n << "\n";
  }

  m << "\n## FEM response\n\n" << r.fem.setup << ".\n\n";
  if (r.fem.converged)
    m << "Slip during the motion " << format_short(r.fem.slip_during) << " m, after it " << format_short(r.fem.slip_after)
      << " m, in all " << format_short(r.fem.final_slip) << " m (" << fmt::format("{:.1f}", r.fem.wall_s) << " s of solve)"
      << (r.slope ? " at the surface; the layer's bulk (the median of u over its mass, which a plug on a basal band "
                    "carries and a surface skin does not move) " + format_short(r.fem.final_bulk_displacement) + " m"
                  : std::string())
      << ".\n";
  else
    m << "**The FEM solve did not finish:** " << r.fem.diagnosis << "\n";
  if (r.fem.slip_95)
    m << "\n**Final slip between " << format_short(r.fem.slip_95->first) << " and " << format_short(r.fem.slip_95->second)
      << " m (95 %)**: " << r.fem.slip_95_note << ".\n";
  else
    m << "\nNo interval on the slip: the law has no calibrated parameter intervals to draw from.\n";
  m << "\nThe regularisation's creep floor at this static load is about " << format_short(r.fem.creep_floor)
    << " m over the run (the top velocity of the same layer under its static load alone, solved steady, times the "
       "run's duration): slip of that size is no slip.";
  m << " Lowest mu_s/mu_s0 at the layer's base: " << fmt::format("{:.3f}", r.fem.base_mu_s_ratio_min)
    << "; largest weakened fraction of the layer: " << fmt::format("{:.3f}", r.fem.weakened_fraction_max) << ".\n";
  if (!r.fem.solver_messages.empty()) {
    // IDA's warnings (e.g. idaLsPerf: many Newton failures in a row while the layer starts to slide) say the
    // time integrator struggled there; errors come with a solve that stopped.
    std::size_t errors = 0;
    for (const auto& line : r.fem.solver_messages) errors += line.find(" ERROR ") != std::string::npos ? 1 : 0;
    const std::size_t warnings = r.fem.solver_messages.size() - errors;
    const bool all_finished = r.fem.converged && r.fem.draws_finished;
    m << "\nSUNDIALS IDA reported " << warnings << (warnings == 1 ? " warning" : " warnings") << " and " << errors
      << (errors == 1 ? " error" : " errors")
      << (all_finished ? " (every FEM solve reached all its output times: its step-size control recovered)"
                       : " (not every FEM solve finished: see above)")
      << "; each is in summary.json:\n\n";
    for (const auto& line : fem::condense_solver_messages(r.fem.solver_messages)) m << "- " << line << "\n";
  }
  if (r.slope) {
    const auto& c = *r.slope;
    m << "\n## Newmark and Jibson\n\n| estimate | displacement |\n|---|---|\n";
    m << "| Newmark rigid block (a_c = (FS - 1) g sin theta = " << format_short(c.critical_acceleration)
      << " m/s^2, FS = " << format_short(c.factor_of_safety) << "), the record as given | "
      << format_short(c.newmark.final_displacement) << " m |\n";
    m << "| Newmark, the record reversed | " << format_short(c.newmark_reversed.final_displacement) << " m |\n";
    if (c.jibson)
      m << "| Jibson (2007), a_c/a_max = " << format_short(c.jibson->critical_ratio) << ", median and +-2 sigma | "
        << format_short(c.jibson->median) << " m (" << format_short(c.jibson->lower) << " - " << format_short(c.jibson->upper) << ") |\n";
    else
      m << "| Jibson (2007) | not applicable: a_c >= a_max, no sliding |\n";
    m << "| vibrheo 1D FEM layer, its bulk (the median of u over its mass: the block's analogue) | " << format_short(r.fem.final_bulk_displacement)
      << " m";
    if (r.fem.bulk_displacement_95)
      m << " (95 %: " << format_short(r.fem.bulk_displacement_95->first) << " - "
        << format_short(r.fem.bulk_displacement_95->second) << ")";
    m << " |\n| vibrheo 1D FEM layer, its surface (the slip above) | " << format_short(r.fem.final_slip) << " m |\n\n"
      << c.departure << ".\n";
  }

  if (r.temperature) m << temperature_law_section(r);

  m << "\n## What was active and why\n\n";
  for (const auto& a : r.active) m << "- " << a << "\n";
  for (const auto& a : r.fem.active) m << "- fem: " << a << "\n";
  if (!r.warnings.empty()) {
    m << "\n## Warnings\n\n";
    for (const auto& w : r.warnings) m << "- " << w << "\n";
  }
  m << "\n## Figures\n\n";
  if (figures.empty()) m << "No figures: " << (plot_note.empty() ? "not drawn" : plot_note) << ".\n";
  for (const auto& f : figures) m << "![" << f << "](" << f << ")\n\n";
  if (!figures.empty() && !plot_note.empty()) m << plot_note << "\n";
  m << "\nData: `summary.json`, `column.csv`, `fem.csv`, `motion.csv`, `phase.csv`"
    << (r.slope ? ", `newmark.csv`, `newmark-reversed.csv`" : "") << ".\n";
  return m.str();
}

std::string write_field_report(const FieldResult& r, const std::string& dir, const std::vector<std::string>& figures,
                               const std::string& plot_note) {
  std::filesystem::create_directories(dir);
  const auto p = (std::filesystem::path(dir) / "report.md").string();
  rheology::write_file_atomically(p, field_report_markdown(r, figures, plot_note));
  return p;
}

}  // namespace vibrheo::scenario

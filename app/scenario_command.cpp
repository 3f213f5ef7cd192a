// `vibrheo scenario`: evaluate a field scenario (SI inputs) with the law and the
// two classic criteria, at one state or down a column.

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "inputs.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/scenario.hpp"

namespace vibrheo::app {
namespace {

using json = nlohmann::ordered_json;
using rheology::InputError;

const char* yes_no(bool weakened) { return weakened ? "WEAKENED" : "not weakened"; }

// "FROM:TO:STEP" in metres.
rheology::DepthGrid parse_depth(const std::string& text, std::optional<double> rho_bulk) {
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : text.find(':', c1 + 1);
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos)
    throw InputError("depth", "'" + text + "' is not FROM:TO:STEP (metres, e.g. 0:50:1)");
  rheology::DepthGrid grid;
  grid.from = parse_number("depth", text.substr(0, c1));
  grid.to = parse_number("depth", text.substr(c1 + 1, c2 - c1 - 1));
  grid.step = parse_number("depth", text.substr(c2 + 1));
  if (!rho_bulk) throw InputError("rho-bulk", "required with --depth (bulk density in kg/m^3, > 0)");
  grid.rho_bulk = *rho_bulk;
  grid.validate();
  return grid;
}

json point_json(const rheology::ScenarioPoint& pt) {
  const auto& g = pt.groups;
  json j;
  j["Gamma"] = g.Gamma;
  j["A_tilde"] = g.A_tilde;
  j["p_tilde"] = g.p_tilde;
  j["f_tilde"] = g.f_tilde;
  j["A2_over_p"] = g.A2_over_p;
  j["melosh_ratio"] = g.melosh_ratio;
  j["e_n"] = g.e_n;
  j["I"] = g.I ? json(*g.I) : json(nullptr);
  j["mu_s_ratio"] = pt.weakening.value;
  j["mu_s"] = pt.mu_s;
  j["mu"] = pt.mu ? json(*pt.mu) : json(nullptr);
  j["weakened"] = {{"dijksman", pt.verdicts.dijksman}, {"melosh", pt.verdicts.melosh},
                   {"vibrheo", pt.verdicts.vibrheo}};
  j["d_mu_s_ratio"] = {{"Gamma", pt.weakening.d_Gamma},     {"f_tilde", pt.weakening.d_f_tilde},
                       {"A_tilde", pt.weakening.d_A_tilde}, {"p_tilde", pt.weakening.d_p_tilde},
                       {"e_n", pt.weakening.d_e_n}};
  j["outside_envelope"] = pt.envelope_notes;
  return j;
}

json intervals_json(const rheology::DepthIntervals& intervals) {
  json a = json::array();
  for (const auto& [top, bottom] : intervals) a.push_back(json::array({top, bottom}));
  return a;
}

class ScenarioCommand final : public Command {
public:
  explicit ScenarioCommand(CLI::App& app) {
    sub_ = app.add_subcommand("scenario",
                              "Evaluate a field scenario: dimensionless groups and the verdicts of Dijksman, "
                              "Melosh and the vibrheo law (defaults: the paper's 10 m-depth example)");
    const auto ex = rheology::paper_example_inputs();
    inputs_.add_number(*sub_, "A", "m", "Vibration displacement amplitude", ex.A);
    inputs_.add_number(*sub_, "f", "Hz", "Vibration frequency", ex.f);
    inputs_.add_number(*sub_, "d", "m", "Mean grain diameter", ex.d);
    inputs_.add_number(*sub_, "rho", "kg/m^3", "Grain density", ex.rho);
    inputs_.add_number(*sub_, "E", "Pa", "Grain elastic modulus", ex.E);
    inputs_.add_number(*sub_, "p", "Pa", "Confining pressure (at the top of the column with --depth)", ex.p);
    inputs_.add_number(*sub_, "en", "", "Normal restitution coefficient, in (0, 1]", ex.e_n);
    inputs_.add_number(*sub_, "gamma-dot", "1/s", "Shear rate (optional; adds the rate part of mu(I))");
    inputs_.add_number(*sub_, "I", "", "Inertial number (optional; instead of --gamma-dot)");
    inputs_.add_text(*sub_, "depth", "Evaluate down a column: FROM:TO:STEP in metres below the point at p");
    inputs_.add_number(*sub_, "rho-bulk", "kg/m^3", "Bulk density of the overburden, for --depth: p(z) = p + rho_bulk g z");
    inputs_.add_text(*sub_, "law", "Law file (JSON), or builtin:calibrated (the default) or builtin:paper-figures");
    sub_->add_option("--config", config_path_, "TOML file with any of the keys above (flags override it)");
    sub_->add_flag("--json", json_, "Print one JSON object instead of tables");
    sub_->add_flag("--csv", csv_, "With --depth: print the depth profile as CSV");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    inputs_.resolve(config_path_);
    rheology::PhysicalInputs in;
    in.A = *inputs_.number("A");
    in.f = *inputs_.number("f");
    in.d = *inputs_.number("d");
    in.rho = *inputs_.number("rho");
    in.E = *inputs_.number("E");
    in.p = *inputs_.number("p");
    in.e_n = *inputs_.number("en");
    in.gamma_dot = inputs_.number("gamma-dot");
    in.I = inputs_.number("I");
    in.validate();

    const auto law_path = inputs_.text("law");
    const rheology::VibrationLaw law(rheology::load_law(law_path.value_or("")));
    law_origin_ = rheology::law_origin(law_path.value_or(""));

    const auto depth = inputs_.text("depth");
    if (depth) {
      const auto grid = parse_depth(*depth, inputs_.number("rho-bulk"));
      const auto profile = rheology::evaluate_depth_profile(in, grid, law);
      print_profile(profile, law);
    } else {
      if (csv_) throw InputError("csv", "--csv needs --depth (a table of depths)");
      if (inputs_.number("rho-bulk")) throw InputError("rho-bulk", "only used with --depth");
      print_point(rheology::evaluate_scenario(in, law), law);
    }
    return 0;
  }

private:
  void print_point(const rheology::ScenarioPoint& pt, const rheology::VibrationLaw& law) const {
    if (json_) {
      json j = point_json(pt);
      j["law"] = {{"label", law.parameters().label}, {"file", law_origin_}};
      j["inputs"] = inputs_json();
      j["active"] = pt.active;
      fmt::print("{}\n", j.dump(2));
      return;
    }
    print_inputs(law);
    const auto& g = pt.groups;
    fmt::print("\nDimensionless groups\n");
    if (g.I) fmt::print("  {:<26} {:<12.4g} gamma_dot d sqrt(rho/p)\n", "I", *g.I);
    fmt::print("  {:<26} {:<12.4g} p/E\n", "p_tilde", g.p_tilde);
    fmt::print("  {:<26} {:<12.4g} A/d\n", "A_tilde", g.A_tilde);
    fmt::print("  {:<26} {:<12.4g} A (2 pi f)^2 rho d / p\n", "Gamma", g.Gamma);
    fmt::print("  {:<26} {:<12.4g} 2 pi f d sqrt(rho/E)\n", "f_tilde", g.f_tilde);
    fmt::print("  {:<26} {:<12.4g}\n", "A_tilde^2/p_tilde", g.A2_over_p);
    fmt::print("  {:<26} {:<12.4g} (A_tilde Gamma/p_tilde)^(1/2)\n", "Melosh ratio", g.melosh_ratio);
    fmt::print("  {:<26} {:<12.4g}\n", "e_n", g.e_n);
    fmt::print("\nVerdicts\n");
    fmt::print("  {:<34} {:<13} Gamma = {:.3g}\n", "Dijksman (Gamma > 1)", yes_no(pt.verdicts.dijksman), g.Gamma);
    fmt::print("  {:<34} {:<13} ratio = {:.3g}\n", "Melosh (ratio > 1)", yes_no(pt.verdicts.melosh),
               g.melosh_ratio);
    fmt::print("  {:<34} {:<13} mu_s/mu_s0 = {:.3f}\n",
               fmt::format("vibrheo law (mu_s/mu_s0 < {:g})", law.parameters().weakened_below),
               yes_no(pt.verdicts.vibrheo), pt.weakening.value);
    fmt::print("\nFriction\n  mu_s = {:.4f} (mu_s0 = {:g})", pt.mu_s, law.parameters().mu_s0);
    if (pt.mu) fmt::print(", mu(I) = {:.4f}", *pt.mu);
    fmt::print("\n");
    if (pt.vibration_active)
      fmt::print("  gates: onset G({}) = {:.3f}, frequency F(f_tilde) = {:.3f}, amplitude S = {:.3f} "
                 "(A_tilde^2/p_tilde at half weakening: {:.3g})\n",
                 law.parameters().form.onset == rheology::LawForm::Onset::V2 ? "V2 = Gamma A_tilde" : "Gamma",
                 law.onset_gate(g.Gamma, g.A_tilde), law.f_tilde_gate(g.f_tilde, g.e_n),
                 law.amplitude_sigmoid(g.A_tilde, g.p_tilde, g.e_n), law.A2_over_p_half(g.p_tilde, g.e_n));
    fmt::print("\nModel\n");
    for (const auto& a : pt.active) fmt::print("  {}\n", a);
    for (const auto& note : pt.envelope_notes)
      fmt::print(stderr, "warning: outside the law's validity envelope: {}\n", note);
  }

  void print_profile(const rheology::DepthProfile& profile, const rheology::VibrationLaw& law) const {
    if (json_) {
      json j;
      j["law"] = {{"label", law.parameters().label}, {"file", law_origin_}};
      j["inputs"] = inputs_json();
      json rows = json::array();
      for (const auto& r : profile.rows) {
        json row = point_json(r.point);
        row["z"] = r.z;
        row["p"] = r.point.inputs.p;
        rows.push_back(std::move(row));
      }
      j["rows"] = std::move(rows);
      j["weakened_depths"] = {{"dijksman", intervals_json(profile.dijksman)},
                              {"melosh", intervals_json(profile.melosh)},
                              {"vibrheo", intervals_json(profile.vibrheo)}};
      fmt::print("{}\n", j.dump(2));
      return;
    }
    if (csv_) {
      fmt::print("z_m,p_Pa,p_tilde,Gamma,A_tilde,f_tilde,A2_over_p,melosh_ratio,mu_s_ratio,dijksman,melosh,vibrheo\n");
      for (const auto& r : profile.rows) {
        const auto& g = r.point.groups;
        fmt::print("{:g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:d},{:d},{:d}\n", r.z,
                   r.point.inputs.p, g.p_tilde, g.Gamma, g.A_tilde, g.f_tilde, g.A2_over_p, g.melosh_ratio,
                   r.point.weakening.value, int(r.point.verdicts.dijksman), int(r.point.verdicts.melosh),
                   int(r.point.verdicts.vibrheo));
      }
      return;
    }
    print_inputs(law);
    fmt::print("\n{:>8} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9} {:>9}\n", "z [m]", "p [Pa]", "p_tilde",
               "Gamma", "A2/p", "Melosh", "mu_s/mu0", "Dijksman", "Melosh", "vibrheo");
    for (const auto& r : profile.rows) {
      const auto& g = r.point.groups;
      const auto& v = r.point.verdicts;
      fmt::print("{:>8g} {:>11.4g} {:>10.3g} {:>10.3g} {:>10.3g} {:>10.3g} {:>10.3f} {:>9} {:>9} {:>9}\n", r.z,
                 r.point.inputs.p, g.p_tilde, g.Gamma, g.A2_over_p, g.melosh_ratio, r.point.weakening.value,
                 v.dijksman ? "yes" : "no", v.melosh ? "yes" : "no", v.vibrheo ? "yes" : "no");
    }
    fmt::print("\nWeakened depths\n");
    fmt::print("  {:<10} {}\n", "Dijksman", rheology::depth_intervals_text(profile.dijksman));
    fmt::print("  {:<10} {}\n", "Melosh", rheology::depth_intervals_text(profile.melosh));
    fmt::print("  {:<10} {}\n", "vibrheo", rheology::depth_intervals_text(profile.vibrheo));
    if (!profile.rows.empty()) {
      fmt::print("\nModel\n");
      for (const auto& a : profile.rows.front().point.active) fmt::print("  {}\n", a);
    }
    std::size_t outside = 0;
    for (const auto& r : profile.rows) outside += r.point.envelope_notes.empty() ? 0 : 1;
    if (outside > 0)
      fmt::print(stderr, "warning: {} of {} depths lie outside the law's validity envelope (first: {})\n", outside,
                 profile.rows.size(), profile.rows.front().point.envelope_notes.empty()
                                          ? std::string("see --json")
                                          : profile.rows.front().point.envelope_notes.front());
  }

  void print_inputs(const rheology::VibrationLaw& law) const {
    fmt::print("vibrheo scenario: law \"{}\" ({})\n\nInputs\n", law.parameters().label, law_origin_);
    for (const auto& f : inputs_.fields()) {
      if (f.is_text || !f.value) continue;
      fmt::print("  {:<10} {:<12.6g} {:<7} {}\n", f.name, *f.value, f.unit, to_string(f.origin));
    }
  }

  json inputs_json() const {
    json j;
    for (const auto& f : inputs_.fields()) {
      if (f.is_text ? !f.text_value : !f.value) continue;
      j[f.name] = {{"value", f.is_text ? json(*f.text_value) : json(*f.value)}, {"unit", f.unit},
                   {"from", to_string(f.origin)}};
    }
    return j;
  }

  CLI::App* sub_ = nullptr;
  InputSet inputs_;
  std::string config_path_;
  std::string law_origin_;
  bool json_ = false, csv_ = false;
};

}  // namespace

std::unique_ptr<Command> make_scenario_command(CLI::App& app) { return std::make_unique<ScenarioCommand>(app); }

}  // namespace vibrheo::app

// `vibrheo predict shear-cell`: the FEM's prediction of a DEM shear cell, with the flags of `vibrheo dem run`
// (fem/shear_cell_prediction.hpp), so that a run and its prediction are one word apart.

#include <CLI/CLI.hpp>
#include <cmath>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <numbers>

#include "commands.hpp"
#include "inputs.hpp"
#include "predict_common.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "vibrheo/fem/shear_cell_prediction.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

namespace vibrheo::app {
namespace {

using rheology::InputError;

class PredictShearCellCommand final : public Command {
public:
  explicit PredictShearCellCommand(CLI::App& app) {
    auto* predict = app.add_subcommand("predict", "The FEM's prediction of a DEM scene, with the DEM's flags");
    predict->require_subcommand(1);
    sub_ = predict->add_subcommand(
        "shear-cell", "Steady 1D FEM of the DEM shear cell (vibrheo dem run's flags; units d = rho = p = 1)");
    inputs_.add_number(*sub_, "I", "", "Target inertial number (v d sqrt(rho/p) / H)", 1e-3);
    inputs_.add_number(*sub_, "p-tilde", "", "Dimensionless pressure p/E", 1e-3);
    inputs_.add_number(*sub_, "en", "", "Normal restitution coefficient, in (0, 1]", 0.5);
    inputs_.add_number(*sub_, "A-tilde", "", "Vibration amplitude A/d at the base (0: no vibration)", 0.0);
    inputs_.add_number(*sub_, "Gamma", "", "Peak acceleration ratio A (2 pi f)^2 rho d / p at the base");
    inputs_.add_number(*sub_, "f-tilde", "", "Frequency ratio 2 pi f d sqrt(rho/E) (instead of --Gamma)");
    inputs_.add_number(*sub_, "H", "d", "Gap between the walls (instead of --n-particles)");
    inputs_.add_number(*sub_, "n-particles", "", "Flow particles: H = n (pi/6) <d^3> / (phi L^2)", 2000.0);
    inputs_.add_number(*sub_, "L", "d", "Box side (with --n-particles)", 10.0);
    inputs_.add_number(*sub_, "phi", "", "Solid fraction that turns --n-particles into H", 0.6);
    inputs_.add_number(*sub_, "decay-length", "d",
                       "The vibration decays as exp(-z / this) above the base (0: the base's A and f everywhere)",
                       0.0);
    inputs_.add_number(*sub_, "cells", "", "FEM cells across the gap (default: by H and the decay length)");
    inputs_.add_number(*sub_, "mu-g", "", "Grain friction (the law is calibrated for frictionless grains: 0)", 0.0);
    inputs_.add_text(*sub_, "contact", "Normal contact model (the law's calibration: linear)", std::string("linear"));
    // The DEM run's numerics: accepted so that a `dem run` command line predicts unchanged, not used here.
    for (const char* name : {"strain", "seed", "steps-per-collision", "skin", "samples-per-strain", "preparation-drag",
                             "preparation-max-time", "checkpoint-every", "snapshot-every"})
      inputs_.add_number(*sub_, name, "", "DEM numerics (accepted, not used by the prediction)");
    for (const char* name : {"threads", "damping", "out"})
      inputs_.add_text(*sub_, name, "DEM option (accepted, not used by the prediction)");
    sub_->add_option("--law", law_path_, "Law file (default: the reference calibration, builtin:calibrated); a temperature law (form \"temperature\") predicts with its own cell solution");
    sub_->add_option("--config", config_path_, "TOML file with any of the keys above (flags override it)");
    sub_->add_flag("--json", json_, "Print the prediction as one JSON object");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    inputs_.resolve(config_path_);
    require_calibrated_grains(inputs_);
    fem::ShearCellState s;
    s.I = *inputs_.number("I");
    s.p_tilde = *inputs_.number("p-tilde");
    s.e_n = *inputs_.number("en");
    s.A_tilde = *inputs_.number("A-tilde");
    const auto Gamma = inputs_.number("Gamma");
    const auto f_tilde = inputs_.number("f-tilde");
    // The cell's groups pass the DEM's own checks (one rule for what `dem run` and its prediction accept).
    dem::ShearCellConfig cell;
    cell.I = s.I;
    cell.p_tilde = s.p_tilde;
    cell.e_n = s.e_n;
    cell.A_tilde = s.A_tilde;
    cell.Gamma = Gamma;
    cell.f_tilde = f_tilde;
    cell.validate();
    s.Gamma = given_Gamma(f_tilde, Gamma, s.A_tilde, s.p_tilde);
    s.H = h_of_inputs();
    s.decay_length = *inputs_.number("decay-length");
    if (inputs_.number("cells")) s.cells = static_cast<unsigned int>(integer_input(inputs_, "cells", 1, 100000));
    if (!law_path_.empty() && !rheology::names_builtin_law(law_path_)) {
      const std::string text = rheology::read_text_file("law", law_path_, "law file (JSON)");
      if (rheology::law_file_kind(text, law_path_) == "temperature")
        return predict_with_temperature_law(s, rheology::parse_temperature_law_json(text, law_path_));
    }
    const rheology::VibrationLaw law(rheology::load_law(law_path_));
    const auto r = fem::predict_shear_cell(s, law);
    const bool shaken = s.A_tilde > 0.0;
    const std::string vibration = vibration_description(s.A_tilde, s.decay_length, " (the calibration's assumption)");
    if (json_) {
      nlohmann::json j{{"mu", r.mu},
                       {"v_top", r.v_top},
                       {"H", s.H},
                       {"I", s.I},
                       {"p_tilde", s.p_tilde},
                       {"e_n", s.e_n},
                       {"A_tilde", s.A_tilde},
                       {"Gamma", s.Gamma},
                       {"f_tilde", shaken ? rheology::f_tilde_from_groups(s.Gamma, s.A_tilde, s.p_tilde) : 0.0},
                       {"decay_length", s.decay_length},
                       {"vibration", vibration},
                       {"lower_half_share", r.lower_half_share},
                       {"law", law.parameters().label},
                       {"active", r.solver.active},
                       {"solver", solver_json(r.solver)},
                       {"profile",
                        {{"z", r.z},
                         {"u", r.u},
                         {"I", r.I},
                         {"mu", r.mu_local},
                         {"A_tilde", r.A_tilde},
                         {"Gamma", r.Gamma},
                         {"f_tilde", r.f_tilde},
                         {"A2_over_p", r.A2_over_p},
                         {"mu_s_ratio", r.mu_s_ratio}}}};
      fmt::print("{}\n", j.dump());
      return 0;
    }
    fmt::print("predicted shear cell (law \"{}\"): H = {:.3g} d, I = {:.3g}, p_tilde = {:.3g}, e_n = {:.3g}\n",
               law.parameters().label, s.H, s.I, s.p_tilde, s.e_n);
    fmt::print("  vibration: {}\n", vibration);
    if (shaken)
      fmt::print("  the base: A_tilde = {:.3g}, Gamma = {:.3g}, f_tilde = {:.3g}, A2/p = {:.3g}; the law sees Gamma = "
                 "{:.3g} at z = {:.2g} d and {:.3g} at z = {:.4g} d\n",
                 s.A_tilde, s.Gamma, rheology::f_tilde_from_groups(s.Gamma, s.A_tilde, s.p_tilde),
                 rheology::A2_over_p(s.A_tilde, s.p_tilde),
                 r.Gamma.front(), r.z.front(), r.Gamma.back(), r.z.back());
    fmt::print("  mu = tau/p = {:.4f} (the wall friction); lower half takes {:.3f} of the velocity jump\n", r.mu,
               r.lower_half_share);
    for (const auto& a : r.solver.active) fmt::print("  active: {}\n", a);
    return 0;
  }

private:
  // The temperature law's own steady solution of the cell (rheology/temperature_law.hpp): Theta(z) from the heat
  // equation with the vibrated wall's source, the wall friction at which the local rates add up to v = I H.
  int predict_with_temperature_law(const fem::ShearCellState& s, rheology::TemperatureLawParameters parameters) const {
    if (s.decay_length > 0.0)
      throw InputError("decay-length", "not used with a temperature law, which carries its own boundary layer (heat.diffusion_length)");
    if (inputs_.number("cells")) throw InputError("cells", "not used with a temperature law (its cell solution is closed-form)");
    const rheology::TemperatureLaw law(std::move(parameters));
    const rheology::VibrationState state{s.Gamma, s.A_tilde > 0.0 ? rheology::f_tilde_from_groups(s.Gamma, s.A_tilde, s.p_tilde) : 0.0,
                                         s.A_tilde, s.p_tilde, s.e_n};
    const double mu = law.cell_friction(state, s.I, s.H);
    const auto T = law.profile(state, s.I, s.H);
    std::vector<double> z, Theta, I;
    double lower = 0.0;
    const int n = 200;
    for (int i = 0; i < n; ++i) {
      const double zi = s.H * (i + 0.5) / n;
      z.push_back(zi);
      Theta.push_back(T.at(zi));
      I.push_back(law.I_of_mu(mu, Theta.back(), s.p_tilde));
      if (zi < 0.5 * s.H) lower += I.back() * s.H / n;
    }
    const double share = lower / (s.I * s.H);
    const std::vector<std::string> active = {
        "temperature law (law file form \"temperature\"): local mu(I, Theta), Theta from the steady heat equation across "
        "the gap with the vibrated wall's source (Theta_w = " + rheology::format_short(T.Theta_w) + ") and the bulk's (" +
            rheology::format_short(T.Theta_b) + "); the cell's closed-form solution, not the FEM"};
    if (json_) {
      nlohmann::json j{{"mu", mu},           {"v_top", s.I * s.H}, {"H", s.H},       {"I", s.I},
                       {"p_tilde", s.p_tilde}, {"e_n", s.e_n},     {"A_tilde", s.A_tilde}, {"Gamma", s.Gamma},
                       {"f_tilde", state.f_tilde}, {"law", law.parameters().label}, {"law_form", "temperature"},
                       {"lower_half_share", share}, {"Theta_wall", T.Theta_w}, {"Theta_bulk", T.Theta_b},
                       {"diffusion_length", T.ell}, {"active", active},
                       {"profile", {{"z", z}, {"Theta", Theta}, {"I", I}}}};
      fmt::print("{}\n", j.dump());
      return 0;
    }
    fmt::print("predicted shear cell (temperature law \"{}\"): H = {:.3g} d, I = {:.3g}, p_tilde = {:.3g}, e_n = {:.3g}\n",
               law.parameters().label, s.H, s.I, s.p_tilde, s.e_n);
    fmt::print("  Theta at the vibrated wall {:.3g}, in the bulk {:.3g}, over ell = {:.3g} d\n", T.at(0.0), T.Theta_b, T.ell);
    fmt::print("  mu = tau/p = {:.4f} (the wall friction); lower half takes {:.3f} of the velocity jump\n", mu, share);
    for (const auto& a : active) fmt::print("  active: {}\n", a);
    return 0;
  }

  // H from --H, or from the grain count: n grains of mean volume (pi/6) <d^3>, <d^3> = 1 + 3 s^2 for the DEM's
  // diameters (mean 1, standard deviation s, the shear cell's polydispersity; the truncation at 2.5 s changes
  // it by under 0.1 %), packed at phi in an L x L box.
  double h_of_inputs() const {
    if (const auto H = inputs_.number("H")) {
      if (inputs_.field("n-particles").origin == Origin::flag)
        throw InputError("H", "given with --n-particles; allowed: one of them");
      return *H;
    }
    const double n = *inputs_.number("n-particles"), L = *inputs_.number("L"), phi = *inputs_.number("phi");
    rheology::require_in_interval("n-particles", n, 10.0, true, 1e8, true);
    rheology::require_positive("L", L, "d");
    rheology::require_in_interval("phi", phi, 0.0, false, 0.75, true);
    const double sd = dem::ShearCellConfig{}.polydispersity;
    return n * std::numbers::pi / 6.0 * (1.0 + 3.0 * sd * sd) / (phi * L * L);
  }

  CLI::App* sub_ = nullptr;
  InputSet inputs_;
  std::string law_path_, config_path_;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_predict_command(CLI::App& app) { return std::make_unique<PredictShearCellCommand>(app); }

}  // namespace vibrheo::app

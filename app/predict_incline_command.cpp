// `vibrheo predict incline`: the FEM's prediction of a DEM incline (fem/incline_prediction.hpp), with the
// flags of `vibrheo dem run --scene incline`, so that a run and its prediction are one word apart.

#include <CLI/CLI.hpp>
#include <cmath>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "inputs.hpp"
#include "predict_common.hpp"
#include "vibrheo/dem/incline.hpp"
#include "vibrheo/fem/incline_prediction.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::app {
namespace {

using rheology::InputError;

class PredictInclineCommand final : public Command {
public:
  explicit PredictInclineCommand(CLI::App& app) {
    CLI::App* predict = app.get_subcommand("predict");
    sub_ = predict->add_subcommand(
        "incline", "Steady infinite-slope FEM of the DEM incline (vibrheo dem run --scene incline's flags; units "
                   "d = rho = g = 1)");
    const fem::InclineState d;
    inputs_.add_number(*sub_, "theta", "deg", "Tilt of the base, in (0, 60) degrees (required)");
    inputs_.add_number(*sub_, "height", "d", "The DEM's layer height (grain volume / (0.6 L^2))", d.height);
    inputs_.add_number(*sub_, "E-tilde", "", "Grain stiffness E / (rho g d)", d.E_tilde);
    inputs_.add_number(*sub_, "en", "", "Normal restitution coefficient, in (0, 1]", d.e_n);
    inputs_.add_number(*sub_, "A-tilde", "", "Vibration amplitude A/d at the base (0: no vibration)", 0.0);
    inputs_.add_number(*sub_, "Gamma-g", "", "Base acceleration A (2 pi f)^2 / g (with --A-tilde)");
    inputs_.add_number(*sub_, "f-tilde", "", "Frequency ratio 2 pi f d sqrt(rho/E) (instead of --Gamma-g)");
    inputs_.add_number(*sub_, "phi", "", "The continuum's solid fraction (thickness 0.6 height / phi)", d.phi);
    inputs_.add_number(*sub_, "decay-length", "d",
                       "The vibration decays as exp(-z / this) above the base (0: the base's A and f everywhere)",
                       0.0);
    inputs_.add_number(*sub_, "cells", "", "FEM cells across the layer (default: by h and the decay length)");
    inputs_.add_number(*sub_, "mu-g", "", "Grain friction (the law is calibrated for frictionless grains: 0)", 0.0);
    inputs_.add_text(*sub_, "contact", "Normal contact model (the law's calibration: linear)", std::string("linear"));
    inputs_.add_text(*sub_, "scene", "The DEM scene (incline)", std::string("incline"));
    // The DEM run's numerics: accepted so that a `dem run --scene incline` line predicts unchanged, not used.
    for (const char* name : {"L", "time", "seed", "steps-per-collision", "skin", "samples-per-time", "preparation-drag",
                             "preparation-max-time", "checkpoint-every"})
      inputs_.add_number(*sub_, name, "", "DEM numerics (accepted, not used by the prediction)");
    for (const char* name : {"threads", "damping", "out"})
      inputs_.add_text(*sub_, name, "DEM option (accepted, not used by the prediction)");
    sub_->add_option("--law", law_path_,
                     "Law file, gated or temperature (default: the reference calibration, builtin:calibrated; "
                     "builtin:temperature: the reference temperature law)");
    sub_->add_option("--config", config_path_, "TOML file with any of the keys above (flags override it)");
    sub_->add_flag("--json", json_, "Print the prediction as one JSON object");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    inputs_.resolve(config_path_);
    if (*inputs_.text("scene") != "incline")
      throw InputError("scene", "got '" + *inputs_.text("scene") + "'; allowed: incline (predict shear-cell for the cell)");
    require_calibrated_grains(inputs_);
    fem::InclineState s;
    const auto theta = inputs_.number("theta");
    if (!theta) throw InputError("theta", "missing; allowed: the tilt in (0, 60) degrees");
    s.theta_deg = *theta;
    s.height = *inputs_.number("height");
    s.E_tilde = *inputs_.number("E-tilde");
    s.e_n = *inputs_.number("en");
    s.A_tilde = *inputs_.number("A-tilde");
    s.phi = *inputs_.number("phi");
    s.decay_length = *inputs_.number("decay-length");
    const auto Gamma_g = inputs_.number("Gamma-g");
    const auto f_tilde = inputs_.number("f-tilde");
    // The layer's inputs pass the DEM scene's own checks (one rule for what `dem run --scene incline` and its
    // prediction accept).
    dem::InclineConfig layer;
    layer.theta_deg = s.theta_deg;
    layer.height = s.height;
    layer.E_tilde = s.E_tilde;
    layer.e_n = s.e_n;
    layer.A_tilde = s.A_tilde;
    layer.Gamma_g = Gamma_g;
    layer.f_tilde = f_tilde;
    layer.validate();
    // Gamma_g is the paper's Gamma at the pressure rho g d, i.e. p_tilde = 1 / E_tilde.
    s.Gamma_g = given_Gamma(f_tilde, Gamma_g, s.A_tilde, 1.0 / s.E_tilde);
    if (inputs_.number("cells")) s.cells = static_cast<unsigned int>(integer_input(inputs_, "cells", 1, 100000));
    // A temperature law (its file's form, or builtin:temperature) solves the layer with Theta as a second field.
    bool temperature = law_path_ == "builtin:temperature";
    if (!law_path_.empty() && !rheology::names_builtin_law(law_path_))
      temperature = rheology::law_file_kind(rheology::read_text_file("law", law_path_, "law file (JSON)"), law_path_) ==
                    "temperature";
    fem::InclinePrediction r;
    std::string law_label;
    if (temperature) {
      const rheology::TemperatureLaw law(rheology::load_temperature_law(law_path_));
      r = fem::predict_incline(s, law);
      law_label = law.parameters().label;
    } else {
      const rheology::VibrationLaw law(rheology::load_law(law_path_));
      r = fem::predict_incline(s, law);
      law_label = law.parameters().label;
    }
    const bool shaken = s.A_tilde > 0.0;
    const std::string vibration = vibration_description(s.A_tilde, s.decay_length, "");
    const double f_tilde_base = shaken ? rheology::f_tilde_from_groups(s.Gamma_g, s.A_tilde, 1.0 / s.E_tilde) : 0.0;
    if (json_) {
      nlohmann::json j{{"flux", r.flux},
                       {"surface_velocity", r.surface_velocity},
                       {"flowing", r.flowing},
                       {"thickness", r.thickness},
                       {"theta", s.theta_deg},
                       {"height", s.height},
                       {"E_tilde", s.E_tilde},
                       {"e_n", s.e_n},
                       {"A_tilde", s.A_tilde},
                       {"Gamma_g", s.Gamma_g},
                       {"f_tilde", f_tilde_base},
                       {"phi", s.phi},
                       {"decay_length", s.decay_length},
                       {"vibration", vibration},
                       {"law", law_label},
                       {"units", "d = rho = g = 1"},
                       {"active", r.solver.active},
                       {"solver", solver_json(r.solver)},
                       {"profile",
                        {{"z", r.z},
                         {"u", r.u},
                         {"I", r.I},
                         {"p", r.p},
                         {"p_tilde", r.p_tilde},
                         {"mu", r.mu_local},
                         {"A_tilde", r.A_tilde},
                         {"Gamma", r.Gamma},
                         {"f_tilde", r.f_tilde},
                         {"A2_over_p", r.A2_over_p},
                         {"mu_s_ratio", r.mu_s_ratio}}}};
      if (!r.Theta.empty()) j["profile"]["Theta"] = r.Theta;
      fmt::print("{}\n", j.dump());
      return 0;
    }
    fmt::print("predicted incline (law \"{}\"): theta = {:.3g} deg, h = {:.3g} d (phi {:.3g}), E_tilde = {:.3g}, "
               "e_n = {:.3g}\n",
               law_label, s.theta_deg, r.thickness, s.phi, s.E_tilde, s.e_n);
    fmt::print("  vibration: {}\n", vibration);
    if (shaken)
      fmt::print("  the base: A_tilde = {:.3g}, Gamma_g = {:.3g}, f_tilde = {:.3g}; the law sees Gamma = {:.3g} at "
                 "z = {:.2g} d and {:.3g} at z = {:.4g} d\n",
                 s.A_tilde, s.Gamma_g, f_tilde_base, r.Gamma.front(), r.z.front(), r.Gamma.back(), r.z.back());
    fmt::print("  flux Q = {:.5g} d sqrt(g d), surface velocity {:.4g} sqrt(g d) ({})\n", r.flux, r.surface_velocity,
               r.flowing ? "flowing" : "at rest");
    for (const auto& a : r.solver.active) fmt::print("  active: {}\n", a);
    return 0;
  }

private:
  CLI::App* sub_ = nullptr;
  InputSet inputs_;
  std::string law_path_, config_path_;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_predict_incline_command(CLI::App& app) {
  return std::make_unique<PredictInclineCommand>(app);
}

}  // namespace vibrheo::app

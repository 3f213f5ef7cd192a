// `vibrheo fem`: runs a finite-element scene file and writes its outputs; the solvers live in vibrheo::fem.
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <filesystem>

#include "commands.hpp"
#include "vibrheo/fem/scene.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {

namespace {

class FemCommand final : public Command {
public:
  explicit FemCommand(CLI::App& app) {
    sub_ = app.add_subcommand("fem", "Finite-element flow of a vibrated granular layer (scene file: docs/fem.md)");
    sub_->add_option("--config", config_, "Scene file (TOML)")->required();
    sub_->add_option("--out", out_, "Output folder (profiles.csv, history.csv, solution.pvd + VTU)");
    sub_->add_flag("--json", json_, "Print the summary as one JSON object");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    const auto scene = fem::read_scene_file(config_);
    const rheology::VibrationLaw law(fem::scene_law(scene));
    fem::Layer1D layer(scene.layer, law);
    const auto result = layer.run();
    std::optional<double> l2;
    if (result.converged && scene.reference == "bagnold")
      l2 = layer.relative_l2_error([&](double z) { return fem::bagnold_velocity(scene.layer, law, z); });
    std::vector<std::string> files;
    if (!out_.empty()) files = fem::write_layer_outputs(layer, result, out_);
    const auto& last = result.history.empty() ? fem::LayerHistoryRow{} : result.history.back();
    if (json_) {
      nlohmann::ordered_json j;
      j["converged"] = result.converged;
      j["newton_iterations"] = result.newton_iterations;
      j["wall_s"] = result.wall_s;
      if (l2) j["l2_error"] = *l2;
      j["n_dofs"] = result.n_dofs;
      if (!scene.layer.steady) j["time_steps"] = result.time_steps;
      j["slip_rate"] = last.slip_rate;
      j["slip"] = last.slip;
      j["effective_friction"] = last.effective_friction;
      j["band_width"] = last.band_width;
      j["active"] = result.active;
      j["law"] = law.parameters().label;
      if (!result.converged) j["diagnosis"] = result.diagnosis;
      j["outputs"] = files;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo fem: {} ({} dofs)\n", scene.path, result.n_dofs);
      for (const auto& line : result.active) fmt::print("  {}\n", line);
      fmt::print("  law: {}\n", law.parameters().label);
      if (result.converged) {
        fmt::print("  converged: {} Newton iterations{}, {:.3f} s\n", result.newton_iterations,
                   scene.layer.steady ? "" : fmt::format(", {} time steps", result.time_steps), result.wall_s);
        fmt::print("  top velocity {:.6g} m/s, slip {:.6g} m, tau/sigma at the base {:.4f}, shear band {:.4g} m\n",
                   last.slip_rate, last.slip, last.effective_friction, last.band_width);
        if (l2) fmt::print("  relative L2 error against the Bagnold profile: {:.3e}\n", *l2);
      }
      for (const auto& f : files) fmt::print("  wrote {}\n", f);
    }
    if (!result.converged) {
      fmt::print(stderr, "error: the FEM solve failed: {}\n", result.diagnosis);
      return 3;
    }
    return 0;
  }

private:
  CLI::App* sub_ = nullptr;
  std::string config_, out_;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_fem_command(CLI::App& app) { return std::make_unique<FemCommand>(app); }

}  // namespace vibrheo::app

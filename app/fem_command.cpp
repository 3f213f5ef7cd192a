// `vibrheo fem`: runs a finite-element scene file and writes its outputs; the solvers live in vibrheo::fem.
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>

#include "commands.hpp"
#include "vibrheo/fem/scene.hpp"
#include "vibrheo/fem/solver_messages.hpp"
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
    if (scene.law_form == "temperature") {
      const rheology::TemperatureLaw law(fem::scene_temperature_law(scene));
      if (scene.two_dimensional()) return run_2d(scene, law, nullptr);
      fem::Layer1D layer(scene.layer, law);
      return report_1d(scene, layer, law.parameters().label, nullptr);
    }
    const rheology::VibrationLaw law(fem::scene_law(scene));
    if (scene.two_dimensional()) return run_2d(scene, law, &law);
    fem::Layer1D layer(scene.layer, law);
    return report_1d(scene, layer, law.parameters().label, &law);
  }

private:
  // The 1D layer's solve and summary; `gated` is the gated law (the analytic references need it), or null.
  int report_1d(const fem::Scene& scene, fem::Layer1D& layer, const std::string& law_label,
                const rheology::VibrationLaw* gated) {
    const auto result = layer.run();
    std::optional<double> l2;
    if (result.converged && scene.reference != "none" && gated)
      l2 = layer.relative_l2_error(reference(scene, *gated));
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
      if (!scene.layer.steady) {
        j["time_steps"] = result.time_steps;
        j["restarts"] = result.restarts;
      }
      j["slip_rate"] = last.slip_rate;
      j["slip"] = last.slip;
      j["bulk_velocity"] = last.bulk_velocity;
      j["bulk_displacement"] = last.bulk_displacement;
      j["effective_friction"] = last.effective_friction;
      j["band_width"] = last.band_width;
      if (scene.layer.steady && scene.layer.resolution_check) j["resolution_estimate"] = result.resolution_estimate;
      j["ill_posed_flowing_fraction"] = result.ill_posed_flowing_fraction;
      j["active"] = result.active;
      j["solver_messages"] = result.solver_messages;
      j["law"] = law_label;
      j["law_form"] = scene.law_form;
      if (!result.converged) j["diagnosis"] = result.diagnosis;
      j["outputs"] = files;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo fem: {} ({} dofs)\n", scene.path, result.n_dofs);
      for (const auto& line : result.active) fmt::print("  {}\n", line);
      fmt::print("  law: {} ({})\n", law_label, scene.law_form);
      if (result.converged) {
        fmt::print("  converged: {} Newton iterations{}, {:.3f} s\n", result.newton_iterations,
                   scene.layer.steady ? "" : fmt::format(", {} time steps", result.time_steps), result.wall_s);
        fmt::print("  top velocity {:.6g} m/s, slip {:.6g} m (the bulk, the median of u over the mass: {:.6g} m/s, {:.6g} m), "
                   "tau/sigma at the base {:.4f}, shear band {:.4g} m\n",
                   last.slip_rate, last.slip, last.bulk_velocity, last.bulk_displacement, last.effective_friction,
                   last.band_width);
        if (l2) fmt::print("  relative L2 error against the Bagnold profile: {:.3e}\n", *l2);
      }
      for (const auto& m : fem::condense_solver_messages(result.solver_messages)) fmt::print("  SUNDIALS: {}\n", m);
      for (const auto& f : files) fmt::print("  wrote {}\n", f);
    }
    if (!result.converged) {
      fmt::print(stderr, "error: the FEM solve failed: {}\n", result.diagnosis);
      return 3;
    }
    return 0;
  }

  static std::function<double(double)> reference(const fem::Scene& scene, const rheology::VibrationLaw& law) {
    if (scene.reference == "bagnold") return [&](double z) { return fem::bagnold_velocity(scene.layer, law, z); };
    return [&](double z) { return fem::plane_shear_velocity(scene.layer, law, z); };
  }

  // The 2D solver: MPI for this process (one rank without mpirun), rank 0 prints. `gated` as in report_1d.
  template <class Law>
  int run_2d(const fem::Scene& scene, const Law& law, const rheology::VibrationLaw* gated) {
    const fem::MpiSession mpi;
    const bool root = fem::MpiSession::rank() == 0;
    fem::Flow2D flow(scene.flow, law);
    if (scene.reference != "none" && gated) flow.set_reference(reference(scene, *gated));
    const auto result = flow.run();
    std::vector<std::string> files;
    if (!out_.empty() && result.converged) files = flow.write_outputs(out_);
    // The reported error is that of the returned solution (the resolution check's, when it ran).
    const double l2 = result.cycles.empty() ? -1.0 : result.cycles.back().l2_error;
    if (root && json_) {
      nlohmann::ordered_json j;
      j["converged"] = result.converged;
      j["newton_iterations"] = result.newton_iterations;
      j["picard_iterations"] = result.picard_iterations;
      j["wall_s"] = result.wall_s;
      if (l2 >= 0.0) j["l2_error"] = l2;
      j["n_dofs"] = result.n_dofs;
      j["n_cells"] = result.n_cells;
      j["ranks"] = result.ranks;
      j["surface_velocity"] = result.surface_velocity;
      j["flux"] = result.flux;
      j["max_speed"] = result.max_speed;
      j["effective_friction"] = result.effective_friction;
      j["ill_posed_fraction"] = result.ill_posed_fraction;
      j["ill_posed_flowing_fraction"] = result.ill_posed_flowing_fraction;
      j["resolution_estimate"] = result.resolution_estimate;
      auto cycles = nlohmann::ordered_json::array();
      for (const auto& c : result.cycles) {
        nlohmann::ordered_json o;
        o["cells"] = c.cells;
        o["dofs"] = c.dofs;
        o["picard_iterations"] = c.picard_iterations;
        o["newton_iterations"] = c.newton_iterations;
        if (c.l2_error >= 0.0) o["l2_error"] = c.l2_error;
        if (c.check) o["resolution_check"] = true;
        o["wall_s"] = c.wall_s;
        cycles.push_back(o);
      }
      j["cycles"] = cycles;
      j["active"] = result.active;
      j["law"] = law.parameters().label;
      j["law_form"] = scene.law_form;
      if (!result.converged) j["diagnosis"] = result.diagnosis;
      j["outputs"] = files;
      fmt::print("{}\n", j.dump(2));
    } else if (root) {
      fmt::print("vibrheo fem: {} ({} cells, {} dofs, {} rank(s))\n", scene.path, result.n_cells, result.n_dofs,
                 result.ranks);
      for (const auto& line : result.active) fmt::print("  {}\n", line);
      fmt::print("  law: {} ({})\n", law.parameters().label, scene.law_form);
      for (const auto& c : result.cycles)
        fmt::print("  {}: {} cells, {} dofs, {} Picard + {} Newton iterations{}, {:.2f} s\n",
                   c.check ? "check" : "cycle", c.cells, c.dofs,
                   c.picard_iterations, c.newton_iterations,
                   c.l2_error >= 0.0 ? fmt::format(", relative L2 error {:.3e}", c.l2_error) : "", c.wall_s);
      if (result.converged)
        fmt::print("  surface velocity {:.6g} m/s, flux {:.6g} m^2/s, max speed {:.6g} m/s, base friction {:.4f}, "
                   "ill-posed (flowing) {:.3g} % of the area\n",
                   result.surface_velocity, result.flux, result.max_speed, result.effective_friction,
                   100.0 * result.ill_posed_flowing_fraction);
      for (const auto& f : files) fmt::print("  wrote {}\n", f);
    }
    if (!result.converged) {
      if (root) fmt::print(stderr, "error: the FEM solve failed: {}\n", result.diagnosis);
      return 3;
    }
    return 0;
  }

  CLI::App* sub_ = nullptr;
  std::string config_, out_;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_fem_command(CLI::App& app) { return std::make_unique<FemCommand>(app); }

}  // namespace vibrheo::app

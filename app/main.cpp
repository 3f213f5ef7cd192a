// vibrheo: predicts when vibration weakens granular flows.
// Exit codes: 0 success, 1 failure while running, 2 bad input, 3 numerical blow-up or a fluidised DEM bed (with a diagnosis).

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "vibrheo/dem/incline.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "vibrheo/rheology/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"vibrheo: predicts when vibration weakens granular flows (Clark et al., frictional weakening "
               "of vibrated granular flows)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vibrheo " + vibrheo::dem::code_version());
  std::vector<std::unique_ptr<vibrheo::app::Command>> commands;
  commands.push_back(vibrheo::app::make_scenario_command(app));
  commands.push_back(vibrheo::app::make_law_command(app));
  commands.push_back(vibrheo::app::make_dem_command(app));
  commands.push_back(vibrheo::app::make_dem_profile_command(app));
  commands.push_back(vibrheo::app::make_fem_command(app));
  commands.push_back(vibrheo::app::make_predict_command(app));
  commands.push_back(vibrheo::app::make_predict_incline_command(app));
  commands.push_back(vibrheo::app::make_sweep_command(app));
  commands.push_back(vibrheo::app::make_dataset_command(app));
  commands.push_back(vibrheo::app::make_fit_command(app));
  commands.push_back(vibrheo::app::make_run_command(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // An unknown first word is a command the user mistyped: name it (CLI11 says only "A subcommand is required").
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
      std::string names;
      for (const auto* sub : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + sub->get_name();
      fmt::print(stderr, "error: unknown command '{}'; allowed: {}\n", argv[1], names);
    } else {
      fmt::print(stderr, "error: {}\n", e.what());
    }
    fmt::print(stderr, "run 'vibrheo --help' or 'vibrheo <command> --help' for the options\n");
    return 2;
  }

  try {
    for (auto& c : commands)
      if (c->selected()) return c->run();
  } catch (const std::invalid_argument& e) {  // bad input (InputError and the libraries' range checks)
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const vibrheo::dem::BlowUp& e) {  // numerical trouble, with its diagnosis
    fmt::print(stderr, "error: the DEM run blew up: {}\n", e.what());
    return 3;
  } catch (const vibrheo::dem::Accelerating& e) {  // physics: no steady flow at this tilt
    fmt::print(stderr, "error: the DEM layer has no steady flow: {}\n", e.what());
    return 3;
  } catch (const vibrheo::dem::Fluidised& e) {  // physics outside the dense regime: no mu to report
    fmt::print(stderr, "error: the DEM bed fluidised: {}\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return 2;
}

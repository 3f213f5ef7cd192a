// `vibrheo dataset build`: a sweep's run records gathered into one HDF5 table (calibration/);
// `vibrheo dataset upgrade`: an old dataset (format 1) rewritten in format 2.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {
namespace {

class DatasetCommand final : public Command {
public:
  explicit DatasetCommand(CLI::App& app) {
    auto* dataset = app.add_subcommand("dataset", "Calibration datasets made from sweeps");
    dataset->require_subcommand(1);
    build_ = dataset->add_subcommand("build", "Gather DIR/runs/*.h5 into one table, one row per run (docs/calibration.md)");
    build_->add_option("dir", dir_, "Sweep folder (or a folder of run records)")->required();
    build_->add_option("--out", out_, "Dataset file (HDF5), written atomically")->required();
    build_->add_option("--series-points", series_points_,
                       "Points of each run's decimated F_tau/F_p series (0: none)")
        ->check(CLI::Range(0, 100000));
    build_->add_option("--config", config_,
                       "Sweep file whose labels and known datasets to use (default: DIR/sweep.json's): its runs "
                       "without a record in DIR that a known dataset holds are merged in");
    build_->add_flag("--json", json_, "Print the result as one JSON object");

    upgrade_ = dataset->add_subcommand(
        "upgrade", "Rewrite a dataset of format 1 (HDF5's original format, which the other commands refuse: its "
                   "metadata carry no checksums) in format 2; only for a file you trust (docs/reliability.md)");
    upgrade_->add_option("in", upgrade_in_, "Dataset file of format 1 (or 2)")->required();
    upgrade_->add_option("--out", out_, "Dataset file of format 2, written atomically")->required();
  }

  bool selected() const override { return build_->parsed() || upgrade_->parsed(); }

  int run() override {
    if (upgrade_->parsed()) {
      rheology::require_readable_file("in", upgrade_in_, "dataset (HDF5)");
      std::error_code ec;
      if (std::filesystem::equivalent(upgrade_in_, out_, ec))
        throw rheology::InputError("--out", "names the input file; allowed: another path (the input is kept)");
      const calibration::Dataset d = calibration::read_dataset_input("in", upgrade_in_, dem::h5::LegacyFormat::trusted);
      calibration::write_dataset(out_, d);  // format 2, atomically: the content hash is unchanged
      fmt::print("vibrheo dataset upgrade: {} rows from {} -> {} (format 2)\n", d.rows.size(), upgrade_in_, out_);
      return 0;
    }
    calibration::DatasetOptions options;
    options.series_points = series_points_;
    options.warn = [](const std::string& message) { fmt::print(stderr, "warning: {}\n", message); };
    std::optional<calibration::SweepDesign> design;
    if (config_) {
      design = calibration::read_sweep_file(*config_);
      options.design = &*design;
    }
    const auto r = calibration::build_dataset(dir_, out_, options);  // throws when nothing could be read
    if (json_) {
      nlohmann::ordered_json j;
      j["rows"] = r.rows;
      j["refused"] = r.refused;
      j["known"] = r.known;
      j["engines"] = r.engines;
      j["output"] = r.output;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo dataset build: {} rows from {}{}{} -> {}\n", r.rows, dir_,
                 r.known ? fmt::format(" ({} merged from known datasets)", r.known) : "",
                 r.refused ? fmt::format(" ({} records refused, see the warnings)", r.refused) : "", r.output);
      if (r.engines.size() > 1 || (r.engines.size() == 1 && r.engines.begin()->first != "vibrheo")) {
        std::string list;
        for (const auto& [engine, n] : r.engines) list += fmt::format("{}{} {}", list.empty() ? "" : ", ", n, engine);
        fmt::print("  engines: {}\n", list);
      }
    }
    return 0;
  }

private:
  CLI::App* build_ = nullptr;
  CLI::App* upgrade_ = nullptr;
  std::string dir_, out_, upgrade_in_;
  std::optional<std::string> config_;
  std::size_t series_points_ = 200;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_dataset_command(CLI::App& app) { return std::make_unique<DatasetCommand>(app); }

}  // namespace vibrheo::app

// `vibrheo run [SCENE] [--out DIR]`: the main job. Runs a field scenario end to end (vibrheo::scenario) and
// writes report.md, summary.json, the CSV data and the PNG plots (scripts/plot_scenario.py) to DIR.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.hpp"
#include "vibrheo/scenario/field_report.hpp"
#include "vibrheo/scenario/field_scenario.hpp"

#ifndef VIBRHEO_SOURCE_DIR
#define VIBRHEO_SOURCE_DIR ""
#endif
#ifndef VIBRHEO_INSTALL_DATADIR
#define VIBRHEO_INSTALL_DATADIR ""
#endif

namespace vibrheo::app {

namespace {

namespace fs = std::filesystem;

// The plotting script: $VIBRHEO_SCRIPTS_DIR, then the copy installed beside this binary
// (BIN/../share/vibrheo/scripts, found from /proc/self/exe, so that an installed tree can move), then the
// source tree this binary was built from, then the configured install folder.
std::string find_plot_script() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("VIBRHEO_SCRIPTS_DIR")) candidates.emplace_back(fs::path(env) / "plot_scenario.py");
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.emplace_back(exe.parent_path().parent_path() / "share" / "vibrheo" / "scripts" / "plot_scenario.py");
  if (*VIBRHEO_SOURCE_DIR) candidates.emplace_back(fs::path(VIBRHEO_SOURCE_DIR) / "scripts" / "plot_scenario.py");
  if (*VIBRHEO_INSTALL_DATADIR) candidates.emplace_back(fs::path(VIBRHEO_INSTALL_DATADIR) / "scripts" / "plot_scenario.py");
  for (const auto& c : candidates)
    if (fs::exists(c)) return c.string();
  return "";
}

// The Python that has matplotlib: $VIBRHEO_PYTHON, else Debian's /usr/bin/python3 (python3-matplotlib
// installs there), else whatever python3 is on the PATH.
std::string find_python() {
  if (const char* env = std::getenv("VIBRHEO_PYTHON")) return env;
  if (fs::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class RunCommand final : public Command {
public:
  explicit RunCommand(CLI::App& app) {
    sub_ = app.add_subcommand("run", "The main job: a field scenario end to end (default: the shallow-fault scene "
                                     "examples/scenarios/shallow-fault.toml), report.md + PNGs + summary.json");
    sub_->add_option("scene", scene_path_, "Scene file (TOML, docs/scenarios.md); omitted: the embedded default");
    sub_->add_option("--out", out_, "Output folder")->capture_default_str();
    sub_->add_flag("--no-plots", no_plots_, "Skip the PNG plots (report and data only)");
    sub_->add_flag("--quiet", quiet_, "No progress lines");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    const auto scene = scene_path_.empty() ? scenario::default_field_scene() : scenario::read_field_scene(scene_path_);
    const bool tty = !quiet_ && ::isatty(STDERR_FILENO);
    auto progress = [&](const std::string& stage) {
      if (tty) fmt::print(stderr, "vibrheo run: {}...\n", stage);
    };
    const auto result = scenario::run_field_scenario(scene, progress);
    auto files = scenario::write_field_data(result, out_);

    // Plots, drawn by the project's script from the files just written.
    std::vector<std::string> figures;
    std::string plot_note;
    if (no_plots_) {
      plot_note = "skipped (--no-plots)";
    } else {
      const auto script = find_plot_script();
      if (script.empty()) {
        plot_note = "scripts/plot_scenario.py not found (set VIBRHEO_SCRIPTS_DIR)";
      } else {
        progress("plots");
        const std::string cmd = shell_quote(find_python()) + " " + shell_quote(script) + " " + shell_quote(out_) + " --quiet";
        const int rc = std::system(cmd.c_str());
        if (rc != 0)
          plot_note = "the plot script failed (exit " + std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : rc) +
                      "; it needs python3-matplotlib)";
      }
      for (const char* f : {"depth-profile.png", "verdicts.png", "slip-history.png", "phase-diagram.png"})
        if (fs::exists(fs::path(out_) / f)) figures.push_back(f);
    }
    files.push_back(scenario::write_field_report(result, out_, figures, plot_note));
    for (const auto& f : figures) files.push_back((fs::path(out_) / f).string());

    fmt::print("vibrheo run: {} ({})\n", result.scene.name.empty() ? result.scene.path : result.scene.name,
               result.scene.path);
    const auto text = [](const scenario::DepthIntervals& v) { return scenario::depth_intervals_text(v, "nowhere"); };
    fmt::print("  weakens (Dijksman, Gamma > 1): {}\n", text(result.dijksman));
    fmt::print("  weakens (Melosh):              {}\n", text(result.melosh));
    fmt::print("  weakens (vibrheo law):         {}\n", text(result.vibrheo));
    const auto& u = result.uncertainty;
    if (u.samples > 0) fmt::print("  vibrheo under the law's uncertainty ({} draws): {}\n", u.samples, scenario::weakened_range_text(u));
    fmt::print("  FEM: slip {:.4g} m during the motion, {:.4g} m after\n", result.fem.slip_during, result.fem.slip_after);
    if (!result.fem.solver_messages.empty())
      fmt::print("  FEM: SUNDIALS IDA reported {} message(s){} (listed in report.md)\n", result.fem.solver_messages.size(),
                 result.fem.converged && result.fem.draws_finished ? ", every solve finished" : "");
    if (result.slope)
      fmt::print("  Newmark: {:.4g} m{}\n", result.slope->newmark.final_displacement,
                 result.slope->jibson ? fmt::format(", Jibson (2007) median {:.3g} m", result.slope->jibson->median) : "");
    if (!plot_note.empty()) fmt::print("  plots: {}\n", plot_note);
    for (const auto& f : files) fmt::print("  wrote {}\n", f);
    fmt::print("  {:.1f} s\n", result.wall_s);
    if (!result.fem.converged) {
      fmt::print(stderr, "error: the FEM response failed: {}\n", result.fem.diagnosis);
      return 3;
    }
    return 0;
  }

private:
  CLI::App* sub_ = nullptr;
  std::string scene_path_;
  std::string out_ = "vibrheo-report";
  bool no_plots_ = false, quiet_ = false;
};

}  // namespace

std::unique_ptr<Command> make_run_command(CLI::App& app) { return std::make_unique<RunCommand>(app); }

}  // namespace vibrheo::app

// `vibrheo sweep`: a resumable, parallel sweep of shear-cell runs (the logic lives in calibration/).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "inputs.hpp"
#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/calibration/sweep_runner.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {
namespace {

using rheology::InputError;

class SweepCommand final : public Command {
public:
  explicit SweepCommand(CLI::App& app) {
    sub_ = app.add_subcommand("sweep", "Run a sweep of shear cells from a sweep file: resumable, one cell per core, "
                                       "MPI-aware (docs/calibration.md)");
    sub_->add_option("--config", config_, "Sweep file (TOML): fixed settings and the design")->required();
    sub_->add_option("--out", out_, "Sweep folder: DIR/runs/NAME.h5 records, DIR/sweep.json status");
    sub_->add_option("--workers", workers_, "Runs at a time in this process (default: its CPUs)");
    sub_->add_flag("--dry-run", dry_run_, "Print the expanded design and its cost estimate; run nothing");
    sub_->add_flag("--retry-failed", retry_failed_, "Run again the runs recorded as failed (NAME.failed.json)");
    sub_->add_flag("--design-order", design_order_,
                   "Run in the sweep file's order (default: the longest runs first, so that the workers end together)");
    sub_->add_flag("--json", json_, "Print the result as one JSON object");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    const auto design = calibration::read_sweep_file(config_);
    if (workers_ && (*workers_ < 1 || *workers_ > 4096))
      throw InputError("workers", "got " + std::to_string(*workers_) + "; allowed: an integer in [1, 4096]");
    if (dry_run_) return dry_run(design);
    if (out_.empty()) throw InputError("out", "missing; allowed: a folder for the sweep (created if missing)");

    calibration::SweepOptions options;
    options.out_dir = out_;
    options.workers = workers_.value_or(0);
    options.share = calibration::detect_mpi_share();
    options.retry_failed = retry_failed_;
    options.design_order = design_order_;
    const bool terminal = ::isatty(2) != 0;
    if (terminal) options.progress = [](const calibration::SweepProgress& p) { print_progress(p); };
    options.warn = [terminal](const std::string& message) {
      fmt::print(stderr, "{}warning: {}\n", terminal ? "\r\x1b[K" : "", message);
    };
    const auto r = calibration::run_sweep(design, options);
    if (terminal) fmt::print(stderr, "\n");

    const auto& st = r.status;
    std::size_t failed_mine = 0;
    for (std::size_t i = 0; i < st.runs.size(); ++i)
      if (static_cast<int>(i % static_cast<std::size_t>(options.share.size)) == options.share.rank &&
          st.runs[i].state == calibration::RunState::failed)
        ++failed_mine;
    const std::string status_file = (std::filesystem::path(out_) / "sweep.json").string();
    if (json_) {
      nlohmann::ordered_json j;
      j["sweep_file"] = config_;
      j["out"] = out_;
      j["rank"] = options.share.rank;
      j["size"] = options.share.size;
      j["share"] = {{"runs", r.share_total}, {"ran", r.ran},         {"resumed", r.resumed},
                    {"skipped", r.skipped},  {"failed_now", r.failed_now}, {"failed", failed_mine},
                    {"busy", r.busy},        {"complete", r.share_complete}};
      j["sweep"] = {{"runs", st.runs.size()},      {"done", st.done},
                    {"failed", st.failed},         {"pending", st.pending},
                    {"core_seconds", st.core_seconds}, {"particle_steps", st.particle_steps}};
      j["status_file"] = status_file;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo sweep: {} -> {}\n", config_, out_);
      fmt::print("  this process{}: {} runs: {} ran ({} resumed from checkpoints), {} skipped (done or failed "
                 "before), {} failed now, {} busy in another process\n",
                 options.share.size > 1 ? fmt::format(" (rank {} of {})", options.share.rank, options.share.size) : "",
                 r.share_total, r.ran, r.resumed, r.skipped, r.failed_now, r.busy);
      fmt::print("  the sweep: {} runs: {} done, {} failed, {} pending; {:.3g} core-hours, {:.3g} particle-steps\n",
                 st.runs.size(), st.done, st.failed, st.pending, st.core_seconds / 3600.0, st.particle_steps);
      fmt::print("  status: {}\n", status_file);
      if (failed_mine > 0) fmt::print("  failed runs: see {}/runs/*.failed.json\n", out_);
    }
    return failed_mine > 0 ? 1 : 0;
  }

private:
  static void print_progress(const calibration::SweepProgress& p) {
    std::string strains;
    std::size_t shown = 0;
    for (const auto& r : p.running) {
      if (shown++ == 6) {
        strains += " ...";
        break;
      }
      strains += fmt::format(" {:.2f}/{:g}", r.strain, r.strain_total);
    }
    fmt::print(stderr, "\r\x1b[Kruns {}/{} done{}  | {} running, strain{}  | ETA {}", p.done, p.total,
               p.failed ? fmt::format(", {} failed", p.failed) : "", p.running.size(),
               strains.empty() ? " -" : strains, p.eta_s ? duration_text(*p.eta_s) : "?");
    std::fflush(stderr);
  }

  int dry_run(const calibration::SweepDesign& d) const {
    const auto cost = calibration::estimate_cost(d);
    const int workers = workers_.value_or(calibration::available_cpus());
    std::vector<const calibration::Scan*> no_f_below_1;
    std::size_t crossing = 0;
    for (const auto& s : d.scans) {
      const auto c = calibration::scan_coverage(d, s);
      if (!c.below_1_in_window) no_f_below_1.push_back(&s);
      if (c.crosses_1) ++crossing;
    }
    std::optional<calibration::SweepStatus> status;
    if (!out_.empty() && std::filesystem::is_directory(std::filesystem::path(out_) / "runs"))
      status = calibration::scan_status(d, out_);
    if (json_) {
      nlohmann::ordered_json j;
      j["sweep_file"] = d.origin;
      j["name"] = d.settings.name;
      j["runs"] = d.runs.size();
      j["particle_steps"] = cost.particle_steps;
      j["core_hours"] = cost.core_seconds / 3600.0;
      j["particle_steps_per_s"] = d.settings.particle_steps_per_s;
      j["duplicates_merged"] = d.duplicates;
      j["left_out"] = d.left_out.size();
      j["scans"] = d.scans.size();
      j["scans_crossing_f_tilde_1"] = crossing;
      auto& list = j["scans_without_f_tilde_below_1_in_window"] = nlohmann::ordered_json::array();
      for (const auto* s : no_f_below_1)
        list.push_back({{"block", d.blocks[s->block].label},
                        {"e_n", s->e_n},
                        {"p_tilde", s->p_tilde},
                        {"A_tilde", s->A_tilde},
                        {"A2_over_p", s->A_tilde * s->A_tilde / s->p_tilde},
                        {"Gamma_at_f_tilde_1", calibration::scan_coverage(d, *s).Gamma_at_f_tilde_1}});
      auto& runs = j["design"] = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < d.runs.size(); ++i) {
        const auto& r = d.runs[i];
        runs.push_back({{"name", r.name},
                        {"labels", r.labels},
                        {"e_n", r.config.e_n},
                        {"p_tilde", r.config.p_tilde},
                        {"I", r.config.I},
                        {"A_tilde", r.config.A_tilde},
                        {"A2_over_p", r.A2_over_p},
                        {"Gamma", r.Gamma},
                        {"f_tilde", r.f_tilde},
                        {"seed", r.config.seed},
                        {"steps", cost.runs[i].steps},
                        {"particles", cost.runs[i].particles},
                        {"core_seconds", cost.runs[i].core_seconds}});
        if (status) runs.back()["state"] = calibration::to_string(status->runs[i].state);
      }
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("vibrheo sweep --dry-run: {}{}\n", d.origin, d.settings.name.empty() ? "" : " (" + d.settings.name + ")");
    const auto& c = d.cell;
    fmt::print("  fixed: {} grains, L = {:g} d, strain {:g}, dt = t_c/{:g}, contact {}, mu_g {:g}; checkpoint every "
               "{:g} strain\n",
               c.n_particles, c.L, c.strain, c.steps_per_collision, c.contact, c.mu_g, d.settings.checkpoint_every);
    fmt::print("  {:>4}  {:<52} {:>5} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>5} {:>9}{}\n", "#", "name", "e_n",
               "p_tilde", "I", "A_tilde", "A2/p", "Gamma", "f_tilde", "seed", "est. s", status ? "  state" : "");
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      const auto& r = d.runs[i];
      fmt::print("  {:>4}  {:<52} {:>5g} {:>8.3g} {:>8.3g} {:>8.3g} {:>8.3g} {:>8.3g} {:>7.3g} {:>5} {:>9.0f}{}\n",
                 i + 1, r.name, r.config.e_n, r.config.p_tilde, r.config.I, r.config.A_tilde, r.A2_over_p, r.Gamma,
                 r.f_tilde, r.config.seed, cost.runs[i].core_seconds,
                 status ? fmt::format("  {}", calibration::to_string(status->runs[i].state)) : "");
    }
    fmt::print("  blocks:");
    for (const auto& b : d.blocks) fmt::print(" {} ({}, line {}): {} points;", b.label, b.kind, b.line, b.points);
    fmt::print(" duplicates merged: {}\n", d.duplicates);
    if (!d.left_out.empty()) {
      fmt::print("  left out: {} points\n", d.left_out.size());
      for (const auto& l : d.left_out) fmt::print("    {}: {}: {}\n", l.block_label, l.description, l.reason);
    }
    if (!d.scans.empty()) {
      fmt::print("  Gamma scans: {}; crossing f_tilde = 1: {}; without f_tilde < 1 inside the Gamma window: {}\n",
                 d.scans.size(), crossing, no_f_below_1.size());
      for (const auto* s : no_f_below_1)
        fmt::print("    {}: e_n {:g}, p_tilde {:g}, A_tilde {:.3g} (A2/p {:.3g}): f_tilde = 1 at Gamma = {:.3g}\n",
                   d.blocks[s->block].label, s->e_n, s->p_tilde, s->A_tilde, s->A_tilde * s->A_tilde / s->p_tilde,
                   calibration::scan_coverage(d, *s).Gamma_at_f_tilde_1);
    }
    fmt::print("  total: {} runs, {:.3g} particle-steps, {:.3g} core-hours estimated (shear only, at {:.3g} "
               "particle-steps/s per core); about {} of wall time on {} workers\n",
               d.runs.size(), cost.particle_steps, cost.core_seconds / 3600.0, d.settings.particle_steps_per_s,
               duration_text(cost.core_seconds / std::max(workers, 1)), workers);
    if (status)
      fmt::print("  in {}: {} done, {} failed, {} pending\n", out_, status->done, status->failed, status->pending);
    return 0;
  }

  CLI::App* sub_ = nullptr;
  std::string config_, out_;
  std::optional<int> workers_;
  bool dry_run_ = false, retry_failed_ = false, design_order_ = false, json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_sweep_command(CLI::App& app) { return std::make_unique<SweepCommand>(app); }

}  // namespace vibrheo::app

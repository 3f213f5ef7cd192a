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
#include "vibrheo/calibration/adaptive.hpp"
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
    sub_->add_flag("--rerun-without-profiles", rerun_without_profiles_,
                   "Known rows without a granular-temperature profile do not count as done: measure those runs again "
                   "(their records then carry the profile)");
    sub_->add_option("--engine", engine_,
                     "What shears each run: vibrheo (the embedded engine, default) or lammps (the cell prepared "
                     "here, sheared by LAMMPS in DIR/runs/NAME.lammps/, read back into the same record)");
    sub_->add_option("--lmp", lmp_, "With --engine lammps: the LAMMPS command (default lmp; e.g. \"mpirun -np 4 lmp\")");
    sub_->add_option("--emit-jobs", emit_jobs_,
                     "With --engine lammps: write the pending runs' decks and a job-array script (JOBS/lammps-array.sh) "
                     "into JOBS instead of running LAMMPS; run the sweep again after the jobs to collect them");
    sub_->add_flag("--adaptive", adaptive_,
                   "Adaptive sampling: a coarse start, then each round the runs that most narrow the law's "
                   "parameters, refitting after every round, until --budget runs are done (DIR/adaptive.json)");
    sub_->add_option("--budget", budget_, "With --adaptive: runs of the design done in all (the coarse start included)");
    sub_->add_option("--coarse-levels", coarse_levels_,
                     "With --adaptive: amplitude levels per Gamma-scan family in the coarse start (default 3)");
    sub_->add_option("--replay", replay_,
                     "With --adaptive: take each chosen run's record from this completed sweep folder instead of "
                     "running the DEM (a run it lacks is an error)");
  }

  bool selected() const override { return sub_->parsed(); }

  int run() override {
    auto design = calibration::read_sweep_file(config_);
    design.settings.rerun_without_profiles = rerun_without_profiles_;
    if (workers_ && (*workers_ < 1 || *workers_ > 4096))
      throw InputError("workers", "got " + std::to_string(*workers_) + "; allowed: an integer in [1, 4096]");
    if (!adaptive_) {
      if (budget_) throw InputError("budget", "given without --adaptive; allowed: with --adaptive only");
      if (coarse_levels_) throw InputError("coarse-levels", "given without --adaptive; allowed: with --adaptive only");
      if (replay_) throw InputError("replay", "given without --adaptive; allowed: with --adaptive only");
    }
    if (adaptive_) {
      if (!budget_) throw InputError("budget", "missing; allowed: with --adaptive, an integer >= the coarse start's runs");
      if (*budget_ < 1)
        throw InputError("budget", "got " + std::to_string(*budget_) + "; allowed: an integer >= the coarse start's runs");
      if (coarse_levels_ && (*coarse_levels_ < 2 || *coarse_levels_ > 1000))
        throw InputError("coarse-levels", "got " + std::to_string(*coarse_levels_) + "; allowed: an integer in [2, 1000]");
    }
    if (engine_ != "lammps" && (lmp_ || emit_jobs_))
      throw InputError(lmp_ ? "lmp" : "emit-jobs", "given without --engine lammps; allowed: with --engine lammps only");
    if (adaptive_ && engine_ != "vibrheo")
      throw InputError("engine", "got \"" + engine_ + "\" with --adaptive; allowed: vibrheo (the adaptive loop runs the embedded engine)");
    if (dry_run_) return dry_run(design);
    if (out_.empty()) throw InputError("out", "missing; allowed: a folder for the sweep (created if missing)");
    if (adaptive_) return adaptive(design);

    const bool terminal = ::isatty(2) != 0;
    const auto options = sweep_options(workers_.value_or(0), terminal);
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
                    {"busy", r.busy},        {"emitted", r.emitted},       {"complete", r.share_complete}};
      j["engine"] = options.engine;
      j["sweep"] = {{"runs", st.runs.size()},      {"done", st.done},
                    {"known", st.known},           {"failed", st.failed},
                    {"pending", st.pending},       {"core_seconds", st.core_seconds},
                    {"particle_steps", st.particle_steps}};
      j["status_file"] = status_file;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo sweep: {} -> {}\n", config_, out_);
      fmt::print("  this process{}: {} runs: {} ran ({} resumed from checkpoints), {} skipped (done or failed "
                 "before), {} failed now, {} busy in another process\n",
                 options.share.size > 1 ? fmt::format(" (rank {} of {})", options.share.rank, options.share.size) : "",
                 r.share_total, r.ran, r.resumed, r.skipped, r.failed_now, r.busy);
      fmt::print("  the sweep: {} runs: {} done ({} from known datasets), {} failed, {} pending; {:.3g} core-hours, "
                 "{:.3g} particle-steps\n",
                 st.runs.size(), st.done, st.known, st.failed, st.pending, st.core_seconds / 3600.0, st.particle_steps);
      if (options.engine == "lammps")
        fmt::print("  engine: LAMMPS ({}){}\n", options.lammps_command,
                   r.emitted > 0 ? fmt::format("; {} decks emitted: run {}/lammps-array.sh, then this sweep again",
                                               r.emitted, options.emit_jobs_dir)
                                 : "");
      fmt::print("  status: {}\n", status_file);
      if (failed_mine > 0) fmt::print("  failed runs: see {}/runs/*.failed.json\n", out_);
    }
    return failed_mine > 0 ? 1 : 0;
  }

private:
  calibration::AdaptiveOptions adaptive_options(const calibration::SweepDesign& design, int workers) const {
    calibration::AdaptiveOptions o;
    o.budget = static_cast<std::size_t>(budget_.value_or(0));
    o.batch = static_cast<std::size_t>(std::max(workers, 1));
    o.coarse_levels = static_cast<std::size_t>(coarse_levels_.value_or(3));
    o.sweep_file = design.origin;
    if (!out_.empty()) o.log_path = (std::filesystem::path(out_) / "adaptive.json").string();
    return o;
  }

  static nlohmann::ordered_json widths_json(const calibration::ParameterWidths& w) {
    auto opt = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr); };
    nlohmann::ordered_json j;
    j["mu_s0"] = opt(w.mu_s0);
    auto& s = j["log10_A2_star"] = nlohmann::ordered_json::array();
    for (const auto& g : w.sigmoids) s.push_back({{"p_tilde", g.p_tilde}, {"e_n", g.e_n}, {"width", opt(g.log10_A2_star)}});
    auto& e = j["by_en"] = nlohmann::ordered_json::array();
    for (const auto& r : w.by_en)
      e.push_back({{"e_n", r.e_n}, {"beta", opt(r.beta)}, {"log10_A2_over_p_half", opt(r.log10_A2_over_p_half)}});
    return j;
  }

  static std::string width_text(const std::optional<double>& w, const char* unit = "") {
    return w ? fmt::format("{:.3g}{}", *w, unit) : "n.i.";
  }

  // The options of a plain or adaptive sweep: folder, workers, MPI share, retries, order, and progress and
  // warnings on stderr (progress only on a terminal).
  calibration::SweepOptions sweep_options(int workers, bool terminal) const {
    calibration::SweepOptions options;
    options.out_dir = out_;
    options.workers = workers;
    options.share = calibration::detect_mpi_share();
    options.retry_failed = retry_failed_;
    options.design_order = design_order_;
    options.engine = engine_;
    options.lammps_command = lmp_.value_or("lmp");
    options.emit_jobs_dir = emit_jobs_.value_or("");
    if (terminal) options.progress = [](const calibration::SweepProgress& p) { print_progress(p); };
    options.warn = [terminal](const std::string& message) {
      fmt::print(stderr, "{}warning: {}\n", terminal ? "\r\x1b[K" : "", message);
    };
    return options;
  }

  // `--adaptive`: the loop of calibration/adaptive.hpp on the DEM (or a replay) in DIR.
  int adaptive(const calibration::SweepDesign& design) const {
    const bool terminal = ::isatty(2) != 0;
    auto options = sweep_options(workers_.value_or(calibration::available_cpus()), terminal);
    if (options.share.size > 1)
      throw InputError("adaptive", "started by mpirun (" + options.share.source + " = " +
                                       std::to_string(options.share.size) + " ranks); allowed: one process (the "
                                       "ranks do not communicate, so they cannot share the choice): use --workers");
    auto o = adaptive_options(design, options.workers);
    calibration::validate_adaptive(design, o);  // before DIR is made
    if (terminal)
      o.on_round = [&design](const calibration::AdaptiveRound& r) {
        if (r.kind == "final") return;
        std::string what;
        for (std::size_t k = 0; k < r.runs.size() && k < 4; ++k)
          what += fmt::format(" {}{}", design.runs[r.runs[k]].name,
                              k < r.criterion.size() ? fmt::format(" ({:.3g})", r.criterion[k]) : "");
        if (r.runs.size() > 4) what += " ...";
        fmt::print(stderr, "\r\x1b[Kround {} ({}, {} done): {} runs:{}\n", r.round, r.kind, r.done_before,
                   r.runs.size(), what);
      };
    calibration::SweepFolderSource source(design, options, replay_.value_or(""));
    const auto r = calibration::run_adaptive(design, source, o);
    if (terminal) fmt::print(stderr, "\n");
    const auto st = calibration::scan_status(design, out_);
    const auto& widths = r.rounds.back().widths;
    const std::string stop = r.budget_reached ? "budget reached" : "candidates exhausted";
    if (json_) {
      nlohmann::ordered_json j;
      j["sweep_file"] = config_;
      j["out"] = out_;
      j["adaptive"] = {{"budget", o.budget},
                       {"batch", o.batch},
                       {"coarse_levels", o.coarse_levels},
                       {"replay", replay_ ? nlohmann::ordered_json(*replay_) : nlohmann::ordered_json(nullptr)},
                       {"rounds", r.rounds.size() - 1},
                       {"rounds_this_session", r.rounds_this_session},
                       {"ran", source.ran()},
                       {"failed_now", source.failed_now()},
                       {"busy", source.busy()},
                       {"done", r.done},
                       {"failed", r.failed},
                       {"budget_reached", r.budget_reached},
                       {"exhausted", r.exhausted},
                       {"log", o.log_path},
                       {"notes", r.notes}};
      j["widths"] = widths_json(widths);
      j["sweep"] = {{"runs", st.runs.size()},          {"done", st.done},
                    {"failed", st.failed},             {"pending", st.pending},
                    {"core_seconds", st.core_seconds}, {"particle_steps", st.particle_steps}};
      j["status_file"] = (std::filesystem::path(out_) / "sweep.json").string();
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("vibrheo sweep --adaptive: {} -> {} (budget {}, {} per round{})\n", config_, out_, o.budget, o.batch,
                 replay_ ? ", replayed from " + *replay_ : "");
      fmt::print("  {} rounds ({} this session, {} runs {}); the design's {} runs: {} done, {} failed; {}\n",
                 r.rounds.size() - 1, r.rounds_this_session, source.ran(), replay_ ? "replayed" : "run",
                 design.runs.size(), r.done, r.failed, stop);
      fmt::print("  95 % interval widths: mu_s0 {}\n", width_text(widths.mu_s0));
      for (const auto& g : widths.sigmoids)
        fmt::print("    e_n {:g}, p_tilde {:g}: log10 A*^2 {}\n", g.e_n, g.p_tilde,
                   width_text(g.log10_A2_star, " decades"));
      for (const auto& e : widths.by_en)
        fmt::print("    e_n {:g}: beta {}, log10 A2_over_p_half {}\n", e.e_n, width_text(e.beta),
                   width_text(e.log10_A2_over_p_half, " decades"));
      fmt::print("  (n.i.: not identifiable, or no interval yet)\n");
      for (const auto& n : r.notes) fmt::print("  note: {}\n", n);
      fmt::print("  log: {}; status: {}/sweep.json\n", o.log_path, out_);
      if (!r.chosen_failed.empty()) fmt::print("  failed runs: see {}/runs/*.failed.json\n", out_);
    }
    return r.chosen_failed.empty() ? 0 : 1;
  }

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
    // The state of every run: from DIR's records when there are any, and from the known datasets.
    std::optional<calibration::SweepStatus> status;
    const bool has_runs = !out_.empty() && std::filesystem::is_directory(std::filesystem::path(out_) / "runs");
    if (has_runs || !d.settings.known.empty()) status = calibration::scan_status(d, has_runs ? out_ : "");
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
      if (adaptive_) {
        const auto coarse = calibration::coarse_start(d, adaptive_options(d, workers));
        auto& a = j["adaptive"];
        a["budget"] = *budget_;
        a["coarse_start"] = coarse.size();
        auto& names = a["coarse_runs"] = nlohmann::ordered_json::array();
        for (auto i : coarse) names.push_back(d.runs[i].name);
      }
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
        if (status) {
          const auto& st = status->runs[i];
          runs.back()["state"] = calibration::to_string(st.state);
          runs.back()["known_from"] = st.known_from.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(st.known_from);
          if (!st.known_mismatch.empty()) runs.back()["known_mismatch"] = st.known_mismatch;
        }
      }
      j["known"] = d.settings.known;
      if (status)
        j["status"] = {{"done", status->done},
                       {"known", status->known},
                       {"failed", status->failed},
                       {"pending", status->pending}};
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
                 status ? fmt::format("  {}{}", calibration::to_string(status->runs[i].state),
                                      status->runs[i].known_from.empty() ? "" : " (known)")
                        : "");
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
    for (std::size_t i = 0; status && i < d.runs.size(); ++i)
      if (!status->runs[i].known_mismatch.empty())
        fmt::print("  {}: not taken as known: {}\n", d.runs[i].name, status->runs[i].known_mismatch);
    if (status)
      fmt::print("  in {}{}: {} done ({} from known datasets), {} failed, {} pending\n", has_runs ? out_ : "no folder",
                 d.settings.known.empty() ? "" : " and " + std::to_string(d.settings.known.size()) + " known dataset(s)",
                 status->done, status->known, status->failed, status->pending);
    if (adaptive_) {
      const auto coarse = calibration::coarse_start(d, adaptive_options(d, workers));
      std::size_t unvibrated = 0;
      for (auto i : coarse) unvibrated += !(d.runs[i].config.A_tilde > 0.0);
      fmt::print("  adaptive: coarse start of {} runs ({} unvibrated, {} Gamma-scan points), then rounds of {} up to "
                 "the budget of {} runs\n",
                 coarse.size(), unvibrated, coarse.size() - unvibrated, std::max(workers, 1), *budget_);
      if (static_cast<std::size_t>(*budget_) < coarse.size())
        fmt::print("  adaptive: the budget is below the coarse start: the sweep would refuse it\n");
    }
    return 0;
  }

  CLI::App* sub_ = nullptr;
  std::string config_, out_;
  std::optional<int> workers_;
  std::optional<long long> budget_, coarse_levels_;
  std::optional<std::string> replay_;
  std::string engine_ = "vibrheo";
  std::optional<std::string> lmp_, emit_jobs_;
  bool dry_run_ = false, retry_failed_ = false, design_order_ = false, json_ = false, adaptive_ = false;
  bool rerun_without_profiles_ = false;
};

}  // namespace

std::unique_ptr<Command> make_sweep_command(CLI::App& app) { return std::make_unique<SweepCommand>(app); }

}  // namespace vibrheo::app

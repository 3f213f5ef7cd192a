// `vibrheo fit DATASET.h5 --out law.json [--json]`: the calibrated law from a DEM dataset (calibration/fit.hpp).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "fit_figures_json.hpp"
#include "fit_output.hpp"
#include "fit_temperature.hpp"
#include "vibrheo/calibration/cross_validation.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"

namespace vibrheo::app {
namespace {

using json = nlohmann::ordered_json;

json optional_pair(const std::optional<double>& lo, const std::optional<double>& hi, bool log10_value) {
  if (!lo || !hi) return nullptr;
  return log10_value ? json::array({std::pow(10.0, *lo), std::pow(10.0, *hi)}) : json::array({*lo, *hi});
}

class FitCommand final : public Command {
public:
  explicit FitCommand(CLI::App& app) {
    cmd_ = app.add_subcommand("fit", "Calibrate the vibration-weakening law from a DEM dataset (docs/calibration.md)");
    cmd_->add_option("dataset", dataset_, "Dataset file (HDF5) made by 'vibrheo dataset build'")->required();
    cmd_->add_option("--out", out_, "Law file to write (JSON, the rheology library's format), atomically")->required();
    cmd_->add_option("--bootstrap", bootstrap_, "Bootstrap resamples of the runs (0: none)")->check(CLI::Range(0, 100000));
    cmd_->add_option("--seed", seed_text_, "Seed of the bootstrap (an integer >= 0)");
    cmd_->add_option("--restage", restage_,
                     "Passes after the first that read the sigmoids through the previous joint fit's gates (until they settle)")
        ->check(CLI::Range(0, 20));
    cmd_->add_flag("--no-joint", no_joint_, "Skip the joint fit of the whole law (the staged values are written)");
    cmd_->add_flag("--cross-validate", cross_validate_,
                   "Leave out each Gamma scan (and each unvibrated group) in turn, refit and predict it: the law's "
                   "out-of-sample error, in the law file and the output (one refit per group)");
    cmd_->add_option("--form", form_text_,
                     "The law's form (docs/calibration.md, \"Law forms\"): paper (the default), shifted, shifted-curved, "
                     "full, temperature (the temperature law: docs/calibration.md, \"The temperature law\"), or key=value pairs: gates=multiply|shift, beta=constant|log-linear, mu_s0=constant|pressure, "
                     "rate=independent|fade, f_gate=fixed|by-e_n, onset=Gamma|V2");
    cmd_->add_flag("--anchor-single-pressure", anchor_single_pressure_,
                   "Give every e_n with an identifiable sigmoid an anchor, even at one pressure only (the joint fit "
                   "determines its beta or holds it)");
    cmd_->add_flag("--compare-forms", compare_forms_,
                   "Cross-validate the candidate forms on the same folds and write the best (fewer parameters win a "
                   "tie); implies --cross-validate; --form is then not allowed");
    cmd_->add_flag("--json", json_, "Print the result as one JSON object");
  }

  bool selected() const override { return cmd_->parsed(); }

  int run() override {
    rheology::require_readable_file("dataset", dataset_, "dataset (HDF5, vibrheo dataset build)");
    const calibration::Dataset d = calibration::read_dataset_input("dataset", dataset_);
    const std::string hash = calibration::dataset_hash(d);
    if (d.rows.empty()) throw rheology::InputError("dataset", "'" + dataset_ + "' has no rows");
    if (form_text_ == "temperature") {
      // The temperature law has its own stages: the gated fit's options do not apply.
      const std::pair<const char*, bool> gated_only[] = {{"--bootstrap", bootstrap_ > 0},     {"--restage", restage_ > 0},
                                                         {"--no-joint", no_joint_},           {"--compare-forms", compare_forms_},
                                                         {"--anchor-single-pressure", anchor_single_pressure_}};
      for (const auto& [flag, given] : gated_only)
        if (given) throw rheology::InputError(flag, "not allowed with --form temperature (a gated law's option)");
      return fit_temperature_law(d, {dataset_, hash, out_, cross_validate_, json_});
    }
    calibration::CalibrationOptions o;
    o.joint = !no_joint_;
    o.bootstrap = bootstrap_;
    o.seed = seed();
    o.restage_passes = restage_;
    o.anchor_single_pressure = anchor_single_pressure_;
    if (!form_text_.empty()) o.form = rheology::LawForm::parse(form_text_, "--form");
    if (compare_forms_ && !form_text_.empty())
      throw rheology::InputError("--form", "not allowed with --compare-forms (which chooses the form)");
    std::optional<calibration::FormComparison> comparison;
    if (compare_forms_) {
      comparison = compare(d, o);
      o.form = comparison->scores[comparison->best].form;
    }
    calibration::Calibration c;
    try {
      c = calibration::calibrate(d, o);
    } catch (const std::runtime_error& e) {
      throw rheology::InputError("dataset", std::string(e.what()) + " (" + dataset_ + ")");
    }
    c.law.calibration->dataset = std::filesystem::path(dataset_).filename().string();
    c.law.calibration->dataset_hash = hash;
    c.law.source = "vibrheo fit of " + dataset_ + " (" + hash + ")";
    std::optional<calibration::CrossValidation> cv;
    if (comparison) {
      cv = comparison->scores[comparison->best].cv;
      c.law.calibration->notes.push_back(comparison_note(*comparison));
    } else if (cross_validate_) {
      cv = cross_validation(d, o);
    }
    if (cv) c.law.calibration->cross_validation = cross_validation_record(*cv);
    rheology::write_law_file(out_, c.law);

    if (json_) {
      auto j = result_json(c);
      add_figure_data(j, d, c, o);
      j["law_predictions"] = law_predictions(d, c.law);
      if (cv) add_cross_validation(j, *cv);
      if (comparison) j["forms"] = comparison_json(*comparison);
      fmt::print("{}\n", j.dump(2));
    } else {
      if (comparison) {
        fmt::print("vibrheo fit: law forms, cross-validated on the same {} folds (|d(mu/mu_s0)|):\n",
                   comparison->scores[comparison->best].cv.folds);
        for (std::size_t k = 0; k < comparison->scores.size(); ++k) {
          const auto& sc = comparison->scores[k];
          if (sc.fitted)
            fmt::print("  {} {}: {} parameters, RMS {:.3f}, max {:.3f}{}\n", k == comparison->best ? "*" : " ",
                       sc.form.name(), sc.n_parameters, sc.cv.all.rms, sc.cv.all.max,
                       sc.not_a_default.empty() ? "" : " (not a default: " + sc.not_a_default + ")");
          else
            fmt::print("    {}: not fitted ({})\n", sc.form.name(), sc.why_not);
        }
      }
      fmt::print("vibrheo fit: {} runs, form {}, mu_s0 = {:.4g} (mu(I): {}), {} -> {}\n", c.n_runs, c.law.form.name(),
                 c.law.mu_s0, c.mu_of_I.better.empty() ? "not fitted" : c.mu_of_I.better,
                 c.joint.used ? "joint fit" : "staged fits", out_);
      for (const auto& a : c.law.anchors)
        fmt::print("  e_n = {:.3g}: beta = {:.4g}, A2_over_p_half(p_ref) = {:.4g}\n", a.e_n, a.beta, a.A2_over_p_half);
      for (const auto& n : c.notes) fmt::print("  note: {}\n", n);
      if (cv) {
        fmt::print("  cross-validated |d(mu/mu_s0)|, {} folds ({} failed), {} runs predicted: RMS {:.3f}, max {:.3f}\n",
                   cv->folds, cv->folds_failed, cv->all.n, cv->all.rms, cv->all.max);
        for (const auto& g : cv->by_group)
          fmt::print("    {}: {} runs, RMS {:.3f}, max {:.3f}\n", g.group, g.n, g.rms, g.max);
        for (const auto& n : cv->notes) fmt::print("  note: {}\n", n);
      }
    }
    return 0;
  }

private:
  // Every candidate form cross-validated; progress on a terminal.
  static calibration::FormComparison compare(const calibration::Dataset& d, const calibration::CalibrationOptions& o) {
    calibration::CrossValidationOptions cvo;
    cvo.fit = o;
    std::string current;
    const bool tty = ::isatty(2);
    if (tty)
      cvo.progress = [&current](std::size_t done, std::size_t all) {
        fmt::print(stderr, "\r\x1b[K{}: fold {}/{}", current, done, all);
        if (done == all) fmt::print(stderr, "\n");
        std::fflush(stderr);
      };
    auto on_form = [&current, tty](std::size_t k, std::size_t n, const std::string& name) {
      current = "form " + std::to_string(k + 1) + "/" + std::to_string(n) + " (" + name + ")";
      if (tty) fmt::print(stderr, "\r\x1b[K{}\n", current);
    };
    return calibration::compare_forms(d, calibration::candidate_forms(), cvo, on_form);
  }

  static std::string comparison_note(const calibration::FormComparison& fc) {
    std::string n = "form chosen by cross-validated RMS |d(mu/mu_s0)| on the same folds (fewer parameters win within " +
                    rheology::format_short(fc.tie) + "):";
    for (std::size_t k = 0; k < fc.scores.size(); ++k) {
      const auto& sc = fc.scores[k];
      n += std::string(k ? ";" : "") + " " + sc.form.name() +
           (sc.fitted ? " " + std::to_string(sc.n_parameters) + " parameters, RMS " + fmt::format("{:.3f}", sc.cv.all.rms) +
                            ", max " + fmt::format("{:.3f}", sc.cv.all.max)
                      : " not fitted") +
           (k == fc.best ? " (chosen)" : "") + (sc.not_a_default.empty() ? "" : " (not a default: " + sc.not_a_default + ")");
    }
    return n;
  }

  static json comparison_json(const calibration::FormComparison& fc) {
    json forms = json::array();
    for (std::size_t k = 0; k < fc.scores.size(); ++k) {
      const auto& sc = fc.scores[k];
      json groups = json::array();
      for (const auto& g : sc.cv.by_group) groups.push_back({{"group", g.group}, {"n", g.n}, {"rms", g.rms}, {"max", g.max}});
      json preds = json::array();
      for (const auto& p : sc.cv.predictions)
        preds.push_back({{"name", p.name}, {"e_n", p.e_n}, {"p_tilde", p.p_tilde}, {"measured", p.measured},
                         {"predicted", p.predicted}, {"stderr", p.stderr_}});
      forms.push_back({{"form", sc.form.name()},
                       {"chosen", k == fc.best},
                       {"fitted", sc.fitted},
                       {"why_not", sc.why_not},
                       {"not_a_default", sc.not_a_default},
                       {"n_parameters", sc.n_parameters},
                       {"cv_rms", sc.cv.all.rms},
                       {"cv_max", sc.cv.all.max},
                       {"cv_n", sc.cv.all.n},
                       {"cv_folds_failed", sc.cv.folds_failed},
                       {"cv_by_group", groups},
                       {"cv_predictions", preds}});
    }
    return forms;
  }

  // The fitted law at every run's state (mu/mu_s0, the law's mu_s0), beside the measured value: for the figures.
  static json law_predictions(const calibration::Dataset& d, const rheology::VibrationLawParameters& P) {
    const rheology::VibrationLaw law(P);
    json out = json::array();
    for (const auto& r : d.rows) {
      const auto p = calibration::law_prediction(r, law);
      out.push_back({{"name", p.name}, {"e_n", p.e_n}, {"p_tilde", p.p_tilde}, {"A2_over_p", p.A2_over_p},
                     {"Gamma", p.Gamma}, {"f_tilde", p.f_tilde}, {"I", p.I}, {"measured", p.measured},
                     {"stderr", p.stderr_}, {"predicted", p.predicted}});
    }
    return out;
  }

  // Leave-one-group-out with the fit's own options; progress on a terminal.
  static calibration::CrossValidation cross_validation(const calibration::Dataset& d,
                                                       const calibration::CalibrationOptions& o) {
    calibration::CrossValidationOptions cvo;
    cvo.fit = o;
    cvo.progress = fold_progress();
    return calibration::cross_validate(d, cvo);
  }

  json result_json(const calibration::Calibration& c) const {
    const auto& P = c.law;
    const bool joint = c.joint.used;
    json j;
    j["dataset"] = dataset_;
    j["dataset_hash"] = P.calibration->dataset_hash;
    j["n_runs"] = c.n_runs;
    j["law_file"] = out_;
    j["values_from"] = joint ? "joint" : "staged";
    j["form"] = P.form.name();
    j["mu_s0"] = P.mu_s0;
    for (const auto& u : P.calibration->parameters)
      if (u.name == "mu_s0") j["mu_s0_ci"] = u.ci95 ? json::array({u.ci95->lo, u.ci95->hi}) : json(nullptr);
    j["p_tilde_ref"] = P.p_tilde_ref;
    // Stage (b)'s normalisers: the unvibrated static friction of each (p_tilde, e_n) at the scans' I (the
    // law's single mu_s0 above is stage (a)'s, or the joint fit's).
    json by_group = json::array();
    for (const auto& g : c.mu_s0_by_group)
      by_group.push_back({{"p_tilde", g.p_tilde}, {"e_n", g.e_n}, {"I", g.I}, {"mu_s0", g.mu_s0},
                          {"stderr", g.stderr_}, {"n", g.n}});
    j["mu_s0_by_group"] = by_group;
    json by_en = json::array();
    for (std::size_t i = 0; i < P.anchors.size(); ++i) {
      const auto& a = P.anchors[i];
      json e;
      e["en"] = a.e_n;
      e["beta"] = a.beta;
      e["beta_ci"] = nullptr;
      e["C"] = a.A2_over_p_half * std::pow(P.p_tilde_ref, 1.0 - a.beta);
      e["C_ci"] = nullptr;
      e["A2_over_p_half"] = a.A2_over_p_half;
      e["A2_over_p_half_ci"] = nullptr;
      if (P.form.beta == rheology::LawForm::Beta::log_linear) e["beta_slope"] = a.beta_slope;
      const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
      for (const auto& u : P.calibration->parameters) {
        if (u.name == key + ".beta" && u.ci95) e["beta_ci"] = json::array({u.ci95->lo, u.ci95->hi});
        if (u.name == key + ".A2_over_p_half" && u.ci95) e["A2_over_p_half_ci"] = json::array({u.ci95->lo, u.ci95->hi});
      }
      if (!joint)  // the staged fit (c) gives C's interval directly
        for (const auto& r : c.by_en)
          if (std::abs(r.e_n - a.e_n) < 1e-9) {
            e["C_ci"] = optional_pair(r.log10_C_lo, r.log10_C_hi, true);
            e["n_pressures"] = r.n_pressures;
          }
      by_en.push_back(e);
    }
    j["by_en"] = by_en;
    if (P.form.onset == rheology::LawForm::Onset::V2)
      j["gates"] = {{"V2_on", P.V2_on}, {"V2_full", P.V2_full}};
    else
      j["gates"] = {{"Gamma_on", P.Gamma_on}, {"Gamma_full", P.Gamma_full}};
    j["gates"]["f_tilde_full"] = P.f_tilde_full;
    j["gates"]["f_tilde_off"] = P.f_tilde_off;
    if (P.form.f_gate == rheology::LawForm::FrequencyGate::by_e_n) j["gates"]["f_tilde_e_n_slope"] = P.f_tilde_e_n_slope;
    if (P.form.gates == rheology::LawForm::Gates::shift) {
      j["gates"]["Gamma_shift"] = P.Gamma_shift;
      j["gates"]["f_tilde_shift"] = P.f_tilde_shift;
    }
    if (P.form.mu_s0 == rheology::LawForm::StaticFriction::pressure)
      j["mu_s0_pressure"] = {{"p_tilde_c", P.mu_s0_p_tilde_c}, {"exponent", P.mu_s0_exponent}};
    if (P.form.rate == rheology::LawForm::RateCoupling::fade)
      j["rate_fade"] = {{"I_fade", P.I_fade}, {"exponent", P.fade_exponent}};
    json mu_i;
    mu_i["n"] = c.mu_of_I.n;
    mu_i["better"] = c.mu_of_I.better;
    if (c.mu_of_I.power) mu_i["power"] = fit_json(*c.mu_of_I.power);
    if (c.mu_of_I.jfp) mu_i["jfp"] = fit_json(*c.mu_of_I.jfp);
    j["mu_of_I"] = mu_i;
    json staged = json::array();
    for (const auto& r : c.by_en)
      staged.push_back({{"en", r.e_n},
                        {"n_pressures", r.n_pressures},
                        {"identifiable", r.identifiable},
                        {"beta", r.identifiable ? json(r.beta) : json(nullptr)},
                        {"beta_ci", optional_pair(r.beta_lo, r.beta_hi, false)},
                        {"C", r.identifiable ? json(std::pow(10.0, r.log10_C)) : json(nullptr)},
                        {"C_ci", optional_pair(r.log10_C_lo, r.log10_C_hi, true)},
                        {"A2_over_p_half", r.identifiable ? json(std::pow(10.0, r.log10_h)) : json(nullptr)},
                        {"A2_over_p_half_ci", optional_pair(r.log10_h_lo, r.log10_h_hi, true)}});
    j["staged_by_en"] = staged;
    json sig = json::array();
    for (const auto& s : c.sigmoids) {
      const auto& e = s.fit.parameters[0];
      sig.push_back({{"p_tilde", s.p_tilde},
                     {"en", s.e_n},
                     {"n_scans", s.n},
                     {"identifiable", s.identifiable},
                     {"A_star_squared", s.identifiable ? json(std::pow(10.0, e.value)) : json(nullptr)},
                     {"A_star_squared_ci", s.identifiable ? optional_pair(e.ci_lo, e.ci_hi, true) : json(nullptr)}});
    }
    j["sigmoids"] = sig;
    if (c.joint.fit) {
      j["joint"] = fit_json(*c.joint.fit);
      j["joint"]["used"] = c.joint.used;
      j["joint"]["why_not"] = c.joint.why_not;
      j["joint"]["held"] = c.joint.held;
      j["joint"]["global_checked"] = c.joint.fit->global_checked;
      j["joint"]["global_found_lower"] = c.joint.fit->global_found_lower;
      j["joint"]["global_rss"] = c.joint.fit->global_rss;
    }
    json boot = json::array();
    for (const auto& b : c.bootstrap) boot.push_back({{"name", b.name}, {"n", b.n}, {"ci95", {b.lo, b.hi}}});
    j["bootstrap"] = boot;
    j["skipped_scans"] = c.skipped_scans;
    j["notes"] = c.notes;
    return j;
  }

  CLI::App* cmd_ = nullptr;
  std::string dataset_, out_, form_text_;
  bool anchor_single_pressure_ = false, compare_forms_ = false;
  std::size_t bootstrap_ = 0;
  std::string seed_text_ = "1";
  // --seed as an unsigned integer: CLI11 would wrap "-1" to 2^64 - 1.
  std::uint64_t seed() const {
    std::uint64_t v = 0;
    const char* end = seed_text_.data() + seed_text_.size();
    const auto [ptr, ec] = std::from_chars(seed_text_.data(), end, v);
    if (ec != std::errc() || ptr != end)
      throw rheology::InputError("seed", "got '" + seed_text_ + "'; allowed: an integer in [0, 2^64 - 1]");
    return v;
  }
  unsigned int restage_ = 0;
  bool cross_validate_ = false;
  bool no_joint_ = false;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_fit_command(CLI::App& app) { return std::make_unique<FitCommand>(app); }

}  // namespace vibrheo::app

#include "vibrheo/calibration/cross_validation.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>
#include <cmath>
#include <map>
#include <stdexcept>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::calibration {

namespace {

std::string short_number(double v) { return rheology::format_short(v); }

}  // namespace

std::string cross_validation_group(const DatasetRow& row) {
  if (!(row.A_tilde > 0.0))
    return "unvibrated e_n " + short_number(row.e_n) + ", p_tilde " + short_number(row.p_tilde);
  return "scan e_n " + short_number(row.e_n) + ", p_tilde " + short_number(row.p_tilde) + ", A_tilde " +
         short_number(row.A_tilde) + ", I " + short_number(row.I_target) + ", seed " + std::to_string(row.seed);
}

CrossValidationError cross_validation_error(const std::string& group,
                                            const std::vector<const CrossValidationPrediction*>& predictions) {
  CrossValidationError e;
  e.group = group;
  e.n = predictions.size();
  double sum2 = 0.0;
  for (const auto* p : predictions) {
    const double d = std::abs(p->predicted - p->measured);
    sum2 += d * d;
    e.max = std::max(e.max, d);
  }
  if (e.n > 0) e.rms = std::sqrt(sum2 / static_cast<double>(e.n));
  return e;
}

CrossValidationPrediction run_prediction(const DatasetRow& r, double mu_predicted, double mu_s0) {
  CrossValidationPrediction p;
  p.name = r.name;
  p.e_n = r.e_n;
  p.p_tilde = r.p_tilde;
  p.A2_over_p = r.A2_over_p;
  p.Gamma = r.Gamma;
  p.f_tilde = r.f_tilde;
  p.I = inertial_number(r);
  p.measured = r.mu / mu_s0;
  p.predicted = mu_predicted / mu_s0;
  p.stderr_ = r.mu_stderr / mu_s0;
  return p;
}

CrossValidationPrediction law_prediction(const DatasetRow& r, const rheology::VibrationLaw& law) {
  const double mu = law.mu(inertial_number(r), {r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n}).value;
  return run_prediction(r, mu, law.parameters().mu_s0);
}

CrossValidation leave_groups_out(const Dataset& dataset, const RefitAndPredict& refit_and_predict,
                                 const std::function<void(std::size_t, std::size_t)>& progress, std::size_t threads_wanted) {
  // The folds: one per group, in the order of the groups' names.
  std::map<std::string, std::vector<std::size_t>> folds;
  for (std::size_t i = 0; i < dataset.rows.size(); ++i) folds[cross_validation_group(dataset.rows[i])].push_back(i);
  if (folds.size() < 2)
    throw std::runtime_error("cross-validation: the dataset has " + std::to_string(folds.size()) +
                             " group(s) of runs; leaving one out needs at least 2");
  CrossValidation cv;
  cv.folds = folds.size();
  // Each fold's refit and predictions, made on `threads` threads (the folds are independent), kept in fold order
  // so that the result does not depend on the thread count.
  struct FoldResult {
    std::vector<CrossValidationPrediction> predictions;
    std::optional<std::string> failure;
  };
  std::vector<const std::pair<const std::string, std::vector<std::size_t>>*> order;
  for (const auto& f : folds) order.push_back(&f);
  std::vector<FoldResult> results(order.size());
  auto run_fold = [&](std::size_t k) {
    const auto& [group, rows] = *order[k];
    Dataset train;
    train.source = dataset.source;
    train.code_version = dataset.code_version;
    std::vector<bool> out(dataset.rows.size(), false);
    for (auto i : rows) out[i] = true;
    for (std::size_t i = 0; i < dataset.rows.size(); ++i)
      if (!out[i]) train.rows.push_back(dataset.rows[i]);
    std::vector<const DatasetRow*> left_out;
    for (auto i : rows) left_out.push_back(&dataset.rows[i]);
    try {
      results[k].predictions = refit_and_predict(train, left_out);
      for (auto& p : results[k].predictions) p.group = group;
    } catch (const std::exception& e) {
      results[k].failure = "fold '" + group + "' (" + std::to_string(rows.size()) + " runs): the refit failed (" +
                           e.what() + "); its runs are not predicted";
    }
  };
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < order.size();) {
      run_fold(k);
      const std::size_t d = done.fetch_add(1) + 1;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, order.size());
      }
    }
  };
  const std::size_t threads =
      std::clamp<std::size_t>(threads_wanted ? threads_wanted : std::thread::hardware_concurrency(), 1, order.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& r : results) {
    if (r.failure) {
      ++cv.folds_failed;
      cv.notes.push_back(*r.failure);
    }
    for (auto& p : r.predictions) cv.predictions.push_back(std::move(p));
  }
  // The errors: all, per e_n, per p_tilde.
  std::vector<const CrossValidationPrediction*> all;
  std::map<double, std::vector<const CrossValidationPrediction*>> by_en, by_p;
  for (const auto& p : cv.predictions) {
    all.push_back(&p);
    by_en[p.e_n].push_back(&p);
    by_p[p.p_tilde].push_back(&p);
  }
  cv.all = cross_validation_error("all", all);
  for (const auto& [e, v] : by_en) cv.by_group.push_back(cross_validation_error("e_n " + short_number(e), v));
  for (const auto& [p, v] : by_p) cv.by_group.push_back(cross_validation_error("p_tilde " + short_number(p), v));
  return cv;
}

CrossValidation cross_validate(const Dataset& dataset, const CrossValidationOptions& options) {
  CalibrationOptions fit = options.fit;
  fit.bootstrap = 0;
  fit.note = nullptr;
  auto refit_and_predict = [&fit](const Dataset& train, const std::vector<const DatasetRow*>& left_out) {
    const rheology::VibrationLaw law(calibrate(train, fit).law);
    std::vector<CrossValidationPrediction> out;
    for (const auto* row : left_out) out.push_back(law_prediction(*row, law));
    return out;
  };
  return leave_groups_out(dataset, refit_and_predict, options.progress, options.threads);
}

std::vector<rheology::LawForm> candidate_forms() {
  using rheology::LawForm;
  std::vector<LawForm> forms;
  for (const char* name : {"paper", "gates=shift", "mu_s0=pressure", "gates=shift,mu_s0=pressure",
                           "gates=shift,beta=log-linear,mu_s0=pressure",
                           "gates=shift,beta=log-linear,mu_s0=pressure,rate=fade", "mu_s0=pressure,f_gate=by-e_n",
                           "mu_s0=pressure,f_gate=by-e_n,onset=V2"})
    forms.push_back(LawForm::parse(name));
  return forms;
}

std::string default_refusal(const rheology::LawForm& form) {
  if (form.onset == rheology::LawForm::Onset::V2)
    return "its onset gate is in V2 = Gamma A_tilde, not in Gamma: at a field scene's amplitudes (A_tilde 1e3 - 1e5, the "
           "DEM's at most 1) it weakens at Gamma ~ 1e-3, where the paper's law has no weakening below Gamma ~ 0.1";
  return {};
}

FormComparison compare_forms(const Dataset& dataset, const std::vector<rheology::LawForm>& forms,
                             const CrossValidationOptions& options,
                             const std::function<void(std::size_t, std::size_t, const std::string&)>& on_form) {
  FormComparison out;
  out.tie = form_tie_rms;
  for (std::size_t k = 0; k < forms.size(); ++k) {
    if (on_form) on_form(k, forms.size(), forms[k].name());
    CrossValidationOptions o = options;
    o.fit.form = forms[k];
    o.fit.bootstrap = 0;
    o.fit.note = nullptr;
    FormScore score;
    score.form = forms[k];
    score.not_a_default = default_refusal(forms[k]);
    try {
      const Calibration c = calibrate(dataset, o.fit);
      score.fitted = c.joint.used;
      if (!c.joint.used) score.why_not = "its joint fit was not used: " + c.joint.why_not;
      if (c.joint.fit)
        for (const auto& e : c.joint.fit->parameters) score.n_parameters += e.held ? 0 : 1;
      score.cv = cross_validate(dataset, o);
    } catch (const std::exception& e) {
      score.fitted = false;
      score.why_not = e.what();
    }
    out.scores.push_back(std::move(score));
  }
  out.best = choose_form(out.scores, out.tie);
  return out;
}

std::size_t choose_form(const std::vector<FormScore>& scores, double tie) {
  // Walk the fitted forms that may be a default from the fewest parameters up; a form replaces the current best
  // only when its RMS is lower by more than the tie.
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < scores.size(); ++k)
    if (scores[k].fitted && scores[k].cv.all.n > 0 && scores[k].not_a_default.empty()) order.push_back(k);
  if (order.empty())
    throw std::runtime_error("compare forms: no form that may be a default could be fitted and cross-validated");
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a].n_parameters < scores[b].n_parameters; });
  std::size_t best = order.front();
  for (std::size_t k : order)
    if (scores[k].cv.all.rms < scores[best].cv.all.rms - tie) best = k;
  return best;
}

}  // namespace vibrheo::calibration

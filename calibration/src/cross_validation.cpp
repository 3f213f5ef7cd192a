#include "vibrheo/calibration/cross_validation.hpp"

#include <algorithm>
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

CrossValidation cross_validate(const Dataset& dataset, const CrossValidationOptions& options) {
  // The folds: one per group, in the order of the groups' names.
  std::map<std::string, std::vector<std::size_t>> folds;
  for (std::size_t i = 0; i < dataset.rows.size(); ++i) folds[cross_validation_group(dataset.rows[i])].push_back(i);
  if (folds.size() < 2)
    throw std::runtime_error("cross-validation: the dataset has " + std::to_string(folds.size()) +
                             " group(s) of runs; leaving one out needs at least 2");
  CalibrationOptions fit = options.fit;
  fit.bootstrap = 0;
  fit.note = nullptr;
  CrossValidation cv;
  cv.folds = folds.size();
  std::size_t done = 0;
  for (const auto& [group, rows] : folds) {
    // Refit without the group.
    Dataset train;
    train.source = dataset.source;
    train.code_version = dataset.code_version;
    std::vector<bool> out(dataset.rows.size(), false);
    for (auto i : rows) out[i] = true;
    for (std::size_t i = 0; i < dataset.rows.size(); ++i)
      if (!out[i]) train.rows.push_back(dataset.rows[i]);
    try {
      const auto c = calibrate(train, fit);
      const rheology::VibrationLaw law(c.law);
      const double mu_s0 = c.law.mu_s0;
      for (auto i : rows) {
        const auto& r = dataset.rows[i];
        const rheology::VibrationState st{r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n};
        CrossValidationPrediction p;
        p.name = r.name;
        p.group = group;
        p.e_n = r.e_n;
        p.p_tilde = r.p_tilde;
        p.A2_over_p = r.A2_over_p;
        p.Gamma = r.Gamma;
        p.f_tilde = r.f_tilde;
        p.I = inertial_number(r);
        p.measured = r.mu / mu_s0;
        p.predicted = law.mu(p.I, st).value / mu_s0;
        p.stderr_ = r.mu_stderr / mu_s0;
        cv.predictions.push_back(p);
      }
    } catch (const std::exception& e) {
      ++cv.folds_failed;
      cv.notes.push_back("fold '" + group + "' (" + std::to_string(rows.size()) + " runs): the refit failed (" +
                         e.what() + "); its runs are not predicted");
    }
    if (options.progress) options.progress(++done, folds.size());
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

}  // namespace vibrheo::calibration

#include "fit_output.hpp"

#include <unistd.h>

#include <cstdio>
#include <fmt/core.h>

namespace vibrheo::app {

namespace {
using json = nlohmann::ordered_json;

json estimate_json(const calibration::ParameterEstimate& e) {
  if (e.held) return {{"identifiable", false}, {"held", true}, {"value", e.value}};
  if (!e.identifiable) return {{"identifiable", false}};
  json ci = nullptr;
  if (e.ci_lo && e.ci_hi) ci = json::array({*e.ci_lo, *e.ci_hi});
  return {{"value", e.value}, {"ci95", ci}, {"at_bound", e.at_bound}};
}
}  // namespace

json fit_json(const calibration::LeastSquaresResult& f) {
  json pars = json::object();
  for (const auto& e : f.parameters) pars[e.name] = estimate_json(e);
  return {{"parameters", pars}, {"rss", f.rss}, {"n", f.n}, {"aic", f.aic}, {"algorithm", f.algorithm}};
}

rheology::CrossValidationRecord cross_validation_record(const calibration::CrossValidation& cv) {
  auto group = [](const calibration::CrossValidationError& e) {
    return rheology::CrossValidationRecord::Group{e.group, static_cast<long long>(e.n), e.rms, e.max};
  };
  rheology::CrossValidationRecord r;
  r.method = "leave one Gamma scan (or one unvibrated (e_n, p_tilde) group) out, refit, predict; |d(mu/mu_s0)|";
  r.folds = static_cast<long long>(cv.folds);
  r.folds_failed = static_cast<long long>(cv.folds_failed);
  r.all = group(cv.all);
  for (const auto& g : cv.by_group) r.by_group.push_back(group(g));
  return r;
}

void add_cross_validation(json& j, const calibration::CrossValidation& cv) {
  j["cv_rms"] = cv.all.rms;
  j["cv_max"] = cv.all.max;
  j["cv_n"] = cv.all.n;
  j["cv_folds"] = cv.folds;
  j["cv_folds_failed"] = cv.folds_failed;
  json groups = json::array();
  for (const auto& g : cv.by_group) groups.push_back({{"group", g.group}, {"n", g.n}, {"rms", g.rms}, {"max", g.max}});
  j["cv_by_group"] = groups;
  json preds = json::array();
  for (const auto& p : cv.predictions)
    preds.push_back({{"name", p.name},         {"group", p.group},         {"e_n", p.e_n},
                     {"p_tilde", p.p_tilde},   {"A2_over_p", p.A2_over_p}, {"Gamma", p.Gamma},
                     {"f_tilde", p.f_tilde},   {"I", p.I},                 {"measured", p.measured},
                     {"predicted", p.predicted}, {"stderr", p.stderr_}});
  j["cv_predictions"] = preds;
  j["cv_notes"] = cv.notes;
}

std::function<void(std::size_t, std::size_t)> fold_progress() {
  if (!::isatty(2)) return {};
  return [](std::size_t done, std::size_t all) {
    fmt::print(stderr, "\r\x1b[Kcross-validation: fold {}/{}", done, all);
    if (done == all) fmt::print(stderr, "\n");
    std::fflush(stderr);
  };
}

}  // namespace vibrheo::app

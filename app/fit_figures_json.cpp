#include "fit_figures_json.hpp"

#include "vibrheo/calibration/fit_figures.hpp"

namespace vibrheo::app {
namespace {

using json = nlohmann::ordered_json;

json curve_json(const calibration::Curve& c, const char* x, const char* y) {
  if (c.x.empty()) return nullptr;
  return {{x, c.x}, {y, c.y}};
}

json optional_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

void add_stage_b(json& j, const calibration::Calibration& c, const calibration::CalibrationOptions& o) {
  json s;
  s["mu_s0"] = c.mu_s0;  // stage (a)'s, the normaliser of a run whose group has no unvibrated run
  s["Gamma_window"] = {o.Gamma_window_lo, o.Gamma_window_hi};
  s["f_tilde_max"] = o.f_tilde_max;
  s["mu_s0_by_group"] = o.mu_s0_by_group;
  s["min_readable_opening"] = calibration::min_readable_opening;
  if (c.stage_b_gates)
    s["gates"] = {{"Gamma_on", c.stage_b_gates->Gamma_on}, {"Gamma_full", c.stage_b_gates->Gamma_full},
                  {"f_tilde_full", c.stage_b_gates->f_tilde_full}, {"f_tilde_off", c.stage_b_gates->f_tilde_off}};
  else
    s["gates"] = nullptr;
  j["stage_b"] = s;
  j["rate_part"] = {{"form", c.rate.form}, {"b", c.rate.b}, {"a", c.rate.a}, {"mu_2", c.rate.mu_2}, {"I_0", c.rate.I_0}};
}

void add_runs_and_minima(json& j, const calibration::Dataset& d, const calibration::Calibration& c) {
  json runs = json::array();
  for (const auto& r : calibration::run_static_parts(d, c))
    runs.push_back({{"name", r.name}, {"scan", r.scan.empty() ? json(nullptr) : json(r.scan)}, {"mu_s", r.mu_s},
                    {"mu_s0", r.mu_s0}, {"own_mu_s0", r.own_mu_s0}});
  j["runs"] = runs;
  const auto readings = calibration::minimum_readings(c);
  json minima = json::array();
  for (std::size_t i = 0; i < c.minima.size(); ++i) {
    const auto& m = c.minima[i];
    minima.push_back({{"run", m.run},
                      {"p_tilde", m.p_tilde},
                      {"e_n", m.e_n},
                      {"A_tilde", m.A_tilde},
                      {"A2_over_p", m.A_tilde * m.A_tilde / m.p_tilde},
                      {"Gamma", m.Gamma},
                      {"f_tilde", m.f_tilde},
                      {"I", m.I},
                      {"mu_min", m.mu_min},
                      {"stderr", m.stderr_},
                      {"mu_s0", m.mu_s0 > 0.0 ? m.mu_s0 : c.mu_s0},
                      {"own_mu_s0", m.own_mu_s0},
                      {"open", m.open},
                      {"ratio", readings[i].ratio},
                      {"ratio_stderr", readings[i].ratio_stderr},
                      {"S_read", optional_json(readings[i].S)},
                      {"S_read_stderr", optional_json(readings[i].S_stderr)},
                      {"model", optional_json(readings[i].model)}});
  }
  j["minima"] = minima;
}

void add_curves(json& j, const calibration::Dataset& d, const calibration::Calibration& c) {
  for (const char* form : {"power", "jfp"})
    if (j["mu_of_I"].contains(form)) j["mu_of_I"][form]["curve"] = curve_json(calibration::mu_of_I_curve(d, c, form), "I", "mu");
  const auto sigmoids = calibration::sigmoid_drawings(c);
  for (std::size_t k = 0; k < sigmoids.size(); ++k) {
    j["sigmoids"][k]["mu_s0"] = optional_json(sigmoids[k].mu_s0);
    j["sigmoids"][k]["curve"] = curve_json(sigmoids[k].S, "A_tilde_squared", "S");
  }
  const auto lines = calibration::restitution_curves(c);
  for (std::size_t k = 0; k < lines.size(); ++k)
    j["staged_by_en"][k]["curve"] = curve_json(lines[k], "p_tilde", "A_star_squared");
}

// Where each half point's sigmoid falls to 0.1, beside it (the paper's "falls to ~0").
void add_tenth_points(json& j) {
  auto tenth = [](const json& v) { return v.is_number() ? json(calibration::sigmoid_point(v.get<double>(), 0.1)) : json(nullptr); };
  for (const char* list : {"by_en", "staged_by_en"})
    for (auto& e : j[list]) {
      e["A2_over_p_tenth"] = tenth(e["A2_over_p_half"]);
      const auto& ci = e["A2_over_p_half_ci"];
      e["A2_over_p_tenth_ci"] = ci.is_array() ? json::array({tenth(ci[0]), tenth(ci[1])}) : json(nullptr);
    }
  j["sigmoid_tenth_over_half"] = calibration::sigmoid_point(1.0, 0.1);
}

}  // namespace

void add_figure_data(json& j, const calibration::Dataset& d, const calibration::Calibration& c,
                     const calibration::CalibrationOptions& o) {
  add_stage_b(j, c, o);
  add_runs_and_minima(j, d, c);
  add_curves(j, d, c);
  add_tenth_points(j);
  json betas = json::array();
  for (const auto& b : calibration::local_betas(c.sigmoids))
    betas.push_back({{"e_n", b.e_n}, {"p_tilde_lo", b.p_tilde_lo}, {"p_tilde_hi", b.p_tilde_hi}, {"beta", b.beta},
                     {"ci95", {b.lo, b.hi}}});
  j["local_betas"] = betas;
}

}  // namespace vibrheo::app

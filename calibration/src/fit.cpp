#include "vibrheo/calibration/fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

#include "group_key.hpp"
#include "vibrheo/calibration/fit_figures.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/order_statistics.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

namespace {

using rheology::ParameterUncertainty;
using rheology::Range;

double weight_sigma(const DatasetRow& r, double floor) { return std::max(r.mu_stderr, floor); }

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

// The value of c . x over a fit's parameters and its 95 % interval (Student-t, n - p dof).
struct Combination {
  double value = 0.0;
  std::optional<double> lo, hi;
};
Combination combine(const LeastSquaresResult& f, const std::vector<std::pair<std::size_t, double>>& c,
                    double offset = 0.0) {
  Combination out;
  out.value = offset;
  double var = 0.0;
  // With n = p an interval exists only when the fit took its errors as known (its parameters have one).
  const bool known = f.n <= f.p && !f.parameters.empty() && f.parameters[0].ci_lo.has_value();
  bool ok = f.n > f.p || known;
  for (const auto& [i, ci] : c) {
    out.value += ci * f.parameters[i].value;
    ok = ok && f.parameters[i].identifiable;
    for (const auto& [k, ck] : c) var += ci * ck * f.covariance[i][k];
  }
  if (ok) {
    const double q = known ? 1.959963984540054 : student_t_quantile(0.975, static_cast<double>(f.n - f.p));
    const double half = q * std::sqrt(std::max(var, 0.0));
    out.lo = out.value - half;
    out.hi = out.value + half;
  }
  return out;
}

rheology::VibrationLawParameters gate_law_parameters(const GateParameters& g) {
  auto P = rheology::VibrationLawParameters::paper_figures();
  P.Gamma_on = g.Gamma_on;
  P.Gamma_full = g.Gamma_full;
  P.f_tilde_full = g.f_tilde_full;
  P.f_tilde_off = g.f_tilde_off;
  return P;
}

// Whether a run belongs to a group normaliser's (p_tilde, e_n, I), with the keys of stage (b).
bool same_group(const GroupMuS0& g, const DatasetRow& r) {
  return design_I(r) > 0.0 && pressure_group_key(g.p_tilde, g.e_n) == pressure_group_key(r.p_tilde, r.e_n) &&
         decade_key(g.I) == decade_key(design_I(r));
}

double rate_value(const StagedFit& s, double I) { return rate_part(s.rate, s.mu_s0, I); }

}  // namespace

double design_I(const DatasetRow& r) { return r.I_target > 0.0 ? r.I_target : r.I; }

bool is_unvibrated(const DatasetRow& r) {
  return r.vibration_input == "none" || (r.Gamma <= 0.0 && r.A_tilde <= 0.0);
}

const GroupMuS0* group_normaliser(const std::vector<GroupMuS0>& groups, const DatasetRow& row) {
  for (const auto& g : groups)
    if (same_group(g, row)) return &g;
  return nullptr;
}

double rate_part(const rheology::RatePart& rate, double mu_s0, double I) {
  if (rate.form == "power") return rate.b * std::pow(std::max(I, 0.0), rate.a);
  return (rate.mu_2 - mu_s0) * I / (rate.I_0 + I);
}

StagedFit fit_staged(const std::vector<DatasetRow>& rows, const CalibrationOptions& o) {
  StagedFit s;
  std::vector<DatasetRow> unvibrated;
  for (const auto& r : rows)
    if (is_unvibrated(r)) unvibrated.push_back(r);
  if (unvibrated.empty()) throw std::runtime_error("fit: the dataset has no unvibrated run (vibration_input = \"none\"): mu_s0 needs one");
  s.mu_of_I = fit_mu_of_I(unvibrated, o.min_stderr, o.mu_of_I_group_offsets);
  if (!s.mu_of_I.note.empty()) s.notes.push_back(s.mu_of_I.note);
  if (s.mu_of_I.better == "power") {
    const auto& f = *s.mu_of_I.power;
    s.mu_s0 = f.value("mu_s");
    s.rate = {"power", f.value("b"), f.value("a"), 0.0, 1.0};
  } else if (s.mu_of_I.better == "jfp") {
    const auto& f = *s.mu_of_I.jfp;
    s.mu_s0 = f.value("mu_s");
    s.rate = {"jfp", 0.0, 1.0, f.value("mu_2"), std::pow(10.0, f.value("log10_I_0"))};
  } else {
    double sw = 0.0, swy = 0.0;
    for (const auto& r : unvibrated) {
      const double w = 1.0 / std::pow(weight_sigma(r, o.min_stderr), 2);
      sw += w;
      swy += w * r.mu;
    }
    s.mu_s0 = swy / sw;
    s.rate = {"power", 0.0, 1.0, 0.0, 1.0};
    s.notes.push_back("fewer than 4 unvibrated runs: mu_s0 is their weighted mean mu, the rate part is zero");
  }

  // (b) mu_min per Gamma scan, then the sigmoid per (p_tilde, e_n).
  using Key = std::tuple<long long, long long, long long>;
  auto key_of = [](double p, double en, double A) {
    return Key{decade_key(p), restitution_key(en), decade_key(A)};
  };
  // The gates held fixed in the scan minima's model.
  std::optional<rheology::VibrationLaw> gate_law;
  if (o.gated_sigmoid) gate_law.emplace(o.stage_b_law ? *o.stage_b_law : gate_law_parameters(o.gates));
  // The unvibrated runs per (p_tilde, e_n, I): the groups' own mu_s0 (static part: mu less the rate part).
  std::map<Key, std::vector<const DatasetRow*>> unvibrated_by_group;
  for (const auto& r : unvibrated)
    if (r.p_tilde > 0.0 && design_I(r) > 0.0) unvibrated_by_group[key_of(r.p_tilde, r.e_n, design_I(r))].push_back(&r);
  std::map<Key, std::size_t> group_index;  // into s.mu_s0_by_group
  std::map<std::pair<long long, long long>, bool> fallback_noted;
  auto group_mu_s0 = [&](const DatasetRow& r) -> const GroupMuS0* {
    const Key k = key_of(r.p_tilde, r.e_n, design_I(r));
    if (auto it = group_index.find(k); it != group_index.end()) return &s.mu_s0_by_group[it->second];
    const auto u = unvibrated_by_group.find(k);
    if (u == unvibrated_by_group.end()) return nullptr;
    double sw = 0.0, swy = 0.0;
    for (const auto* v : u->second) {
      const double w = 1.0 / std::pow(weight_sigma(*v, o.min_stderr), 2);
      sw += w;
      swy += w * (v->mu - rate_value(s, inertial_number(*v)));
    }
    s.mu_s0_by_group.push_back({r.p_tilde, r.e_n, design_I(r), swy / sw, 1.0 / std::sqrt(sw), u->second.size()});
    group_index[k] = s.mu_s0_by_group.size() - 1;
    return &s.mu_s0_by_group.back();
  };
  std::map<Key, std::vector<const DatasetRow*>> scans;
  for (const auto& r : rows)
    if (!is_unvibrated(r) && r.A_tilde > 0.0 && r.p_tilde > 0.0) scans[key_of(r.p_tilde, r.e_n, r.A_tilde)].push_back(&r);
  for (const auto& [key, members] : scans) {
    const DatasetRow* best = nullptr;
    double best_mu = 0.0;
    for (const auto* r : members) {
      if (!reads_scan_minimum(r->Gamma, r->f_tilde, o)) continue;
      const double m = r->mu - rate_value(s, inertial_number(*r));
      if (!best || m < best_mu) {
        best = r;
        best_mu = m;
      }
    }
    const auto* r0 = members.front();
    if (!best) {
      s.skipped_scans.push_back("p_tilde = " + number_text(r0->p_tilde) + ", e_n = " + number_text(r0->e_n) +
                          ", A_tilde = " + number_text(r0->A_tilde) + ": no run with Gamma in [" +
                          number_text(o.Gamma_window_lo) + ", " + number_text(o.Gamma_window_hi) +
                          "] and f_tilde < " + number_text(o.f_tilde_max) + " (" +
                          std::to_string(members.size()) + " runs); skipped");
      continue;
    }
    ScanMinimum m{best->name, best->p_tilde, best->e_n, best->A_tilde, best->Gamma, best->f_tilde, best_mu,
                  weight_sigma(*best, o.min_stderr)};
    m.I = design_I(*best);
    m.mu_s0 = s.mu_s0;
    if (o.mu_s0_by_group) {
      if (const auto* g = group_mu_s0(*best); g && g->mu_s0 > 0.0) {
        m.mu_s0 = g->mu_s0;
        m.own_mu_s0 = true;
      } else {
        const auto gk = pressure_group_key(m.p_tilde, m.e_n);
        if (!fallback_noted[gk]) {
          fallback_noted[gk] = true;
          s.notes.push_back("p_tilde = " + number_text(m.p_tilde) + ", e_n = " + number_text(m.e_n) +
                            ": no unvibrated run at the scan's I = " + number_text(m.I) +
                            "; its mu_min normalised by the global mu_s0 of stage (a)");
        }
      }
    }
    if (gate_law) m.open = gate_law->gates_open({m.Gamma, m.f_tilde, m.A_tilde, m.p_tilde, m.e_n});
    s.minima.push_back(m);
  }
  std::map<std::pair<long long, long long>, std::vector<ScanMinimum>> groups;
  for (const auto& m : s.minima)
    groups[pressure_group_key(m.p_tilde, m.e_n)].push_back(m);
  std::map<long long, std::vector<SigmoidFit>> per_en;
  for (const auto& [key, minima] : groups) {
    if (minima.size() < 2) {
      s.notes.push_back("p_tilde = " + number_text(minima[0].p_tilde) + ", e_n = " + number_text(minima[0].e_n) +
                        ": one scan only, no sigmoid fit");
      continue;
    }
    SigmoidFit f = fit_sigmoid(minima, s.mu_s0);
    if (!f.identifiable)
      s.notes.push_back("p_tilde = " + number_text(f.p_tilde) + ", e_n = " + number_text(f.e_n) +
                        ": A_tilde* not identifiable (the scans do not reach the sigmoid's transition)");
    per_en[key.second].push_back(f);
    s.sigmoids.push_back(std::move(f));
  }
  for (const auto& [key, fits] : per_en) {
    RestitutionFit r = fit_restitution(fits.front().e_n, fits, o.p_tilde_ref);
    if (!r.identifiable)
      s.notes.push_back("e_n = " + number_text(r.e_n) + ": C and beta not identifiable (" +
                        std::to_string(r.n_pressures) + " pressures with an identifiable A_tilde*)");
    s.by_en.push_back(std::move(r));
  }
  return s;
}

namespace {

// Stage (d): the parameter vector of the whole law in its form, and its mapping to VibrationLawParameters.
// Fitted in the scales the optimiser handles well (logarithms of scales, widths of gates); `outputs` maps them
// back to law-file keys for the calibration record.
struct JointLayout {
  struct Output {
    std::string key;              // law-file key
    std::size_t i = 0;            // fitted parameter
    std::optional<std::size_t> plus;  // the law's value is x[i] + x[plus] (a gate's far end: near end + width)
    bool log10_param = false;     // the law's value is 10^(...)
  };
  std::vector<FitParameter> parameters;
  std::vector<Output> outputs;
  std::vector<double> e_n;
  rheology::VibrationLawParameters base;

  std::size_t add(const std::string& name, double start, double lo, double hi) {
    parameters.push_back({name, std::clamp(start, lo, hi), lo, hi});
    return parameters.size() - 1;
  }
  void output(const std::string& key, std::size_t i, bool log10_param, std::optional<std::size_t> plus = std::nullopt) {
    outputs.push_back({key, i, plus, log10_param});
  }

  rheology::VibrationLawParameters law(std::span<const double> x) const {
    auto P = base;
    P.anchors.assign(e_n.size(), {});
    for (std::size_t k = 0; k < e_n.size(); ++k) P.anchors[k].e_n = e_n[k];
    for (const auto& o : outputs) {
      double v = x[o.i] + (o.plus ? x[*o.plus] : 0.0);
      if (o.log10_param) v = std::pow(10.0, v);
      rheology::set_law_parameter(P, o.key, v);
    }
    if (P.rate.form == "jfp") P.rate.mu_2 += P.mu_s0;  // fitted as mu_2 - mu_s0 >= 0
    return P;
  }
};

// The layout of a form, started from the staged law P (its gates, anchors and rate part).
JointLayout joint_layout(const rheology::VibrationLawParameters& P) {
  using rheology::LawForm;
  JointLayout L;
  L.base = P;
  const auto& form = P.form;
  L.output("mu_s0", L.add("mu_s0", P.mu_s0, 1e-3, 2.0), false);
  if (P.rate.form == "power") {
    L.output("rate.b", L.add("rate.b", P.rate.b, 0.0, 20.0), false);
    L.output("rate.a", L.add("rate.a", P.rate.a, 0.05, 3.0), false);
  } else {
    L.output("rate.mu_2", L.add("rate.mu_2_minus_mu_s0", P.rate.mu_2 - P.mu_s0, 0.0, 3.0), false);
    L.output("rate.I_0", L.add("rate.log10_I_0", std::log10(P.rate.I_0), -6.0, 1.0), true);
  }
  // The onset gate in its form's variable: Gamma (Gamma_on -> Gamma_full) or V2 = Gamma A_tilde (V2_on -> V2_full).
  const bool v2 = form.onset == LawForm::Onset::V2;
  const std::string on_key = v2 ? "V2_on" : "Gamma_on", full_key = v2 ? "V2_full" : "Gamma_full";
  const double on = v2 ? P.V2_on : P.Gamma_on, full = v2 ? P.V2_full : P.Gamma_full;
  const std::size_t g_on = L.add("gates.log10_" + on_key, std::log10(on), v2 ? -5.0 : -3.0, 3.0);
  const std::size_t g_w = L.add("gates.log10_" + full_key + "_over_on", std::log10(full / on), 0.05, 4.0);
  const std::size_t f_full = L.add("gates.log10_f_tilde_full", std::log10(P.f_tilde_full), -3.0, 1.0);
  const std::size_t f_w = L.add("gates.log10_f_tilde_off_over_full", std::log10(P.f_tilde_off / P.f_tilde_full), 0.05, 3.0);
  L.output("gates." + on_key, g_on, true);
  L.output("gates." + full_key, g_on, true, g_w);
  L.output("gates.f_tilde_full", f_full, true);
  L.output("gates.f_tilde_off", f_full, true, f_w);
  if (form.gates == LawForm::Gates::shift) {
    L.output("gates.Gamma_shift", L.add("gates.Gamma_shift", P.Gamma_shift, 0.02, 20.0), false);
    L.output("gates.f_tilde_shift", L.add("gates.f_tilde_shift", P.f_tilde_shift, 0.02, 20.0), false);
  }
  if (form.f_gate == LawForm::FrequencyGate::by_e_n)
    L.output("gates.f_tilde_e_n_slope", L.add("gates.f_tilde_e_n_slope", P.f_tilde_e_n_slope, -5.0, 5.0), false);
  if (form.mu_s0 == LawForm::StaticFriction::pressure) {
    L.output("mu_s0_pressure.p_tilde_c",
             L.add("mu_s0_pressure.log10_p_tilde_c", std::log10(P.mu_s0_p_tilde_c), -5.0, 1.0), true);
    L.output("mu_s0_pressure.exponent", L.add("mu_s0_pressure.exponent", P.mu_s0_exponent, 0.2, 5.0), false);
  }
  if (form.rate == LawForm::RateCoupling::fade) {
    L.output("rate.I_fade", L.add("rate.log10_I_fade", std::log10(P.I_fade), -4.0, 0.5), true);
    L.output("rate.fade_exponent", L.add("rate.fade_exponent", P.fade_exponent, 1.0, 8.0), false);
  }
  for (std::size_t i = 0; i < P.anchors.size(); ++i) {
    L.e_n.push_back(P.anchors[i].e_n);
    const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
    L.output(key + ".beta", L.add(key + ".beta", P.anchors[i].beta, 0.01, 5.0), false);
    L.output(key + ".A2_over_p_half",
             L.add(key + ".log10_A2_over_p_half", std::log10(P.anchors[i].A2_over_p_half), -6.0, 8.0), true);
    if (form.beta == LawForm::Beta::log_linear)
      L.output(key + ".beta_slope", L.add(key + ".beta_slope", P.anchors[i].beta_slope, -2.0, 2.0), false);
  }
  return L;
}

}  // namespace

bool reads_scan_minimum(double Gamma, double f_tilde, const CalibrationOptions& o) {
  const double t = std::max(o.window_rel_tol, 0.0);
  return Gamma >= o.Gamma_window_lo * (1.0 - t) && Gamma <= o.Gamma_window_hi * (1.0 + t) &&
         f_tilde < o.f_tilde_max * (1.0 - t);
}

double sigmoid_mu_min(double log10_A2, double log10_A2_star, double mu_s0) {
  return 0.5 * mu_s0 * (1.0 - std::tanh(log10_A2 - log10_A2_star));
}

double gated_sigmoid_mu_min(double log10_A2, double log10_A2_star, double mu_s0, double open) {
  const double S = 0.5 * (1.0 - std::tanh(log10_A2 - log10_A2_star));
  return mu_s0 * (1.0 - open * (1.0 - S));
}

double gate_opening(double Gamma, double f_tilde, const GateParameters& gates) {
  const rheology::VibrationLaw law(gate_law_parameters(gates));
  return law.onset_gate(Gamma, 0.0) * law.f_tilde_gate(f_tilde, rheology::f_gate_e_n_ref);  // Gamma's gate, fixed in e_n
}

MuOfIFit fit_mu_of_I(const std::vector<DatasetRow>& rows, double min_stderr, bool group_offsets) {
  MuOfIFit out;
  out.n = rows.size();
  if (rows.size() < 4) return out;
  std::vector<double> I, mu, sigma;
  for (const auto& r : rows) {
    I.push_back(inertial_number(r));
    mu.push_back(r.mu);
    sigma.push_back(weight_sigma(r, min_stderr));
  }
  // Groups (p_tilde, e_n) and the curve: the group with the most distinct design I. With group offsets each
  // other group's static friction is the curve's plus its own offset (the rate part is shared): a plateau
  // that differs with pressure is not read as rate dependence.
  std::map<std::pair<long long, long long>, std::size_t> group_of_key;
  std::vector<std::size_t> group(rows.size(), 0);
  std::vector<std::vector<long long>> levels;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::pair<long long, long long> k{r.p_tilde > 0.0 ? decade_key(r.p_tilde) : 0, restitution_key(r.e_n)};
    const auto [it, fresh] = group_of_key.try_emplace(k, levels.size());
    if (fresh) levels.emplace_back();
    group[i] = it->second;
    levels[it->second].push_back(decade_key(design_I(r)));
  }
  std::size_t curve = 0, curve_levels = 0;
  for (std::size_t g = 0; g < levels.size(); ++g) {
    auto v = levels[g];
    std::sort(v.begin(), v.end());
    const auto n = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
    if (n > curve_levels) curve_levels = n, curve = g;
  }
  const bool offsets = group_offsets && levels.size() > 1 && curve_levels >= 2;
  // Column of each group's offset in the parameter vector (-1: none, the curve itself).
  std::vector<int> column(levels.size(), -1);
  std::vector<FitParameter> extra;
  if (offsets) {
    for (std::size_t g = 0; g < levels.size(); ++g) {
      if (g == curve) continue;
      column[g] = static_cast<int>(3 + extra.size());
      extra.push_back({"offset_" + std::to_string(extra.size()), 0.0, -1.0, 1.0});
    }
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (group[i] == curve) {
        char b[240];
        std::snprintf(b, sizeof b,
                      "mu(I): the rate part from the unvibrated curve at p_tilde %g, e_n %g (%zu inertial numbers), mu_s0 "
                      "its static part; the other %zu (p_tilde, e_n) groups enter with their own static offsets",
                      rows[i].p_tilde, rows[i].e_n, curve_levels, levels.size() - 1);
        out.note = b;
        break;
      }
  }
  auto offset = [&](std::span<const double> x, std::size_t i) {
    const int c = column[group[i]];
    return c < 0 ? 0.0 : x[static_cast<std::size_t>(c)];
  };
  double mu_lo = 1e300, mu_hi = -1e300;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!offsets || group[i] == curve) mu_lo = std::min(mu_lo, mu[i]), mu_hi = std::max(mu_hi, mu[i]);
  LeastSquaresProblem power;
  power.parameters = {{"mu_s", std::clamp(mu_lo, 0.0, 2.0), 0.0, 2.0}, {"b", 0.5, 0.0, 20.0}, {"a", 0.5, 0.05, 3.0}};
  power.parameters.insert(power.parameters.end(), extra.begin(), extra.end());
  power.n_residuals = rows.size();
  power.residuals = [&](std::span<const double> x, std::span<double> r) {
    for (std::size_t i = 0; i < I.size(); ++i)
      r[i] = (mu[i] - (x[0] + offset(x, i) + x[1] * std::pow(I[i], x[2]))) / sigma[i];
  };
  out.power = least_squares(power);
  LeastSquaresProblem jfp;
  jfp.parameters = {{"mu_s", std::clamp(mu_lo, 0.0, 2.0), 0.0, 2.0},
                    {"mu_2", std::clamp(mu_hi + 0.1, 0.0, 3.0), 0.0, 3.0},
                    {"log10_I_0", -1.0, -6.0, 1.0}};
  jfp.parameters.insert(jfp.parameters.end(), extra.begin(), extra.end());
  jfp.n_residuals = rows.size();
  jfp.residuals = [&](std::span<const double> x, std::span<double> r) {
    const double I0 = std::pow(10.0, x[2]);
    for (std::size_t i = 0; i < I.size(); ++i)
      r[i] = (mu[i] - (x[0] + offset(x, i) + (x[1] - x[0]) * I[i] / (I0 + I[i]))) / sigma[i];
  };
  out.jfp = least_squares(jfp);
  const bool jfp_usable = out.jfp->value("mu_2") >= out.jfp->value("mu_s");
  out.better = (jfp_usable && out.jfp->aic < out.power->aic) ? "jfp" : "power";
  return out;
}

SigmoidFit fit_sigmoid(const std::vector<ScanMinimum>& minima, double mu_s0) {
  if (minima.empty()) throw std::invalid_argument("fit_sigmoid: no scan minima");
  SigmoidFit out;
  out.p_tilde = minima.front().p_tilde;
  out.e_n = minima.front().e_n;
  out.n = minima.size();
  std::vector<double> x, y, sigma, mu0, open;
  for (const auto& m : minima) {
    x.push_back(std::log10(m.A_tilde * m.A_tilde));
    y.push_back(m.mu_min);
    sigma.push_back(m.stderr_);
    mu0.push_back(m.mu_s0 > 0.0 ? m.mu_s0 : mu_s0);
    open.push_back(std::clamp(m.open, 0.0, 1.0));
  }
  const double xlo = *std::min_element(x.begin(), x.end()), xhi = *std::max_element(x.begin(), x.end());
  // Start: where the sigmoid S read from each point (w = mu_min/mu_s0 = 1 - open (1 - S)) crosses 1/2 on the
  // A_tilde-ordered points whose gates are open enough to read it, else the middle.
  double start = 0.5 * (xlo + xhi);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (open[i] > min_readable_opening) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  auto S_of = [&](std::size_t i) { return sigmoid_read_through_gates(y[i], mu0[i], open[i]); };
  for (std::size_t k = 0; k + 1 < order.size(); ++k) {
    const double ya = S_of(order[k]) - 0.5, yb = S_of(order[k + 1]) - 0.5;
    if (ya >= 0.0 && yb < 0.0) {
      start = x[order[k]] + (x[order[k + 1]] - x[order[k]]) * ya / (ya - yb);
      break;
    }
  }
  LeastSquaresProblem problem;
  problem.parameters = {{"log10_A2_star", start, xlo - sigmoid_bound_margin, xhi + sigmoid_bound_margin}};
  problem.n_residuals = x.size();
  // Residuals of mu_min against mu0 w (the same as those of w = mu_min/mu0 with stderr/mu0).
  problem.residuals = [&](std::span<const double> q, std::span<double> r) {
    for (std::size_t i = 0; i < x.size(); ++i)
      r[i] = (y[i] - gated_sigmoid_mu_min(x[i], q[0], mu0[i], open[i])) / sigma[i];
  };
  out.fit = least_squares(problem);
  const auto& e = out.fit.parameters[0];
  out.identifiable = e.identifiable && !e.at_bound && e.value >= xlo - sigmoid_identifiable_margin &&
                     e.value <= xhi + sigmoid_identifiable_margin;
  if (!out.identifiable) {
    out.fit.parameters[0].identifiable = false;
    out.fit.parameters[0].ci_lo.reset();
    out.fit.parameters[0].ci_hi.reset();
  }
  return out;
}

RestitutionFit fit_restitution(double e_n, const std::vector<SigmoidFit>& sigmoids, double p_tilde_ref) {
  RestitutionFit out;
  out.e_n = e_n;
  std::vector<double> x, y, sigma;
  for (const auto& s : sigmoids) {
    if (!s.identifiable || !s.fit.parameters[0].ci_lo) continue;
    x.push_back(std::log10(s.p_tilde));
    y.push_back(s.fit.parameters[0].value);
    sigma.push_back(std::max(s.fit.parameters[0].standard_error, 1e-6));
  }
  out.n_pressures = x.size();
  if (x.size() < 2) return out;
  // Start from the weighted linear regression (exact for this linear model; BOBYQA polishes and bounds).
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double w = 1.0 / (sigma[i] * sigma[i]);
    sw += w;
    sx += w * x[i];
    sy += w * y[i];
    sxx += w * x[i] * x[i];
    sxy += w * x[i] * y[i];
  }
  const double det = sw * sxx - sx * sx;
  const double beta0 = det > 0 ? (sw * sxy - sx * sy) / det : 1.0;
  const double c0 = det > 0 ? (sy - beta0 * sx) / sw : 0.0;
  LeastSquaresProblem problem;
  problem.parameters = {
      {"log10_C", std::clamp(c0, restitution_log10_C_min, restitution_log10_C_max), restitution_log10_C_min,
       restitution_log10_C_max},
      {"beta", std::clamp(beta0, restitution_beta_min, restitution_beta_max), restitution_beta_min,
       restitution_beta_max}};
  problem.n_residuals = x.size();
  problem.residuals = [&](std::span<const double> q, std::span<double> r) {
    for (std::size_t i = 0; i < x.size(); ++i) r[i] = (y[i] - (q[0] + q[1] * x[i])) / sigma[i];
  };
  // Two pressures leave no residual to estimate the scatter from: the line through them then takes the
  // sigmoids' own standard errors as known (normal intervals), rather than giving beta no interval.
  LeastSquaresOptions lso;
  lso.known_errors_when_exact = true;
  out.fit = least_squares(problem, lso);
  const auto& f = *out.fit;
  out.identifiable = f.parameters[0].identifiable && f.parameters[1].identifiable;
  out.log10_C = f.parameters[0].value;
  out.beta = f.parameters[1].value;
  out.beta_lo = f.parameters[1].ci_lo;
  out.beta_hi = f.parameters[1].ci_hi;
  out.log10_C_lo = f.parameters[0].ci_lo;
  out.log10_C_hi = f.parameters[0].ci_hi;
  const double lp = std::log10(p_tilde_ref);
  const auto h = combine(f, {{0, 1.0}, {1, lp}}, -lp);  // log10 h = log10 C + (beta - 1) log10 p_ref
  out.log10_h = h.value;
  out.log10_h_lo = h.lo;
  out.log10_h_hi = h.hi;
  return out;
}

double inertial_number(const DatasetRow& r) { return r.I > 0.0 ? r.I : r.I_target; }

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "' to hash it");
  rheology::Fnv1a h;
  char buf[65536];
  while (in) {
    in.read(buf, sizeof buf);
    h.add(buf, static_cast<std::size_t>(in.gcount()));
  }
  return "fnv1a64:" + h.hex();
}

namespace {

// A fitted parameter's uncertainty record under its law-file key (10^ of the value and interval for a log10
// parameter); no value or interval when it is not identifiable.
void add_uncertainty(std::vector<ParameterUncertainty>& unc, const std::string& name, const ParameterEstimate& e,
                     bool log10_param) {
  ParameterUncertainty u;
  u.name = name;
  u.identifiable = e.identifiable;
  u.at_bound = e.at_bound;
  auto map = [&](double v) { return log10_param ? std::pow(10.0, v) : v; };
  if (e.identifiable) {
    u.value = map(e.value);
    if (e.ci_lo) u.ci95 = Range{map(*e.ci_lo), map(*e.ci_hi)};
  }
  unc.push_back(u);
}

// The anchors of the staged law, by e_n: every e_n with a stage-(c) line C p_tilde^beta. An e_n whose sigmoid is
// identifiable at one pressure only has no such line; with anchor_single_pressure it gets an anchor all the same
// (kept in `single_pressure`), started at the other anchors' mean beta and the half point its sigmoids give, for
// the joint fit to determine (or hold, where the data cannot).
std::vector<const RestitutionFit*> staged_anchors(Calibration& c, const CalibrationOptions& o,
                                                  std::vector<RestitutionFit>& single_pressure) {
  std::vector<const RestitutionFit*> good;
  for (const auto& r : c.by_en)
    if (r.identifiable) good.push_back(&r);
  if (o.anchor_single_pressure && o.joint) {
    double beta_sum = 0.0;
    for (const auto* r : good) beta_sum += r->beta;
    const double beta0 = good.empty() ? 0.5 : beta_sum / static_cast<double>(good.size());
    std::map<long long, std::vector<const SigmoidFit*>> by_en;
    for (const auto& sg : c.sigmoids)
      if (sg.identifiable) by_en[restitution_key(sg.e_n)].push_back(&sg);
    const double x_ref = std::log10(o.p_tilde_ref);
    for (const auto& [key, fits] : by_en) {
      const bool anchored = std::any_of(good.begin(), good.end(), [&](const auto* r) { return restitution_key(r->e_n) == key; });
      if (anchored) continue;
      RestitutionFit r;
      r.e_n = fits.front()->e_n;
      r.n_pressures = fits.size();
      r.beta = beta0;
      double sum = 0.0;
      // log10 h = log10 A*^2 - x_ref - beta (x - x_ref), averaged over the e_n's sigmoids.
      for (const auto* f : fits)
        sum += f->fit.parameters[0].value - x_ref - beta0 * (std::log10(f->p_tilde) - x_ref);
      r.log10_h = sum / static_cast<double>(fits.size());
      single_pressure.push_back(r);
      c.notes.push_back("e_n = " + number_text(r.e_n) + ": an identifiable sigmoid at " + std::to_string(fits.size()) +
                        " pressure(s), no C p_tilde^beta line; an anchor started at beta = " + number_text(beta0) +
                        " (the other anchors' mean) for the joint fit");
    }
    for (const auto& r : single_pressure) good.push_back(&r);
    std::sort(good.begin(), good.end(), [](const auto* a, const auto* b) { return a->e_n < b->e_n; });
  }
  return good;
}

// No e_n has an amplitude law: say what the data gave, group by group, so that the user sees which scans are
// missing.
[[noreturn]] void throw_no_anchor(const std::vector<SigmoidFit>& sigmoids) {
  std::string groups;
  for (const auto& sg : sigmoids) {
    const auto& e = sg.fit.parameters[0];
    char b[200];
    std::snprintf(b, sizeof b, "; e_n %g, p_tilde %g: %zu scan minima, %s", sg.e_n, sg.p_tilde, sg.n,
                  sg.identifiable ? "A*^2 identifiable" : "A*^2 not identifiable");
    groups += b;
    std::snprintf(b, sizeof b, " (log10 A*^2 = %.3g%s)", e.value,
                  e.at_bound ? ", on its bound" : (sg.identifiable ? "" : ": outside the scans' A_tilde^2 or undetermined"));
    groups += b;
  }
  throw std::runtime_error("fit: no e_n has an identifiable (A_tilde*)^2 = C p_tilde^beta (needs two or more "
                           "pressures whose Gamma scans cross the sigmoid's transition)" + groups);
}

// The validity envelope: the ranges of the groups the data covered.
void set_envelope(rheology::VibrationLawParameters& P, const std::vector<DatasetRow>& rows) {
  auto grow = [](Range& r, double v, bool& first) {
    if (first) r = {v, v};
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
    first = false;
  };
  bool fG = true, ff = true, fA = true, fp = true, fe = true, fa = true, fI = true;
  auto& e = P.envelope;
  for (const auto& r : rows) {
    grow(e.p_tilde, r.p_tilde, fp);
    grow(e.e_n, r.e_n, fe);
    if (inertial_number(r) > 0.0) grow(e.I, inertial_number(r), fI);
    if (is_unvibrated(r)) continue;
    grow(e.Gamma, r.Gamma, fG);
    grow(e.f_tilde, r.f_tilde, ff);
    grow(e.A_tilde, r.A_tilde, fA);
    grow(e.A2_over_p, r.A2_over_p > 0.0 ? r.A2_over_p : r.A_tilde * r.A_tilde / r.p_tilde, fa);
  }
  // e_n: the restitutions whose weakening was calibrated (the anchors), not every e_n with a run: between
  // and beyond the anchors the law interpolates or extends beta and A2_over_p_half, and a law with one anchor
  // holds it constant in e_n, which a point at another e_n should be warned about.
  e.e_n = {P.anchors.front().e_n, P.anchors.back().e_n};
}

// The staged law: stage (a)'s mu_s0 and rate part, the anchors' beta and half points, the paper's gates, the
// starts of the form's pieces beyond the paper's (docs/calibration.md, "Law forms") and the data's envelope.
rheology::VibrationLawParameters staged_law(const Dataset& dataset, const StagedFit& s, const CalibrationOptions& o,
                                            const std::vector<const RestitutionFit*>& good) {
  auto P = rheology::VibrationLawParameters::paper_figures();
  P.label = "calibrated";
  P.source = "vibrheo fit of the DEM dataset " + dataset.source;
  P.mu_s0 = s.mu_s0;
  P.rate = s.rate;
  P.p_tilde_ref = o.p_tilde_ref;
  P.form = o.form;
  P.Gamma_shift = 1.0;
  P.f_tilde_shift = 1.0;
  P.mu_s0_p_tilde_c = 0.05;
  P.mu_s0_exponent = 1.0;
  P.I_fade = 0.03;
  P.fade_exponent = 2.0;
  P.anchors.clear();
  for (const auto* r : good) P.anchors.push_back({r->e_n, std::clamp(r->beta, 1e-3, 5.0), std::pow(10.0, r->log10_h)});
  set_envelope(P, dataset.rows);
  return P;
}

// The uncertainties of the staged law: stage (a)'s mu(I) fit and stage (c)'s lines; the gates are not determined
// by the staged fits (the joint fit may).
std::vector<ParameterUncertainty> staged_uncertainties(const StagedFit& s, const std::vector<const RestitutionFit*>& good,
                                                       const rheology::LawForm& form) {
  std::vector<ParameterUncertainty> unc;
  if (s.mu_of_I.better == "power") {
    add_uncertainty(unc, "mu_s0", s.mu_of_I.power->at("mu_s"), false);
    add_uncertainty(unc, "rate.b", s.mu_of_I.power->at("b"), false);
    add_uncertainty(unc, "rate.a", s.mu_of_I.power->at("a"), false);
  } else if (s.mu_of_I.better == "jfp") {
    add_uncertainty(unc, "mu_s0", s.mu_of_I.jfp->at("mu_s"), false);
    add_uncertainty(unc, "rate.mu_2", s.mu_of_I.jfp->at("mu_2"), false);
    add_uncertainty(unc, "rate.I_0", s.mu_of_I.jfp->at("log10_I_0"), true);
  } else {
    ParameterEstimate e;
    e.value = s.mu_s0;
    add_uncertainty(unc, "mu_s0", e, false);
  }
  for (std::size_t i = 0; i < good.size(); ++i) {
    const auto* r = good[i];
    const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
    ParameterEstimate b;
    b.value = r->beta;
    b.ci_lo = r->beta_lo;
    b.ci_hi = r->beta_hi;
    b.at_bound = r->fit && r->fit->parameters[1].at_bound;
    b.identifiable = r->identifiable;
    add_uncertainty(unc, key + ".beta", b, false);
    ParameterEstimate h;
    h.value = r->log10_h;
    h.ci_lo = r->log10_h_lo;
    h.ci_hi = r->log10_h_hi;
    h.identifiable = r->identifiable;
    add_uncertainty(unc, key + ".A2_over_p_half", h, true);
  }
  const bool v2 = form.onset == rheology::LawForm::Onset::V2;
  for (const char* g : {v2 ? "gates.V2_on" : "gates.Gamma_on", v2 ? "gates.V2_full" : "gates.Gamma_full",
                        "gates.f_tilde_full", "gates.f_tilde_off"}) {
    ParameterUncertainty u;
    u.name = g;
    u.identifiable = false;  // the staged fits do not determine the gates; stage (d) may
    unc.push_back(u);
  }
  return unc;
}

// (d) The joint fit of the whole law from the staged one, P: when it determines every parameter, P, unc and
// method become the joint fit's.
// The runs the joint fit models and the factor k of each one's static friction (below).
struct JointRows {
  std::vector<double> k_group;    ///< by dataset row
  std::vector<std::size_t> used;  ///< the rows fitted
};

JointRows joint_rows(const Dataset& dataset, const StagedFit& s, const CalibrationOptions& o,
                     const rheology::VibrationLawParameters& P, Calibration& c) {
  const auto& rows = dataset.rows;
  // As in stage (b), a vibrated run of a (p_tilde, e_n) with unvibrated runs at its I has the static
  // friction of its group: mu = k mu_s0 w + [mu_0(I) - mu_s0], k = mu_s0(p_tilde, e_n)/mu_s0 of stage (a),
  // held fixed; k = 1 elsewhere and for the unvibrated runs (the law's single mu_s0 and rate part).
  // A law whose mu_s0 falls with p_tilde carries the groups' differences itself: k = 1 for every run.
  JointRows out;
  auto& k_group = out.k_group;
  k_group.assign(rows.size(), 1.0);
  if (o.mu_s0_by_group && s.mu_s0 > 0.0 && P.form.mu_s0 == rheology::LawForm::StaticFriction::constant)
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& row = rows[i];
      if (is_unvibrated(row) || row.p_tilde <= 0.0) continue;
      for (const auto& g : s.mu_s0_by_group)
        if (same_group(g, row)) k_group[i] = g.mu_s0 / s.mu_s0;
    }
  // The runs the joint fit can model: every unvibrated run, and the vibrated runs at an e_n with a calibrated
  // amplitude law (an anchor). A vibrated run at another e_n would be fitted with the nearest anchor's
  // amplitude law, which its own weakening (the paper: more amplitude needed as e_n falls) does not follow:
  // it would bias mu_s0, the gates and the anchors' parameters.
  auto& used = out.used;
  std::set<double> left_out_en;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const bool anchored = std::any_of(P.anchors.begin(), P.anchors.end(),
                                      [&](const auto& a) { return std::abs(a.e_n - rows[i].e_n) < 1e-9; });
    if (is_unvibrated(rows[i]) || anchored) used.push_back(i);
    else left_out_en.insert(rows[i].e_n);
  }
  if (!left_out_en.empty()) {
    std::string list;
    for (double e : left_out_en) list += (list.empty() ? "" : ", ") + rheology::format_short(e);
    c.notes.push_back("joint fit: " + std::to_string(rows.size() - used.size()) + " vibrated runs at e_n = " + list +
                      " (no calibrated amplitude law) left out; the fit uses the other " + std::to_string(used.size()));
  }
  return out;
}

void fit_joint(const Dataset& dataset, const StagedFit& s, const CalibrationOptions& o, Calibration& c,
               rheology::VibrationLawParameters& P, std::vector<ParameterUncertainty>& unc, std::string& method) {
  const JointLayout L = joint_layout(P);
  const auto& rows = dataset.rows;
  const auto [k_group, used] = joint_rows(dataset, s, o, P, c);
  LeastSquaresProblem problem;
  problem.parameters = L.parameters;
  problem.n_residuals = used.size();
  problem.residuals = [&](std::span<const double> x, std::span<double> r) {
    try {
      const rheology::VibrationLaw law(L.law(x));
      for (std::size_t u = 0; u < used.size(); ++u) {
        const std::size_t i = used[u];
        const auto& row = rows[i];
        rheology::VibrationState st{row.Gamma, row.f_tilde, row.A_tilde, row.p_tilde, row.e_n};
        double model = law.mu(inertial_number(row), st).value;
        if (k_group[i] != 1.0) model += (k_group[i] - 1.0) * law.mu_s(st).value;
        r[u] = (row.mu - model) / weight_sigma(row, o.min_stderr);
      }
    } catch (const std::exception&) {
      for (auto& v : r) v = 1e6;
    }
  };
  LeastSquaresOptions lso;
  lso.global_check = o.global_check;
  lso.global_max_evaluations = o.global_max_evaluations;
  lso.max_evaluations = 20000;
  c.joint.fit = least_squares(problem, lso);
  auto undetermined = [](const LeastSquaresResult& f) {
    std::vector<std::string> weak;
    for (const auto& e : f.parameters)
      if (!e.identifiable && !e.held) weak.push_back(e.name);
    return weak;
  };
  std::vector<std::string> weak = undetermined(*c.joint.fit);
  std::string held_where = "at the staged values (the paper's, for gates)";
  if (!weak.empty() && o.joint_hold_undetermined && weak.size() < problem.parameters.size()) {
    // The data do not reach some parameters (typically a gate whose side no run lies on): hold those at their
    // staged values and fit the rest jointly. Used only if that determines every other parameter.
    // Holding some can leave others undetermined (a gate's width once its onset is held, say): hold those too,
    // a few rounds at most, while something is left to fit.
    auto hold_rounds = [&](LeastSquaresProblem held_problem) -> std::optional<std::pair<LeastSquaresResult, std::vector<std::string>>> {
      std::vector<std::string> held = weak;
      for (int round = 0; round < 4; ++round) {
        std::size_t free = 0;
        for (auto& par : held_problem.parameters) {
          par.held = std::find(held.begin(), held.end(), par.name) != held.end();
          free += par.held ? 0 : 1;
        }
        if (free == 0) break;
        auto refit = least_squares(held_problem, lso);
        const auto more = undetermined(refit);
        if (more.empty()) return std::pair{std::move(refit), held};
        held.insert(held.end(), more.begin(), more.end());
      }
      return std::nullopt;
    };
    // Held at their staged values (the paper's, for gates), or where the first pass left them: a parameter
    // the data leave locally flat there (a gate's closed side, say) may still have been moved by them, and
    // holding it back at the paper's value would undo that. The first pass's values are kept only when they
    // fit better by more than 4 in the weighted RSS (2 standard errors); a truly unconstrained parameter
    // stays at its staged value.
    auto at_staged = hold_rounds(problem);
    LeastSquaresProblem from_first = problem;
    for (std::size_t k = 0; k < from_first.parameters.size(); ++k) {
      auto& par = from_first.parameters[k];
      par.start = std::clamp(c.joint.fit->parameters[k].value, par.lo, par.hi);
    }
    auto at_first = hold_rounds(from_first);
    auto& chosen = (at_first && (!at_staged || at_first->first.rss < at_staged->first.rss - 4.0)) ? at_first : at_staged;
    if (chosen) {
      if (&chosen == &at_first)
        c.notes.push_back("joint fit: the parameters it does not determine held where its first pass left them (a "
                          "weighted RSS " + number_text(at_first->first.rss) + " against " +
                          (at_staged ? number_text(at_staged->first.rss) : std::string("no fit")) + " at the staged values)");
      c.joint.held = chosen->second;
      c.joint.fit = std::move(chosen->first);
      held_where = &chosen == &at_first ? "where the first pass left them" : "at the staged values (the paper's, for gates)";
      weak.clear();
    }
  }
  const auto& jf = *c.joint.fit;
  if (jf.global_found_lower) c.notes.push_back("joint fit: GN_DIRECT_L, polished by LN_BOBYQA, found a lower minimum than LN_BOBYQA from the staged start and replaced it");
  if (!weak.empty()) {
    std::string list;
    for (const auto& w : weak) list += (list.empty() ? "" : ", ") + w;
    c.joint.why_not = "the joint fit does not determine " + list;
    c.notes.push_back("joint fit not used: " + c.joint.why_not + "; the staged values and the paper's gates are kept");
  } else {
    c.joint.used = true;
    std::vector<double> x;
    for (const auto& e : jf.parameters) x.push_back(e.value);
    P = L.law(x);
    unc.clear();
    // A law parameter that is the sum of two fitted ones (mu_2 = mu_s0 + dmu, the upper gate ends = lower
    // end + width), with the interval of the sum.
    auto add_sum = [&](const std::string& key, std::size_t i, std::size_t j, bool log10_param) {
      const auto sum = combine(jf, {{i, 1.0}, {j, 1.0}});
      ParameterEstimate e;
      e.identifiable = jf.parameters[i].identifiable && jf.parameters[j].identifiable;
      e.value = sum.value;
      e.ci_lo = sum.lo;
      e.ci_hi = sum.hi;
      add_uncertainty(unc, key, e, log10_param);
    };
    for (const auto& out : L.outputs) {
      if (out.plus) add_sum(out.key, out.i, *out.plus, out.log10_param);
      else if (out.key == "rate.mu_2") add_sum(out.key, out.i, 0, false);  // mu_2 = mu_s0 + (mu_2 - mu_s0)
      else add_uncertainty(unc, out.key, jf.parameters[out.i], out.log10_param);
    }
    std::string held;
    for (const auto& h : c.joint.held) held += (held.empty() ? "" : ", ") + h;
    method = "joint LN_BOBYQA fit of the whole law from the staged estimates" +
             std::string(jf.global_checked ? " (GN_DIRECT_L global check)" : "") +
             (held.empty() ? std::string() : ", with " + held + " held " + held_where + " (not determined by the data)") +
             "; linearised 95 % intervals";
    if (!held.empty())
      c.notes.push_back("joint fit: " + held + " not determined by the data; held " + held_where +
                        " while the other parameters were fitted jointly");
  }
}

// Bootstrap over runs: the staged pipeline on resampled rows; percentile intervals of mu_s0 and the anchors'
// beta and half points, added to their uncertainty records.
void bootstrap_staged(const Dataset& dataset, const CalibrationOptions& o, const std::vector<const RestitutionFit*>& good,
                      Calibration& c, std::vector<ParameterUncertainty>& unc) {
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, dataset.rows.size() - 1);
  std::map<std::string, std::vector<double>> samples;
  for (std::size_t b = 0; b < o.bootstrap; ++b) {
    std::vector<DatasetRow> rows;
    rows.reserve(dataset.rows.size());
    for (std::size_t i = 0; i < dataset.rows.size(); ++i) rows.push_back(dataset.rows[pick(rng)]);
    try {
      const StagedFit sb = fit_staged(rows, o);
      samples["mu_s0"].push_back(sb.mu_s0);
      for (const auto& r : sb.by_en) {
        if (!r.identifiable) continue;
        for (std::size_t i = 0; i < good.size(); ++i)
          if (std::abs(good[i]->e_n - r.e_n) < 1e-9) {
            const std::string key = "amplitude.by_en[" + std::to_string(i) + "]";
            samples[key + ".beta"].push_back(r.beta);
            samples[key + ".A2_over_p_half"].push_back(std::pow(10.0, r.log10_h));
          }
      }
    } catch (const std::exception&) {
      // a resample without the runs a stage needs: it counts as not identifiable
    }
  }
  for (auto& [name, v] : samples) {
    BootstrapInterval bi{name, v.size(), rheology::quantile(v, 0.025), rheology::quantile(v, 0.975)};
    c.bootstrap.push_back(bi);
    for (auto& u : unc)
      if (u.name == name && u.identifiable && v.size() >= 10) u.bootstrap95 = Range{bi.lo, bi.hi};
  }
}

Calibration calibrate_once(const Dataset& dataset, const CalibrationOptions& o) {
  Calibration c;
  c.n_runs = dataset.rows.size();
  StagedFit s = fit_staged(dataset.rows, o);
  c.mu_s0 = s.mu_s0;
  c.mu_of_I = s.mu_of_I;
  c.rate = s.rate;
  if (o.gated_sigmoid) c.stage_b_gates = o.gates;
  c.mu_s0_by_group = s.mu_s0_by_group;
  c.minima = s.minima;
  c.skipped_scans = s.skipped_scans;
  c.sigmoids = s.sigmoids;
  c.by_en = s.by_en;
  c.notes = s.notes;
  for (const auto& m : s.skipped_scans) c.notes.push_back(m);
  std::vector<RestitutionFit> single_pressure;
  const std::vector<const RestitutionFit*> good = staged_anchors(c, o, single_pressure);
  if (good.empty()) throw_no_anchor(c.sigmoids);
  auto P = staged_law(dataset, s, o, good);
  std::vector<ParameterUncertainty> unc = staged_uncertainties(s, good, o.form);
  std::string method = "staged: mu(I) (" + (s.mu_of_I.better.empty() ? std::string("not fitted") : s.mu_of_I.better) +
                       "), sigmoid per (p_tilde, e_n), C p_tilde^beta per e_n; linearised 95 % intervals";

  if (o.joint) fit_joint(dataset, s, o, c, P, unc, method);
  if (o.bootstrap > 0) bootstrap_staged(dataset, o, good, c, unc);

  rheology::CalibrationRecord rec;
  rec.dataset = dataset.source;
  rec.n_runs = static_cast<long long>(dataset.rows.size());
  rec.method = method;
  rec.parameters = std::move(unc);
  rec.notes = c.notes;
  P.calibration = std::move(rec);
  P.validate();
  c.law = std::move(P);
  return c;
}

}  // namespace

Calibration calibrate(const Dataset& dataset, const CalibrationOptions& o) {
  check_rows(dataset);
  Calibration c = calibrate_once(dataset, o);
  std::vector<std::string> passes;
  // Stage (b) reads each scan's minimum through gates held fixed (`gates`); the joint fit then finds the
  // data's own. Where they differ, the sigmoids were read through the wrong gates: refit with the joint fit's.
  // Only the paper's form multiplies the sigmoid by the gates as stage (b) reads it: with shifted gates the joint
  // fit's gates are not stage (b)'s, and restaging would read the sigmoids through the wrong model.
  const bool restage = o.form.gates == rheology::LawForm::Gates::multiply;
  if (o.restage_passes > 0 && !restage)
    c.notes.push_back("restaging skipped: the form's gates shift the sigmoid (stage (b) reads it through multiplied gates)");
  for (unsigned int pass = 1; restage && pass <= o.restage_passes && c.joint.used; ++pass) {
    CalibrationOptions next_o = o;
    next_o.gates = {c.law.Gamma_on, c.law.Gamma_full, c.law.f_tilde_full, c.law.f_tilde_off};
    // Stage (b) reads the minima through the previous law's own gates, in its form's variables (V2, e_n).
    next_o.stage_b_law = c.law;
    Calibration next = calibrate_once(dataset, next_o);
    if (!next.joint.used) {
      c.notes.push_back("restaging pass " + std::to_string(pass) + " (stage (b) through the joint fit's gates): its joint "
                        "fit was not used (" + next.joint.why_not + "); the previous pass is kept");
      break;
    }
    auto moved = [](double a, double b) { return std::abs(std::log(a / b)) > 0.01; };
    const auto &a = next.law, &b = c.law;
    const bool settled = !moved(a.Gamma_on, b.Gamma_on) && !moved(a.Gamma_full, b.Gamma_full) &&
                         !moved(a.V2_on, b.V2_on) && !moved(a.V2_full, b.V2_full) &&
                         !moved(a.f_tilde_full, b.f_tilde_full) && !moved(a.f_tilde_off, b.f_tilde_off) &&
                         std::abs(a.f_tilde_e_n_slope - b.f_tilde_e_n_slope) <= 0.01;
    const bool v2 = b.form.onset == rheology::LawForm::Onset::V2;
    const std::string line = "restaging pass " + std::to_string(pass) + ": stage (b) read through the previous joint "
                             "fit's gates (" + (v2 ? "V2 " + rheology::format_short(b.V2_on) + " - " +
                                                         rheology::format_short(b.V2_full)
                                                   : "Gamma " + rheology::format_short(next_o.gates.Gamma_on) + " - " +
                                                         rheology::format_short(next_o.gates.Gamma_full)) +
                             ", f_tilde " +
                             rheology::format_short(next_o.gates.f_tilde_full) + " - " +
                             rheology::format_short(next_o.gates.f_tilde_off) + ")" +
                             (settled ? "; the gates settled" : "");
    passes.push_back(line);
    c = std::move(next);
    for (const auto& l : passes) {
      c.notes.push_back(l);
      c.law.calibration->notes.push_back(l);
    }
    if (settled) break;
  }
  return c;
}

}  // namespace vibrheo::calibration

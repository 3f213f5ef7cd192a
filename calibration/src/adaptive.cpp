#include "vibrheo/calibration/adaptive.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "vibrheo/rheology/atomic_write.hpp"
#include "adaptive_log.hpp"
#include "group_key.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/order_statistics.hpp"

namespace vibrheo::calibration {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using rheology::InputError;

namespace {

// ---------------------------------------------------------------------------------------------
// The design seen by the criterion: (p_tilde, e_n) groups, scans and each run's place in them. Runs are
// grouped as the fit groups rows: by p_tilde, e_n (and A_tilde for a scan) to 5 decimals of their logs.

constexpr std::size_t none = static_cast<std::size_t>(-1);

// Width caps: a parameter that is not identifiable counts with the width of its bounds in the fits
// (fit_sigmoid: the data's log10 A_tilde^2 range widened each side; fit_restitution: beta's, and log10 C's,
// which bound log10 A2_over_p_half alike).
constexpr double sigmoid_margin = sigmoid_bound_margin;
constexpr double beta_cap = restitution_beta_max - restitution_beta_min;
constexpr double log10_h_cap = restitution_log10_C_max - restitution_log10_C_min;
constexpr double identifiable_margin = sigmoid_identifiable_margin;
// Samples of an A*^2 the data leave open.
constexpr int open_samples = 9;
// The criterion's widths take the runs' stderr as known (up to the fit's common factor s^2): normal
// quantiles, so that a run is worth the information it brings on the parameters (a D-optimal criterion),
// not the degree of freedom it adds to the fits' Student-t intervals. Identifiability is predicted with
// the fits' own t quantiles.
constexpr double z975 = 1.959963984540054;

struct RunInfo {
  bool vibrated = false;
  bool readable = false;   // the fit reads it for its scan's mu_min
  std::size_t group = none, scan = none;
  double x = 0.0;          // log10 A_tilde^2
};
struct GroupInfo {
  double p_tilde = 0.0, e_n = 0.0;
  std::size_t en = 0;
  double x_lo = 0.0, x_hi = 0.0;  // readable runs' log10 A_tilde^2 (all vibrated runs when none is readable)
};
struct EnInfo {
  double e_n = 0.0;
  std::vector<std::size_t> groups;  // increasing p_tilde
};
struct DesignModel {
  std::vector<RunInfo> runs;
  std::vector<GroupInfo> groups;  // by (e_n, p_tilde)
  std::vector<EnInfo> en;
  std::map<std::pair<long long, long long>, std::size_t> group_of;
  std::map<std::tuple<long long, long long, long long>, std::size_t> scan_of;
};

DesignModel build_model(const SweepDesign& d, const CalibrationOptions& fit) {
  DesignModel m;
  std::set<std::pair<long long, long long>> keys;  // (e, p): groups ordered by e_n, then p_tilde
  std::map<std::pair<long long, long long>, std::pair<double, double>> values;
  for (const auto& r : d.runs)
    if (r.config.A_tilde > 0.0) {
      const auto k = std::pair{restitution_key(r.config.e_n), decade_key(r.config.p_tilde)};
      keys.insert(k);
      values[k] = {r.config.p_tilde, r.config.e_n};
    }
  std::map<long long, std::size_t> en_of;
  for (const auto& k : keys) {
    if (!en_of.count(k.first)) {
      en_of[k.first] = m.en.size();
      m.en.push_back({values[k].second, {}});
    }
    GroupInfo g;
    g.p_tilde = values[k].first;
    g.e_n = values[k].second;
    g.en = en_of[k.first];
    m.en[g.en].groups.push_back(m.groups.size());
    m.group_of[{k.second, k.first}] = m.groups.size();
    m.groups.push_back(g);
  }
  m.runs.resize(d.runs.size());
  for (std::size_t i = 0; i < d.runs.size(); ++i) {
    const auto& r = d.runs[i];
    auto& info = m.runs[i];
    if (!(r.config.A_tilde > 0.0)) continue;
    info.vibrated = true;
    info.readable = reads_scan_minimum(r.Gamma, r.f_tilde, fit);
    info.group = m.group_of.at({decade_key(r.config.p_tilde), restitution_key(r.config.e_n)});
    const auto sk = std::tuple{decade_key(r.config.p_tilde), restitution_key(r.config.e_n), decade_key(r.config.A_tilde)};
    if (!m.scan_of.count(sk)) {
      const std::size_t next = m.scan_of.size();
      m.scan_of[sk] = next;
    }
    info.scan = m.scan_of.at(sk);
    info.x = std::log10(r.config.A_tilde * r.config.A_tilde);
  }
  // Each group's range of log10 A_tilde^2: over its readable runs (over all its runs when none is).
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    bool readable = false;
    for (const auto& info : m.runs) readable = readable || (info.group == g && info.readable);
    bool first = true;
    for (const auto& info : m.runs) {
      if (info.group != g || (readable && !info.readable)) continue;
      m.groups[g].x_lo = first ? info.x : std::min(m.groups[g].x_lo, info.x);
      m.groups[g].x_hi = first ? info.x : std::max(m.groups[g].x_hi, info.x);
      first = false;
    }
  }
  return m;
}

std::size_t group_of(const DesignModel& m, double p, double e) {
  const auto it = m.group_of.find({decade_key(p), restitution_key(e)});
  return it == m.group_of.end() ? none : it->second;
}

// ---------------------------------------------------------------------------------------------
// The linearised model of stages (b) - (c) at the current fit.

// The variance of the least of k normal values of one mean and unit variance (k = 1 - 10; beyond, the
// last): a scan's mu_min is the lowest of its readable runs, and each run more makes it less scattered.
double min_variance_factor(std::size_t k) {
  static constexpr double v[] = {1.0, 1.0, 0.6817, 0.5595, 0.4917, 0.4475, 0.4159, 0.3919, 0.3729, 0.3574, 0.3443};
  return v[std::min<std::size_t>(k, 10)];
}

// One point of a sigmoid: a scan's mu_min.
struct Point {
  std::size_t scan = none;
  double x = 0.0;        // log10 A_tilde^2
  double sigma2 = 0.0;   // the variance of one run there
  std::size_t runs = 1;  // readable runs of the scan done (or chosen)
  double weight() const { return 1.0 / (sigma2 * min_variance_factor(runs)); }
};

struct GroupState {
  std::vector<Point> points;
  std::vector<double> z;      // the fitted log10 A*^2, or samples of the values the data leave open
  double cap = 0.0;           // the width of the fit's bounds over the design's range

  // With one more readable run: a new point for a new scan, or one more run of a scan it has.
  GroupState with(std::size_t scan, double x, double sigma2) const {
    GroupState g = *this;
    for (auto& p : g.points)
      if (p.scan == scan) {
        ++p.runs;
        return g;
      }
    g.points.push_back({scan, x, sigma2, 1});
    return g;
  }
};

struct GroupPrediction {
  double mean_log_width = 0.0;  // over the z samples
  double p_identifiable = 0.0;  // fraction of the samples where it is identifiable
  double se = 0.0;              // geometric mean standard error over those samples
};

struct Model {
  const DesignModel* design = nullptr;
  double mu_s0 = 0.0;
  double s2 = 1.0;              // pooled residual variance of the sigmoid fits
  double p_ref = 1e-3;
  std::vector<GroupState> groups;
};

// d mu_min / d log10 A*^2 of the fit's sigmoid, by central differences of its one formula.
double sigmoid_slope(double x, double z, double mu_s0) {
  constexpr double h = 1e-5;
  return (sigmoid_mu_min(x, z + h, mu_s0) - sigmoid_mu_min(x, z - h, mu_s0)) / (2.0 * h);
}

// The predicted 95 % width of a group's log10 A*^2 (its mean log over the z samples); the width of its
// bounds where the fit would not call it identifiable.
GroupPrediction predict_group(const Model& m, const GroupState& g) {
  GroupPrediction out;
  const std::size_t n = g.points.size();
  double lo = 0.0, hi = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    lo = k ? std::min(lo, g.points[k].x) : g.points[k].x;
    hi = k ? std::max(hi, g.points[k].x) : g.points[k].x;
  }
  const double t = n >= 2 ? student_t_quantile(0.975, static_cast<double>(n - 1)) : 0.0;
  double sum_log_se = 0.0;
  std::size_t identifiable = 0;
  for (double z : g.z) {
    double width = g.cap;
    if (n >= 2) {
      double F = 0.0;
      for (const auto& p : g.points) F += std::pow(sigmoid_slope(p.x, z, m.mu_s0), 2) * p.weight();
      if (F > 0.0) {
        const double se = std::sqrt(m.s2 / F);
        const bool inside = z >= lo - identifiable_margin && z <= hi + identifiable_margin;
        if (inside && t * se <= (hi - lo) + 2.0 * sigmoid_margin) {
          width = std::min(2.0 * z975 * se, g.cap);
          ++identifiable;
          sum_log_se += std::log(se);
        }
      }
    }
    out.mean_log_width += std::log(std::max(width, 1e-12));
  }
  out.mean_log_width /= static_cast<double>(g.z.size());
  out.p_identifiable = static_cast<double>(identifiable) / static_cast<double>(g.z.size());
  out.se = identifiable ? std::exp(sum_log_se / static_cast<double>(identifiable)) : 0.0;
  return out;
}

// log(width of beta) + log(width of log10 A2_over_p_half) of one e_n from its groups' predictions
// (fit_restitution: a weighted line through the identifiable log10 A*^2 against log10 p_tilde; its own
// residual variance is taken at its expectation, 1).
double predict_restitution(const Model& m, const EnInfo& en, const std::vector<GroupPrediction>& groups) {
  double S = 0.0, Sx = 0.0, Sxx = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < en.groups.size(); ++k) {
    const auto& p = groups[k];
    if (p.p_identifiable < 0.5 || !(p.se > 0.0)) continue;
    const double w = 1.0 / (p.se * p.se), x = std::log10(m.design->groups[en.groups[k]].p_tilde);
    S += w;
    Sx += w * x;
    Sxx += w * x * x;
    ++n;
  }
  const double det = S * Sxx - Sx * Sx;
  if (n < 3 || !(det > 0.0)) return std::log(beta_cap) + std::log(log10_h_cap);
  const double var_beta = S / det;
  const double lp = std::log10(m.p_ref);
  // log10 h = log10 C + (beta - 1) lp: var = [1, lp] M^-1 [1, lp]^T with M^-1 = [[Sxx, -Sx], [-Sx, S]]/det.
  const double var_h = (Sxx - 2.0 * lp * Sx + lp * lp * S) / det;
  const double w_beta = std::min(2.0 * z975 * std::sqrt(var_beta), beta_cap);
  const double w_h = std::min(2.0 * z975 * std::sqrt(std::max(var_h, 0.0)), log10_h_cap);
  return std::log(std::max(w_beta, 1e-12)) + std::log(std::max(w_h, 1e-12));
}

std::optional<double> width_of(const std::optional<double>& lo, const std::optional<double>& hi) {
  if (!lo || !hi) return std::nullopt;
  return *hi - *lo;
}

std::vector<DatasetRow> done_rows(const std::vector<RunOutcome>& outcomes) {
  std::vector<DatasetRow> rows;
  for (const auto& o : outcomes)
    if (o.state == RunState::done && o.row) rows.push_back(*o.row);
  return rows;
}

CalibrationOptions staged_options(const CalibrationOptions& o) {
  CalibrationOptions s = o;
  s.joint = false;
  s.bootstrap = 0;
  s.note = nullptr;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

ParameterWidths parameter_widths(const StagedFit& fit, const SweepDesign& design) {
  const auto m = build_model(design, {});
  ParameterWidths w;
  w.fitted = true;
  const LeastSquaresResult* mu = fit.mu_of_I.better == "power" ? &*fit.mu_of_I.power
                                 : fit.mu_of_I.better == "jfp" ? &*fit.mu_of_I.jfp
                                                               : nullptr;
  if (mu) w.mu_s0 = width_of(mu->at("mu_s").ci_lo, mu->at("mu_s").ci_hi);
  for (const auto& g : m.groups) {
    ParameterWidths::Sigmoid s{g.p_tilde, g.e_n, std::nullopt};
    for (const auto& f : fit.sigmoids)
      if (group_of(m, f.p_tilde, f.e_n) == group_of(m, g.p_tilde, g.e_n) && f.identifiable)
        s.log10_A2_star = width_of(f.fit.parameters[0].ci_lo, f.fit.parameters[0].ci_hi);
    w.sigmoids.push_back(s);
  }
  for (const auto& e : m.en) {
    ParameterWidths::Restitution r{e.e_n, std::nullopt, std::nullopt};
    for (const auto& f : fit.by_en)
      if (restitution_key(f.e_n) == restitution_key(e.e_n) && f.identifiable) {
        r.beta = width_of(f.beta_lo, f.beta_hi);
        r.log10_A2_over_p_half = width_of(f.log10_h_lo, f.log10_h_hi);
      }
    w.by_en.push_back(r);
  }
  return w;
}

std::vector<std::size_t> coarse_start(const SweepDesign& d, const AdaptiveOptions& o) {
  if (o.coarse_levels < 2)
    throw InputError("coarse_levels", "got " + std::to_string(o.coarse_levels) + "; allowed: an integer >= 2");
  std::set<std::size_t> chosen;
  for (std::size_t i = 0; i < d.runs.size(); ++i)
    if (!(d.runs[i].config.A_tilde > 0.0)) chosen.insert(i);
  if (chosen.empty())
    throw InputError("config", d.origin + ": adaptive sampling needs unvibrated runs (A_tilde = 0) in the design: "
                                          "mu_s0, which every fit needs, comes from them");
  // Scan families: (block, e_n, p_tilde, I, seed); in each, the scans the fit can read, by amplitude.
  std::map<std::tuple<std::size_t, long long, long long, double, std::uint64_t>, std::vector<const Scan*>> families;
  for (const auto& s : d.scans)
    families[{s.block, restitution_key(s.e_n), decade_key(s.p_tilde), s.I, s.seed}].push_back(&s);
  for (auto& [key, scans] : families) {
    std::vector<std::pair<const Scan*, std::size_t>> readable;  // scan, its readable run of lowest f_tilde
    for (const auto* s : scans) {
      std::size_t best = none;
      for (auto i : s->runs)
        if (reads_scan_minimum(d.runs[i].Gamma, d.runs[i].f_tilde, o.fit) &&
            (best == none || d.runs[i].f_tilde < d.runs[best].f_tilde))
          best = i;
      if (best != none) readable.emplace_back(s, best);
    }
    std::stable_sort(readable.begin(), readable.end(),
                     [](const auto& a, const auto& b) { return a.first->A_tilde < b.first->A_tilde; });
    const std::size_t n = readable.size();
    if (n == 0) continue;
    const std::size_t m = std::min(o.coarse_levels, n);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = m == 1 ? 0 : static_cast<std::size_t>(std::llround(static_cast<double>(j * (n - 1)) /
                                                                                static_cast<double>(m - 1)));
      chosen.insert(readable[k].second);
    }
  }
  return {chosen.begin(), chosen.end()};
}

namespace {

// The criterion model's group states at the current fit: each (p_tilde, e_n) group's points (one per scan minimum,
// with the readable runs done in its scan) and its fitted A*^2, or samples of the range the data leave open.
void set_group_states(Model& m, const DesignModel& dm, const StagedFit& fit, const SweepDesign& d,
                      const std::vector<RunOutcome>& outcomes) {
  std::vector<std::size_t> readable_done(dm.scan_of.size(), 0);
  for (std::size_t i = 0; i < d.runs.size(); ++i)
    if (outcomes[i].state == RunState::done && dm.runs[i].readable) ++readable_done[dm.runs[i].scan];
  m.groups.resize(dm.groups.size());
  std::vector<std::vector<const ScanMinimum*>> minima(dm.groups.size());
  for (const auto& s : fit.minima) {
    const auto g = group_of(dm, s.p_tilde, s.e_n);
    const auto it = dm.scan_of.find({decade_key(s.p_tilde), restitution_key(s.e_n), decade_key(s.A_tilde)});
    if (g == none || it == dm.scan_of.end()) continue;
    m.groups[g].points.push_back({it->second, std::log10(s.A_tilde * s.A_tilde), s.stderr_ * s.stderr_,
                                  std::max<std::size_t>(readable_done[it->second], 1)});
    minima[g].push_back(&s);
  }
  for (std::size_t g = 0; g < dm.groups.size(); ++g) {
    auto& st = m.groups[g];
    const auto& info = dm.groups[g];
    st.cap = (info.x_hi - info.x_lo) + 2.0 * sigmoid_margin;
    for (const auto& f : fit.sigmoids)
      if (group_of(dm, f.p_tilde, f.e_n) == g && f.identifiable && f.fit.parameters[0].ci_lo)
        st.z = {f.fit.parameters[0].value};
    if (!st.z.empty()) continue;
    // Not identifiable: A*^2 lies above the last point above the sigmoid's half point and below the first
    // point under it (read, as fit_sigmoid reads it, from w = mu_min/mu_s0 of the scan's group through its gates).
    double lo = info.x_lo - identifiable_margin, hi = info.x_hi + identifiable_margin;
    bool above = false, below = false;
    for (const auto* s : minima[g]) {
      const double x = std::log10(s->A_tilde * s->A_tilde);
      if (s->open <= 0.05) continue;  // the gates closed there: it says nothing of S
      const double mu0 = s->mu_s0 > 0.0 ? s->mu_s0 : fit.mu_s0;
      if (s->mu_min >= mu0 * (1.0 - 0.5 * std::clamp(s->open, 0.0, 1.0))) {
        lo = above ? std::max(lo, x) : x;
        above = true;
      } else {
        hi = below ? std::min(hi, x) : x;
        below = true;
      }
    }
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-9) {
      st.z = {0.5 * (lo + hi)};
    } else {
      for (int k = 0; k < open_samples; ++k) st.z.push_back(lo + (hi - lo) * k / (open_samples - 1.0));
    }
  }
}

}  // namespace

Selection select_runs(const SweepDesign& d, const std::vector<RunOutcome>& outcomes, const AdaptiveOptions& o,
                      std::size_t count, const std::vector<std::size_t>& excluded) {
  if (outcomes.size() != d.runs.size())
    throw std::invalid_argument("select_runs: one outcome per design run is needed");
  const auto dm = build_model(d, o.fit);
  const auto rows = done_rows(outcomes);
  const StagedFit fit = fit_staged(rows, staged_options(o.fit));
  Selection sel;
  sel.widths = parameter_widths(fit, d);

  Model m;
  m.design = &dm;
  m.mu_s0 = fit.mu_s0;
  m.p_ref = o.fit.p_tilde_ref;
  {
    double rss = 0.0, dof = 0.0;
    for (const auto& s : fit.sigmoids)
      if (s.n >= 2) {
        rss += s.fit.rss;
        dof += static_cast<double>(s.n - 1);
      }
    m.s2 = dof > 0.0 ? std::max(rss / dof, 1e-6) : 1.0;
  }
  // Each run's expected variance: the median stderr of the done runs at its p_tilde (else of all), floored.
  std::map<long long, std::vector<double>> by_p;
  std::vector<double> all;
  for (const auto& r : rows) {
    by_p[decade_key(r.p_tilde)].push_back(r.mu_stderr);
    all.push_back(r.mu_stderr);
  }
  auto variance_of = [&](std::size_t i) {
    const auto it = by_p.find(decade_key(d.runs[i].config.p_tilde));
    const double s = it != by_p.end() ? rheology::median(it->second) : all.empty() ? o.fit.min_stderr : rheology::median(all);
    const double sigma = std::max(s, o.fit.min_stderr);
    return sigma * sigma;
  };

  set_group_states(m, dm, fit, d, outcomes);
  std::vector<bool> represented(dm.scan_of.size(), false);
  for (const auto& g : m.groups)
    for (const auto& p : g.points) represented[p.scan] = true;

  // The candidates: pending runs not excluded. A scan without a mu_min yet is represented by its readable
  // run of lowest f_tilde (the one with the most weakening, by the law's frequency gate); a scan with one
  // gains from each readable run more (its minimum is less scattered); other runs bring nothing.
  std::vector<bool> available(d.runs.size(), false);
  for (std::size_t i = 0; i < d.runs.size(); ++i) available[i] = outcomes[i].state == RunState::pending;
  for (auto i : excluded)
    if (i < available.size()) available[i] = false;
  auto representative = [&](std::size_t scan) {
    std::size_t best = none;
    for (std::size_t i = 0; i < d.runs.size(); ++i)
      if (available[i] && dm.runs[i].scan == scan && dm.runs[i].readable &&
          (best == none || d.runs[i].f_tilde < d.runs[best].f_tilde))
        best = i;
    return best;
  };

  std::vector<GroupPrediction> before(dm.groups.size());
  for (std::size_t g = 0; g < dm.groups.size(); ++g) before[g] = predict_group(m, m.groups[g]);
  auto en_predictions = [&](std::size_t e, std::size_t changed, const GroupPrediction& p) {
    std::vector<GroupPrediction> v;
    for (auto g : dm.en[e].groups) v.push_back(g == changed ? p : before[g]);
    return v;
  };
  std::vector<double> en_before(dm.en.size());
  for (std::size_t e = 0; e < dm.en.size(); ++e) en_before[e] = predict_restitution(m, dm.en[e], en_predictions(e, none, {}));

  for (std::size_t pick = 0; pick < count; ++pick) {
    std::vector<std::size_t> rep(dm.scan_of.size(), none);
    for (std::size_t sc = 0; sc < rep.size(); ++sc)
      if (!represented[sc]) rep[sc] = representative(sc);
    std::size_t best = none;
    double best_gain = 0.0;
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      if (!available[i]) continue;
      double gain = 0.0;
      const auto& info = dm.runs[i];
      if (info.vibrated && info.readable && (represented[info.scan] || rep[info.scan] == i)) {
        const auto g = info.group;
        const auto e = dm.groups[g].en;
        const auto after = predict_group(m, m.groups[g].with(info.scan, info.x, variance_of(i)));
        gain = (before[g].mean_log_width - after.mean_log_width) +
               (en_before[e] - predict_restitution(m, dm.en[e], en_predictions(e, g, after)));
      }
      if (best == none || gain > best_gain + 1e-12 * std::max(1.0, std::abs(best_gain))) {
        best = i;
        best_gain = gain;
      }
    }
    if (best == none) break;
    sel.runs.push_back(best);
    sel.criterion.push_back(best_gain);
    available[best] = false;
    const auto& info = dm.runs[best];
    if (info.vibrated && info.readable) {
      auto& st = m.groups[info.group];
      st = st.with(info.scan, info.x, variance_of(best));
      represented[info.scan] = true;
      before[info.group] = predict_group(m, st);
      const auto e = dm.groups[info.group].en;
      en_before[e] = predict_restitution(m, dm.en[e], en_predictions(e, none, {}));
    }
  }
  return sel;
}

void validate_adaptive(const SweepDesign& d, const AdaptiveOptions& o) {
  if (o.batch < 1) throw InputError("batch", "got 0; allowed: an integer >= 1 (the workers)");
  const auto coarse = coarse_start(d, o);
  if (o.budget < coarse.size())
    throw InputError("budget", "got " + std::to_string(o.budget) + "; allowed: >= " + std::to_string(coarse.size()) +
                                   ", the coarse start's runs (every unvibrated run and " +
                                   std::to_string(o.coarse_levels) + " amplitude levels per Gamma-scan family)");
}

AdaptiveResult run_adaptive(const SweepDesign& d, RunSource& source, const AdaptiveOptions& o) {
  validate_adaptive(d, o);
  const auto coarse = coarse_start(d, o);
  AdaptiveResult result;
  std::vector<AdaptiveRound> rounds;
  std::error_code ec;
  if (!o.log_path.empty() && fs::exists(o.log_path, ec)) rounds = read_adaptive_log(o.log_path, d);

  auto outcomes = source.outcomes();
  auto counted = [&] {
    std::size_t n = 0;
    for (const auto& x : outcomes) n += x.state != RunState::pending;
    return n;
  };
  std::set<std::size_t> excluded;
  std::set<std::size_t> chosen_all;
  auto run_round = [&](const std::vector<std::size_t>& runs) {
    std::vector<std::size_t> todo;
    for (auto i : runs)
      if (outcomes[i].state == RunState::pending) todo.push_back(i);
    if (!todo.empty()) source.run(todo);
    outcomes = source.outcomes();
    for (auto i : todo)
      if (outcomes[i].state == RunState::pending) {
        excluded.insert(i);
        result.notes.push_back("run " + d.runs[i].name + " is still pending after its round (busy in another "
                               "process?): not chosen again in this session");
      }
  };
  // A new round: logged (so that a killed session resumes it), reported, then run.
  auto start_round = [&](AdaptiveRound r) {
    rounds.push_back(std::move(r));
    const auto& added = rounds.back();
    ++result.rounds_this_session;
    chosen_all.insert(added.runs.begin(), added.runs.end());
    write_log(o.log_path, d, o, coarse, rounds, nullptr, nullptr);
    if (o.on_round) o.on_round(added);
    run_round(added.runs);
  };
  for (const auto& r : rounds) chosen_all.insert(r.runs.begin(), r.runs.end());

  // An unfinished round of an earlier session first, as it was chosen.
  if (!rounds.empty()) run_round(rounds.back().runs);
  // The coarse start.
  if (rounds.empty()) {
    AdaptiveRound r;
    r.round = 0;
    r.kind = "coarse";
    r.done_before = counted();
    for (auto i : coarse)
      if (outcomes[i].state == RunState::pending) {
        r.runs.push_back(i);
        r.names.push_back(d.runs[i].name);
      }
    try {
      r.widths = parameter_widths(fit_staged(done_rows(outcomes), staged_options(o.fit)), d);
    } catch (const std::runtime_error&) {
      r.widths.fitted = false;  // nothing unvibrated done yet
    }
    start_round(std::move(r));
  }

  for (;;) {
    const std::size_t n = counted();
    if (n >= o.budget) {
      result.budget_reached = true;
      break;
    }
    std::vector<std::size_t> ex(excluded.begin(), excluded.end());
    Selection sel;
    try {
      sel = select_runs(d, outcomes, o, std::min(o.batch, o.budget - n), ex);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("adaptive sampling: no fit after the coarse start: ") + e.what());
    }
    if (sel.runs.empty()) {
      result.exhausted = true;
      break;
    }
    AdaptiveRound r;
    r.round = rounds.size();
    r.kind = "adaptive";
    r.done_before = n;
    r.runs = sel.runs;
    for (auto i : sel.runs) r.names.push_back(d.runs[i].name);
    r.criterion = sel.criterion;
    r.widths = sel.widths;
    start_round(std::move(r));
  }
  if (!result.exhausted) {
    result.exhausted = true;
    for (std::size_t i = 0; i < outcomes.size(); ++i)
      if (outcomes[i].state == RunState::pending && !excluded.count(i)) result.exhausted = false;
  }
  for (const auto& x : outcomes) {
    result.done += x.state == RunState::done;
    result.failed += x.state == RunState::failed;
  }
  for (auto i : chosen_all)
    if (outcomes[i].state == RunState::failed) result.chosen_failed.push_back(i);
  AdaptiveRound final_round;
  final_round.round = rounds.size();
  final_round.kind = "final";
  final_round.done_before = counted();
  try {
    final_round.widths = parameter_widths(fit_staged(done_rows(outcomes), staged_options(o.fit)), d);
  } catch (const std::runtime_error&) {
    final_round.widths.fitted = false;
  }
  write_log(o.log_path, d, o, coarse, rounds, &final_round, &result);
  if (o.on_round) o.on_round(final_round);
  result.rounds = std::move(rounds);
  result.rounds.push_back(std::move(final_round));
  return result;
}

}  // namespace vibrheo::calibration

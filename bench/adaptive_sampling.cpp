// The adaptive-sampling study (bench/adaptive-sampling runs it; docs/calibration.md "Adaptive sampling"):
// how many runs adaptive sampling needs to reach the interval widths of the full grid.
//
//   vibrheo_bench_adaptive_sampling --design FILE [--design FILE ...] [--seeds N] [--tolerance T]
//       [--stderr-lo A] [--stderr-hi B] [--reference DIR [--reference-design FILE]] [--json]
//
// For each sweep file (the full grid) and each noise draw: every run's result is drawn from the law
// (rheology's "paper figures" default) with the DEM's noise (mu_stderr uniform in [A, B], normal noise of that
// sd: calibration::SyntheticSource). The full grid's staged fit gives the target widths (95 %, linearised) of
// log10 A*^2 per (p_tilde, e_n), beta and log10 A2_over_p_half per e_n, and mu_s0. Then three orders of the
// same runs: adaptive sampling (calibration::run_adaptive, one run per round), the sweep file's order (a plain
// sweep with --design-order), and random orders; for each, the runs after which every width of a family is at
// most (1 + T) times the full grid's (each family alone, then all of them). With --reference, the same on a
// real sweep folder (read only): its recorded runs are the full grid and the replay oracle.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "vibrheo/calibration/adaptive.hpp"
#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"

namespace cal = vibrheo::calibration;
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

const std::vector<std::string> families{"log10_A2_star", "beta", "log10_A2_over_p_half", "mu_s0", "all"};

// Whether the widths of one family are all within (1 + tol) of the target's (parameters the target does
// not determine are left out).
bool reached(const cal::ParameterWidths& w, const cal::ParameterWidths& target, const std::string& family, double tol) {
  if (!w.fitted) return false;
  auto ok = [tol](const std::optional<double>& x, const std::optional<double>& t) {
    return !t || (x && *x <= (1.0 + tol) * *t);
  };
  const bool all = family == "all";
  if ((all || family == "mu_s0") && !ok(w.mu_s0, target.mu_s0)) return false;
  if (all || family == "log10_A2_star")
    for (std::size_t g = 0; g < target.sigmoids.size(); ++g)
      if (!ok(w.sigmoids[g].log10_A2_star, target.sigmoids[g].log10_A2_star)) return false;
  for (std::size_t e = 0; e < target.by_en.size(); ++e) {
    if ((all || family == "beta") && !ok(w.by_en[e].beta, target.by_en[e].beta)) return false;
    if ((all || family == "log10_A2_over_p_half") &&
        !ok(w.by_en[e].log10_A2_over_p_half, target.by_en[e].log10_A2_over_p_half))
      return false;
  }
  return true;
}

// Widths after each number of runs: (runs done, widths).
using Trajectory = std::vector<std::pair<std::size_t, cal::ParameterWidths>>;

std::size_t runs_to_reach(const Trajectory& t, const cal::ParameterWidths& target, const std::string& family,
                          double tol, std::size_t all_runs) {
  for (const auto& [n, w] : t)
    if (reached(w, target, family, tol)) return n;
  return all_runs;  // with every run the target is the fit itself
}

cal::ParameterWidths widths_of(const std::vector<cal::DatasetRow>& rows, const cal::SweepDesign& d) {
  try {
    return cal::parameter_widths(cal::fit_staged(rows), d);
  } catch (const std::runtime_error&) {
    return {};  // no unvibrated run yet
  }
}

Trajectory prefix_trajectory(const std::vector<cal::DatasetRow>& rows, const std::vector<std::size_t>& order,
                             const cal::SweepDesign& d) {
  Trajectory t;
  std::vector<cal::DatasetRow> prefix;
  for (auto i : order) {
    prefix.push_back(rows[i]);
    t.emplace_back(prefix.size(), widths_of(prefix, d));
  }
  return t;
}

Trajectory adaptive_trajectory(const cal::SweepDesign& d, cal::RunSource& source, std::size_t* coarse) {
  cal::AdaptiveOptions o;
  o.budget = d.runs.size();
  o.batch = 1;
  *coarse = cal::coarse_start(d, o).size();
  const auto r = cal::run_adaptive(d, source, o);
  Trajectory t;
  for (std::size_t k = 1; k < r.rounds.size(); ++k)  // round k was chosen from the fit after round k-1's runs
    t.emplace_back(r.rounds[k].done_before, r.rounds[k].widths);
  return t;
}

// A source that replays a table of rows (the records of a real sweep folder).
class TableSource final : public cal::RunSource {
public:
  explicit TableSource(std::vector<cal::DatasetRow> rows) : rows_(std::move(rows)), done_(rows_.size(), false) {}
  std::vector<cal::RunOutcome> outcomes() override {
    std::vector<cal::RunOutcome> out(rows_.size());
    for (std::size_t i = 0; i < rows_.size(); ++i)
      if (done_[i]) out[i] = {cal::RunState::done, rows_[i]};
    return out;
  }
  void run(const std::vector<std::size_t>& runs) override {
    for (auto i : runs) done_.at(i) = true;
  }

private:
  std::vector<cal::DatasetRow> rows_;
  std::vector<bool> done_;
};

// The design restricted to some of its runs (their scans renumbered).
cal::SweepDesign restricted(const cal::SweepDesign& d, const std::vector<std::size_t>& keep) {
  cal::SweepDesign r = d;
  r.runs.clear();
  r.scans.clear();
  std::map<std::size_t, std::size_t> index;
  for (auto i : keep) {
    index[i] = r.runs.size();
    r.runs.push_back(d.runs[i]);
  }
  for (const auto& s : d.scans) {
    cal::Scan t = s;
    t.runs.clear();
    for (auto i : s.runs)
      if (index.count(i)) t.runs.push_back(index[i]);
    if (!t.runs.empty()) r.scans.push_back(t);
  }
  return r;
}

struct Stats {
  std::vector<std::size_t> per_seed;
  ordered_json json() const {
    auto v = per_seed;
    std::sort(v.begin(), v.end());
    const double median = v.size() % 2 ? static_cast<double>(v[v.size() / 2])
                                       : 0.5 * static_cast<double>(v[v.size() / 2 - 1] + v[v.size() / 2]);
    return {{"median", median}, {"min", v.front()}, {"max", v.back()}, {"per_seed", per_seed}};
  }
  std::string text() const {
    auto v = per_seed;
    std::sort(v.begin(), v.end());
    const double median = v.size() % 2 ? static_cast<double>(v[v.size() / 2])
                                       : 0.5 * static_cast<double>(v[v.size() / 2 - 1] + v[v.size() / 2]);
    char b[64];
    if (v.front() == v.back())
      std::snprintf(b, sizeof b, "%g", median);
    else
      std::snprintf(b, sizeof b, "%g [%zu-%zu]", median, v.front(), v.back());
    return b;
  }
};

struct DesignResult {
  std::string label, file;
  std::size_t runs = 0, coarse = 0;
  std::map<std::string, std::map<std::string, Stats>> orders;  // order -> family -> stats
  std::string note;
};

void add(DesignResult& out, const std::string& order, const Trajectory& t, const cal::ParameterWidths& target,
         double tol) {
  for (const auto& f : families) out.orders[order][f].per_seed.push_back(runs_to_reach(t, target, f, tol, out.runs));
}

ordered_json widths_json(const cal::ParameterWidths& w) {
  auto opt = [](const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
  ordered_json j;
  j["mu_s0"] = opt(w.mu_s0);
  auto& s = j["log10_A2_star"] = ordered_json::array();
  for (const auto& g : w.sigmoids) s.push_back({{"p_tilde", g.p_tilde}, {"e_n", g.e_n}, {"width", opt(g.log10_A2_star)}});
  auto& e = j["by_en"] = ordered_json::array();
  for (const auto& r : w.by_en)
    e.push_back({{"e_n", r.e_n}, {"beta", opt(r.beta)}, {"log10_A2_over_p_half", opt(r.log10_A2_over_p_half)}});
  return j;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app("Adaptive sampling against the full grid: runs needed to reach the full grid's interval widths");
  std::vector<std::string> designs;
  std::string reference, reference_design;
  std::size_t seeds = 5, random_orders = 1;
  double tol = 0.1, stderr_lo = 0.002, stderr_hi = 0.004;
  bool json = false;
  app.add_option("--design", designs, "Sweep file: the full grid (synthetic results); repeatable");
  app.add_option("--seeds", seeds, "Noise draws per design")->check(CLI::Range(1, 1000));
  app.add_option("--random-orders", random_orders, "Random orders per noise draw")->check(CLI::Range(0, 1000));
  app.add_option("--tolerance", tol, "Reached: every width at most (1 + T) times the full grid's")->check(CLI::Range(0.0, 10.0));
  app.add_option("--stderr-lo", stderr_lo, "Lowest mu_stderr of a synthetic run")->check(CLI::PositiveNumber);
  app.add_option("--stderr-hi", stderr_hi, "Highest mu_stderr of a synthetic run")->check(CLI::PositiveNumber);
  app.add_option("--reference", reference, "A real sweep folder (read only): its recorded runs as the full grid");
  app.add_option("--reference-design", reference_design, "The sweep file of --reference (default data/reference-sweep.toml)");
  app.add_flag("--json", json, "Print one JSON object");
  CLI11_PARSE(app, argc, argv);
  if (stderr_hi < stderr_lo) throw std::invalid_argument("--stderr-hi must be >= --stderr-lo");

  const auto law = vibrheo::rheology::VibrationLawParameters::paper_figures();
  std::vector<DesignResult> results;
  for (const auto& file : designs) {
    const auto d = cal::read_sweep_file(file);
    DesignResult out;
    out.file = file;
    out.label = d.settings.name.empty() ? fs::path(file).stem().string() : d.settings.name;
    out.runs = d.runs.size();
    for (std::size_t seed = 1; seed <= seeds; ++seed) {
      cal::SyntheticSource source(d, law, seed, stderr_lo, stderr_hi);
      std::vector<cal::DatasetRow> rows;
      for (std::size_t i = 0; i < d.runs.size(); ++i) rows.push_back(source.row(i));
      const auto target = widths_of(rows, d);
      add(out, "adaptive", adaptive_trajectory(d, source, &out.coarse), target, tol);
      std::vector<std::size_t> order(d.runs.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      add(out, "design order", prefix_trajectory(rows, order, d), target, tol);
      std::mt19937_64 rng(1000 + seed);
      for (std::size_t k = 0; k < random_orders; ++k) {
        std::shuffle(order.begin(), order.end(), rng);
        add(out, "random order", prefix_trajectory(rows, order, d), target, tol);
      }
    }
    results.push_back(std::move(out));
  }

  ordered_json ref_json;
  if (!reference.empty()) {
    ::setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);  // read only: never lock a running sweep's records
    const auto d = cal::read_sweep_file(reference_design.empty() ? "data/reference-sweep.toml" : reference_design);
    std::vector<std::size_t> keep;
    std::vector<cal::DatasetRow> rows;
    for (std::size_t i = 0; i < d.runs.size(); ++i) {
      const auto record = fs::path(reference) / "runs" / (d.runs[i].name + ".h5");
      std::error_code ec;
      if (!fs::exists(record, ec)) continue;
      try {
        rows.push_back(cal::read_run_row(record.string()));
        keep.push_back(i);
      } catch (const std::exception&) {
        // being written, or corrupt: not part of the study
      }
    }
    const auto sub = restricted(d, keep);
    DesignResult out;
    out.file = reference;
    out.label = "real: " + reference;
    out.runs = sub.runs.size();
    ref_json["folder"] = reference;
    ref_json["design_runs"] = d.runs.size();
    ref_json["recorded_runs"] = sub.runs.size();
    const auto target = widths_of(rows, sub);
    bool any = false;
    for (const auto& s : target.sigmoids) any = any || s.log10_A2_star.has_value();
    ref_json["target_widths"] = widths_json(target);
    if (!any || sub.runs.empty()) {
      out.note = "not possible yet: " + std::to_string(sub.runs.size()) + " of " + std::to_string(d.runs.size()) +
                 " runs recorded, and they determine no A*^2 (the study needs a sweep whose recorded runs identify "
                 "the amplitude sigmoids)";
      ref_json["note"] = out.note;
    } else {
      TableSource source(rows);
      add(out, "adaptive", adaptive_trajectory(sub, source, &out.coarse), target, tol);
      std::vector<std::size_t> order(sub.runs.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      add(out, "design order", prefix_trajectory(rows, order, sub), target, tol);
    }
    results.push_back(std::move(out));
  }

  if (json) {
    ordered_json j;
    j["settings"] = {{"law", "rheology paper figures default"},
                     {"stderr", {stderr_lo, stderr_hi}},
                     {"seeds", seeds},
                     {"random_orders", random_orders},
                     {"tolerance", tol},
                     {"batch", 1}};
    auto& list = j["designs"] = ordered_json::array();
    for (const auto& r : results) {
      ordered_json dj = {{"label", r.label}, {"file", r.file}, {"runs", r.runs}, {"coarse_start", r.coarse}};
      if (!r.note.empty()) dj["note"] = r.note;
      for (const auto& [order, fams] : r.orders)
        for (const auto& [f, s] : fams) dj["runs_to_reach"][order][f] = s.json();
      list.push_back(dj);
    }
    if (!ref_json.is_null()) j["reference"] = ref_json;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("Runs needed to reach the full grid's 95 %% interval widths (every width <= %.3g x the full grid's); "
              "one run per adaptive round\n",
              1.0 + tol);
  if (!designs.empty())
    std::printf("synthetic designs: results from the paper-figures law, mu_stderr uniform in [%g, %g], %zu noise "
                "draws (median [min-max])\n",
                stderr_lo, stderr_hi, seeds);
  if (!reference.empty())
    std::printf("real: the recorded runs of %s (of the design %s) are the full grid and the replay oracle: one "
                "order each, no noise draws\n",
                reference.c_str(), reference_design.empty() ? "data/reference-sweep.toml" : reference_design.c_str());
  std::printf("\n");
  std::printf("| design | runs | coarse start | order | log10 A*^2 | beta | log10 A2/p_half | mu_s0 | all |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& r : results) {
    if (!r.note.empty()) {
      std::printf("| %s | %zu | - | - | %s | | | | |\n", r.label.c_str(), r.runs, r.note.c_str());
      continue;
    }
    for (const char* order : {"adaptive", "design order", "random order"}) {
      const auto it = r.orders.find(order);
      if (it == r.orders.end()) continue;
      const auto& f = it->second;
      std::printf("| %s | %zu | %zu | %s | %s | %s | %s | %s | %s |\n", r.label.c_str(), r.runs, r.coarse, order,
                  f.at("log10_A2_star").text().c_str(), f.at("beta").text().c_str(),
                  f.at("log10_A2_over_p_half").text().c_str(), f.at("mu_s0").text().c_str(), f.at("all").text().c_str());
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}

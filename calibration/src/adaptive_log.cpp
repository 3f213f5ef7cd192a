// The adaptive sampling log: its JSON layout, written and read in one place (adaptive_log.hpp).
#include "adaptive_log.hpp"

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

using nlohmann::ordered_json;
using rheology::InputError;

namespace {

ordered_json widths_json(const ParameterWidths& w) {
  auto opt = [](const std::optional<double>& v) { return v ? ordered_json(*v) : ordered_json(nullptr); };
  ordered_json j;
  j["fitted"] = w.fitted;
  j["mu_s0"] = opt(w.mu_s0);
  ordered_json s = ordered_json::array();
  for (const auto& g : w.sigmoids) s.push_back({{"p_tilde", g.p_tilde}, {"e_n", g.e_n}, {"width", opt(g.log10_A2_star)}});
  j["log10_A2_star"] = s;
  ordered_json e = ordered_json::array();
  for (const auto& r : w.by_en)
    e.push_back({{"e_n", r.e_n}, {"beta", opt(r.beta)}, {"log10_A2_over_p_half", opt(r.log10_A2_over_p_half)}});
  j["by_en"] = e;
  return j;
}

ParameterWidths widths_from_json(const nlohmann::json& j) {
  auto opt = [](const nlohmann::json& v) { return v.is_null() ? std::optional<double>() : v.get<double>(); };
  ParameterWidths w;
  w.fitted = j.value("fitted", false);
  w.mu_s0 = opt(j.at("mu_s0"));
  for (const auto& g : j.at("log10_A2_star"))
    w.sigmoids.push_back({g.at("p_tilde").get<double>(), g.at("e_n").get<double>(), opt(g.at("width"))});
  for (const auto& r : j.at("by_en"))
    w.by_en.push_back({r.at("e_n").get<double>(), opt(r.at("beta")), opt(r.at("log10_A2_over_p_half"))});
  return w;
}

ordered_json round_json(const SweepDesign& d, const AdaptiveRound& r) {
  ordered_json runs = ordered_json::array();
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const auto& spec = d.runs[r.runs[k]];
    ordered_json j = {{"name", spec.name},
                      {"e_n", spec.config.e_n},
                      {"p_tilde", spec.config.p_tilde},
                      {"I", spec.config.I},
                      {"A_tilde", spec.config.A_tilde},
                      {"A2_over_p", spec.A2_over_p},
                      {"Gamma", spec.Gamma},
                      {"f_tilde", spec.f_tilde}};
    if (k < r.criterion.size()) j["criterion"] = r.criterion[k];
    runs.push_back(j);
  }
  ordered_json j = {{"round", r.round}, {"kind", r.kind}, {"done_before", r.done_before}, {"runs", runs}};
  j["widths"] = widths_json(r.widths);
  return j;
}

}  // namespace

void write_log(const std::string& path, const SweepDesign& d, const AdaptiveOptions& o,
               const std::vector<std::size_t>& coarse, const std::vector<AdaptiveRound>& rounds,
               const AdaptiveRound* final_round, const AdaptiveResult* result) {
  if (path.empty()) return;
  ordered_json j;
  j["format"] = "vibrheo-adaptive-1";
  j["sweep_file"] = o.sweep_file.empty() ? d.origin : o.sweep_file;
  j["design_runs"] = d.runs.size();
  j["budget"] = o.budget;
  j["batch"] = o.batch;
  j["coarse_levels"] = o.coarse_levels;
  j["criterion"] =
      "sum over log10 A*^2 per (p_tilde, e_n), beta and log10 A2_over_p_half per e_n of log(predicted 95 % interval "
      "width before / after the run), on the linearised sigmoid at the current staged fit; a parameter not "
      "identifiable counts with the width of its bounds (docs/calibration.md, Adaptive sampling)";
  ordered_json names = ordered_json::array();
  for (auto i : coarse) names.push_back(d.runs[i].name);
  j["coarse_start"] = names;
  ordered_json list = ordered_json::array();
  for (const auto& r : rounds) list.push_back(round_json(d, r));
  j["rounds"] = list;
  if (final_round && result) {
    j["final"] = {{"done", result->done},
                  {"failed", result->failed},
                  {"budget_reached", result->budget_reached},
                  {"exhausted", result->exhausted},
                  {"widths", widths_json(final_round->widths)}};
  }
  rheology::write_file_atomically(path, j.dump(2) + "\n");
}

std::vector<AdaptiveRound> read_adaptive_log(const std::string& path, const SweepDesign& d) {
  nlohmann::json j;
  try {
    std::ifstream in(path);
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError("log", path + ": unreadable (" + e.what() + "); move it away to start a new log");
  }
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < d.runs.size(); ++i) index[d.runs[i].name] = i;
  std::vector<AdaptiveRound> rounds;
  try {
    if (j.value("format", "") != "vibrheo-adaptive-1") throw std::runtime_error("not a vibrheo-adaptive-1 log");
    for (const auto& rj : j.at("rounds")) {
      AdaptiveRound r;
      r.round = rj.at("round").get<std::size_t>();
      r.kind = rj.at("kind").get<std::string>();
      r.done_before = rj.at("done_before").get<std::size_t>();
      for (const auto& run : rj.at("runs")) {
        const auto name = run.at("name").get<std::string>();
        const auto it = index.find(name);
        if (it == index.end())
          throw InputError("log", path + ": round " + std::to_string(r.round) + " chose run " + name +
                                      ", which the design of " + d.origin +
                                      " does not have (written for another sweep file); move it away or use "
                                      "another --out");
        r.runs.push_back(it->second);
        r.names.push_back(name);
        if (run.contains("criterion")) r.criterion.push_back(run.at("criterion").get<double>());
      }
      r.widths = widths_from_json(rj.at("widths"));
      rounds.push_back(std::move(r));
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("log", path + ": not an adaptive sampling log (" + e.what() + "); move it away to start a new log");
  }
  return rounds;
}

}  // namespace vibrheo::calibration

// Analysis of the speed-against-error study (bench/speed-vs-error runs the cells and calls this).
//
//   vibrheo_bench_speed_vs_error DIR [--json] [--scaling bench/results/scaling.json]
//
// Reads every run record DIR/*.h5, re-summarises each one's F_tau series over strain windows [0, W]
// (the same rule as every run: MSER-5 steady state, moving-block bootstrap) and compares mu with the
// reference (n2000-spc100 over its whole strain). Cost is particle-steps, and wall seconds at the engine's
// throughput for that N from the scaling benchmark (or the run's own recorded rate). A setting passes when
// |mu - mu_ref| < 1 % of mu_ref, it is within 2 combined standard errors of the reference, and its own error
// bar is at most 1.2 % of mu (so that "within 1 %" is a measurement, not luck: at strain 0.5 a 3 % error bar
// lands within 1 % one time in four; the reference's own bar is 1.05 %).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_common.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/run_record.hpp"

namespace fs = std::filesystem;
using namespace vibrheo;

namespace {

struct Row {
  std::string run;
  std::size_t grains = 0;
  double spc = 0.0, window = 0.0, mu = 0.0, err = 0.0, particle_steps = 0.0, wall_s = 0.0;
  bool pass = false;
  double rel = 0.0;
};

// Throughput by N from the scaling benchmark's JSON (an array of objects with grains, particle_steps_per_s).
std::map<std::size_t, double> read_scaling(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--scaling: cannot read " + path);
  nlohmann::json rows;
  try {
    rows = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("--scaling: " + path + " is not JSON: " + e.what());
  }
  std::map<std::size_t, double> out;
  for (const auto& r : rows) out[r.at("grains").get<std::size_t>()] = r.at("particle_steps_per_s").get<double>();
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app("Speed against error: mu and its error bar against cost from the study's run records");
  std::string dir, scaling_path = "bench/results/scaling.json";
  bool json = false;
  app.add_option("DIR", dir, "Folder of the study's run records (*.h5)")->required();
  app.add_flag("--json", json, "Print one JSON object");
  app.add_option("--scaling", scaling_path, "bench/scaling --json output: the one-core rate per N");
  CLI11_PARSE(app, argc, argv);
  const auto rates = read_scaling(scaling_path);
  std::vector<fs::path> records;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".h5") records.push_back(e.path());
  std::sort(records.begin(), records.end());
  std::vector<Row> rows;
  const std::vector<double> windows = {0.5, 1.0, 2.0, 3.0, 4.0, 6.0};
  for (const auto& path : records) {
    const auto rec = dem::read_run_record(path.string());
    const auto root = dem::h5::File::open_read(path.string()).root();
    const auto obs = root.open_group("observables");
    const double spc = root.open_group("parameters").attribute_double("steps_per_collision");
    const auto F = obs.open_group("F_tau").read_doubles("value");
    const auto Fn = obs.open_group("F_normal").read_doubles("value");
    const auto H = obs.open_group("H").read_doubles("value");
    const auto strain = obs.open_group("strain").read_doubles("value");
    const double F_p = rec.config.L * rec.config.L;
    const double v = rec.config.I * rec.summary.H_mean;  // only I is reported from it
    const double total_strain = strain.empty() ? 0.0 : strain.back();
    const double particles = rec.particle_steps_per_s * rec.wall_s / static_cast<double>(rec.steps);
    const auto it = rates.find(rec.config.n_particles);
    const double rate = it != rates.end() ? it->second : rec.particle_steps_per_s;
    for (const double W : windows) {
      if (W > total_strain + 1e-6) continue;
      std::vector<dem::ShearSample> samples;
      for (std::size_t k = 0; k < F.size() && strain[k] <= W + 1e-9; ++k) {
        dem::ShearSample s;
        s.strain = strain[k];
        s.F_tau = F[k];
        s.F_normal = Fn[k];
        s.H = H[k];
        samples.push_back(s);
      }
      const auto sum = dem::summarise_samples(samples, F_p, v, rec.config.seed);
      Row r;
      r.run = path.stem().string();
      r.grains = rec.config.n_particles;
      r.spc = spc;
      r.window = W;
      r.mu = sum.mu;
      r.err = sum.mu_stderr;
      r.particle_steps = static_cast<double>(rec.steps) * particles * W / total_strain;
      r.wall_s = r.particle_steps / rate;
      rows.push_back(r);
    }
  }
  const Row* ref = nullptr;
  for (const auto& r : rows)
    if (r.run == "n2000-spc100" && (!ref || r.window > ref->window)) ref = &r;
  if (ref)
    for (auto& r : rows) {
      r.rel = (r.mu - ref->mu) / ref->mu;
      const double combined = std::sqrt(r.err * r.err + ref->err * ref->err);
      r.pass = &r != ref && std::abs(r.mu - ref->mu) < 0.01 * ref->mu && std::abs(r.mu - ref->mu) < 2.0 * combined &&
               r.err <= 0.012 * r.mu;
    }
  const Row* cheapest = nullptr;
  for (const auto& r : rows)
    if (r.pass && (!cheapest || r.particle_steps < cheapest->particle_steps)) cheapest = &r;
  if (json) {
    nlohmann::ordered_json j{{"benchmark", "speed_vs_error"}, {"cpu", bench::cpu_name()}};
    j["reference"] = ref ? nlohmann::ordered_json{{"run", ref->run}, {"strain", ref->window}, {"mu", ref->mu},
                                                  {"mu_stderr", ref->err}}
                         : nlohmann::ordered_json(nullptr);
    j["cheapest_passing"] = cheapest ? nlohmann::ordered_json(cheapest->run) : nlohmann::ordered_json(nullptr);
    auto& out = j["rows"] = nlohmann::ordered_json::array();
    for (const auto& r : rows)
      out.push_back({{"run", r.run},
                     {"grains", r.grains},
                     {"steps_per_collision", r.spc},
                     {"strain", r.window},
                     {"mu", r.mu},
                     {"mu_stderr", r.err},
                     {"relative_to_reference", r.rel},
                     {"particle_steps", r.particle_steps},
                     {"wall_s", r.wall_s},
                     {"passes", r.pass}});
    std::printf("%s\n", j.dump(1).c_str());
  } else {
    if (!ref) std::printf("reference n2000-spc100 not finished yet: differences are blank\n");
    std::printf("%-14s %6s %5s %7s %8s %8s %9s %11s %9s %5s\n", "run", "grains", "t_c/", "strain", "mu", "stderr",
                "vs ref %", "p-steps", "wall s", "pass");
    for (const auto& r : rows)
      std::printf("%-14s %6zu %5.0f %7.2f %8.4f %8.4f %9s %11.3g %9.0f %5s\n", r.run.c_str(), r.grains, r.spc,
                  r.window, r.mu, r.err, ref ? std::to_string(100.0 * r.rel).substr(0, 6).c_str() : "-",
                  r.particle_steps, r.wall_s, r.pass ? "yes" : "");
    if (cheapest)
      std::printf("cheapest setting within 1 %%, 2 combined standard errors, own error bar <= 1.2 %%: %s over strain %.1f (%.0f s)\n",
                  cheapest->run.c_str(), cheapest->window, cheapest->wall_s);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}

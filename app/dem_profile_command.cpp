// `vibrheo dem profile RECORD...`: the steady height profiles of finished shear-cell runs, with where the cell
// shears and how far the shaking reaches (dem/profile_analysis.hpp).

#include <CLI/CLI.hpp>
#include <fstream>
#include <optional>
#include <vector>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dem_scenes.hpp"
#include "vibrheo/dem/profile_analysis.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::app {
namespace {

// An incline's JSON record (vibrheo dem run --scene incline --out): its steady profile and summary, analysed
// by the library (dem::analyse_incline_profile).
nlohmann::ordered_json incline_record_json(const std::string& path, double wall_layer, std::string& line) {
  nlohmann::json r;
  try {
    std::ifstream in(path);
    r = nlohmann::json::parse(in);
    if (r.value("scene", "") != "incline") throw std::runtime_error("not an HDF5 file or an incline record (a JSON file without \"scene\": \"incline\")");
    const auto& j = r.at("profile");
    dem::HeightProfile p;
    p.z = j.at("z").get<std::vector<double>>();
    p.vx = j.at("vx").get<std::vector<double>>();
    p.phi = j.at("phi").get<std::vector<double>>();
    p.T = j.at("T").get<std::vector<double>>();
    p.T_inst = j.at("T_inst").get<std::vector<double>>();
    p.grains = j.at("grains").get<std::vector<double>>();
    p.bin_width = j.at("bin_width").get<double>();
    p.snapshots = j.at("snapshots").get<std::size_t>();
    const std::size_t n = p.z.size();
    if (p.vx.size() != n || p.phi.size() != n || p.T.size() != n || p.T_inst.size() != n || p.grains.size() != n)
      throw std::runtime_error("the profile's arrays differ in length");
    const double H = r.at("H_mean").get<double>(), u_s = r.at("surface_velocity").get<double>();
    const bool flowing = r.at("flowing").get<bool>();
    const auto a = dem::analyse_incline_profile(p, H, u_s, flowing, wall_layer);
    nlohmann::ordered_json out{{"record", path},
                               {"scene", "incline"},
                               {"inputs", r.at("inputs")},
                               {"flux", r.at("flux")},
                               {"flux_stderr", r.at("flux_stderr")},
                               {"H_mean", H},
                               {"surface_velocity", u_s},
                               {"flowing", flowing}};
    out.update(analysis_json(a));
    out["profile"] = r.at("profile");
    line = fmt::format("{:<52} incline theta {:g}: Q {:.4g}, H {:.1f}, T_inst decay {}\n", path,
                       r.at("inputs").at("theta").get<double>(), r.at("flux").get<double>(), H,
                       a.T_inst_decay.resolved ? fmt::format("{:.2f} d", a.T_inst_decay.length) : a.T_inst_decay.note);
    return out;
  } catch (const std::exception& e) {  // unreadable, malformed or not an incline record: bad input, named
    throw rheology::InputError("records", path + ": " + e.what());
  }
}

class DemProfileCommand final : public Command {
public:
  explicit DemProfileCommand(CLI::App& app) {
    CLI::App* dem = app.get_subcommand("dem");
    sub_ = dem->add_subcommand("profile", "Steady height profiles of run records: shear rate, solid fraction, "
                                          "granular temperature, where the cell shears, the temperature's decay "
                                          "length from the vibrated wall (units d = rho = p = 1)");
    sub_->add_option("records", records_,
                     "Run records (vibrheo dem run --out, a sweep's runs/*/record.h5, or an incline's JSON record)")
        ->required();
    sub_->add_option("--wall-layer", wall_layer_, "Grains next to each wall left out of the decay fits [d]")
        ->capture_default_str();
    sub_->add_flag("--json", json_, "Print one JSON object per record, in an array");
  }
  bool selected() const override { return sub_->parsed(); }

  int run() override {
    rheology::require_in_interval("wall-layer", wall_layer_, 0.0, true, 20.0, true);
    nlohmann::ordered_json all = nlohmann::ordered_json::array();
    std::string table =
        fmt::format("{:<52} {:>6} {:>6} {:>8} {:>7} {:>7} {:>7} {:>9} {:>13} {:>7} {:>13}  {}\n", "record", "grains",
                    "H", "Gamma", "f~", "mu", "+-", "low half", "(halves)", "ell_T", "(halves)", "T decay");
    // Every record is read and analysed before anything is printed: a bad one among them prints nothing.
    for (const auto& path : records_) {
      rheology::require_readable_file("records", path, "run record (HDF5, vibrheo dem run --out)");
      if (path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0) {
        std::string line;
        all.push_back(incline_record_json(path, wall_layer_, line));
        table += line;
        continue;
      }
      dem::RunRecordSummary r;
      try {
        r = dem::read_run_record(path);
      } catch (const std::runtime_error& e) {  // corrupt, or not a run record: bad input, named
        throw rheology::InputError("records", e.what());
      }
      if (!r.profile || r.profile->z.empty())
        throw rheology::InputError("records", path + ": the record holds no height profile (made before profiles "
                                               "were recorded, or no steady samples)");
      const double H = r.summary.H_mean;
      const double v_top = r.summary.I * H;  // I = v d sqrt(rho/p) / <H>
      const auto a = dem::analyse_profile(*r.profile, H, v_top, wall_layer_);
      const auto& p = *r.profile;
      // The steady window's two halves, analysed alike: their spread is the sampling error of the numbers.
      nlohmann::ordered_json halves = nlohmann::ordered_json::array();
      std::vector<dem::ProfileAnalysis> half;
      if (r.profile_blocks)
        if (const auto first = r.profile_blocks->first_sample_of_last(p.snapshots))
          for (const auto& part : r.profile_blocks->steady_parts(*first, r.config.L, 2)) {
            half.push_back(dem::analyse_profile(part, H, v_top, wall_layer_));
            halves.push_back({{"snapshots", part.snapshots},
                              {"lower_half_share", half.back().lower_half_share},
                              {"T_decay", decay_json(half.back().T_decay)}});
          }
      if (json_) {
        all.push_back({{"record", path},
                       {"e_n", r.config.e_n},
                       {"p_tilde", r.config.p_tilde},
                       {"I_target", r.config.I},
                       {"A_tilde", r.config.A_tilde},
                       {"Gamma", r.Gamma},
                       {"f_tilde", r.f_tilde},
                       {"A2_over_p", r.A2_over_p},
                       {"n_particles", r.config.n_particles},
                       {"L", r.config.L},
                       {"H_mean", H},
                       {"I", r.summary.I},
                       {"mu", r.summary.mu},
                       {"mu_stderr", r.summary.mu_stderr},
                       {"steady_state_reached", r.summary.steady_state_reached},
                       {"wall_s", r.wall_s},
                       {"v_top", v_top},
                       {"lower_half_share", a.lower_half_share},
                       {"fit_from", a.fit_from},
                       {"fit_to", a.fit_to},
                       {"T_decay", decay_json(a.T_decay)},
                       {"T_inst_decay", decay_json(a.T_inst_decay)},
                       {"T_bulk", p.T_bulk},
                       {"halves", halves},
                       {"profile",
                        {{"z", p.z}, {"grains", p.grains}, {"vx", p.vx}, {"gamma_dot", a.gamma_dot}, {"phi", p.phi},
                         {"T", p.T}, {"T_inst", p.T_inst}, {"bin_width", p.bin_width}, {"snapshots", p.snapshots}}}});
      } else {
        auto pair = [&](auto value) {
          if (half.size() != 2) return std::string("-");
          const auto a0 = value(half[0]), a1 = value(half[1]);
          return a0 && a1 ? fmt::format("{:.3g} {:.3g}", *a0, *a1) : std::string("-");
        };
        const auto share = [](const dem::ProfileAnalysis& x) { return std::optional<double>(x.lower_half_share); };
        const auto ell = [](const dem::ProfileAnalysis& x) {
          return x.T_decay.resolved ? std::optional<double>(x.T_decay.length) : std::nullopt;
        };
        table += fmt::format("{:<52} {:>6} {:>6.1f} {:>8.3g} {:>7.3g} {:>7.4f} {:>7.4f} {:>9.3f} {:>13} {:>7} {:>13}  {}\n",
                             path, r.config.n_particles, H, r.Gamma, r.f_tilde, r.summary.mu, r.summary.mu_stderr,
                             a.lower_half_share, pair(share),
                             a.T_decay.resolved ? fmt::format("{:.2f}", a.T_decay.length) : "-", pair(ell),
                             a.T_decay.resolved ? "" : a.T_decay.note);
      }
    }
    if (json_)
      fmt::print("{}\n", all.dump());
    else
      fmt::print("{}", table);
    return 0;
  }

private:
  CLI::App* sub_ = nullptr;
  std::vector<std::string> records_;
  double wall_layer_ = 2.0;
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> make_dem_profile_command(CLI::App& app) { return std::make_unique<DemProfileCommand>(app); }

}  // namespace vibrheo::app

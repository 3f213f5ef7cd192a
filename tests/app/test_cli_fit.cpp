// `vibrheo fit` as a user runs it, on a small synthetic dataset drawn from the law with noise.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/calibration/fit.hpp"
#include "vibrheo/calibration/temperature_fit.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/temperature_law.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
namespace cal = vibrheo::calibration;
namespace rh = vibrheo::rheology;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

Result run(const std::string& args, const fs::path& dir) {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string(VIBRHEO_EXE) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(out), e(err);
  std::stringstream so, se;
  so << o.rdbuf();
  se << e.rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
}

// A mu(I) curve and, per (e_n, p_tilde), seven amplitudes around the sigmoid's half point at Gamma = 100.
void write_synthetic(const std::string& path, const rh::VibrationLawParameters& P) {
  const rh::VibrationLaw law(P);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 0.002);
  cal::Dataset d;
  d.source = "synthetic";
  d.code_version = "test";
  int k = 0;
  auto add = [&](double I, double p, double en, double A, double Gamma, double f) {
    cal::DatasetRow r;
    r.name = "run" + std::to_string(k++);
    r.record = r.name + ".h5";
    r.vibration_input = A > 0.0 ? "Gamma" : "none";
    r.I_target = r.I = I;
    r.p_tilde = p;
    r.e_n = en;
    r.A_tilde = A;
    r.Gamma = Gamma;
    r.f_tilde = f;
    r.A2_over_p = A > 0.0 ? A * A / p : 0.0;
    r.mu = law.mu(I, {Gamma, f, A, p, en}).value + noise(rng);
    r.mu_stderr = 0.002;
    d.rows.push_back(r);
  };
  for (double I : {1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1, 3e-1}) add(I, 1e-3, 0.5, 0.0, 0.0, 0.0);
  for (const auto& a : P.anchors)
    for (double p : {1e-4, 1e-3, 1e-2}) {
      const double log_half = std::log10(law.A2_over_p_half(p, a.e_n) * p);
      for (double dz : {-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5})
        add(1e-3, p, a.e_n, std::pow(10.0, 0.5 * (log_half + dz)), 100.0, 0.1);
      add(1e-3, p, a.e_n, std::pow(10.0, 0.5 * log_half), 100.0, 3.0);  // f_tilde > 1: not a mu_min point
    }
  cal::write_dataset(path, d);
}

// The synthetic dataset of P written to DATA, fitted (staged values, --no-joint) into LAW: the --json output.
nlohmann::json fit_synthetic(const rh::VibrationLawParameters& P, const std::string& data, const std::string& law,
                             const fs::path& dir) {
  write_synthetic(data, P);
  const auto r = run("fit " + data + " --out " + law + " --json --no-joint", dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("vibrheo fit writes a calibrated law file and prints by_en", "[cli][fit]") {
  const vibrheo::test::TempDir tmp("vibrheo-cli-fit");
  const auto& dir = tmp.path();
  const auto P = rh::VibrationLawParameters::paper_figures();
  const std::string data = (dir / "synthetic.h5").string(), law = (dir / "law.json").string();
  const auto j = fit_synthetic(P, data, law, dir);
  CHECK(j["mu_s0"].get<double>() == Approx(P.mu_s0).margin(0.005));
  REQUIRE(j["by_en"].size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& e = j["by_en"][i];
    CHECK(e["en"].get<double>() == Approx(P.anchors[i].e_n));
    CHECK(e["beta"].get<double>() == Approx(P.anchors[i].beta).margin(0.08));
    REQUIRE(e["beta_ci"].is_array());
    CHECK(e["beta_ci"][0].get<double>() < e["beta"].get<double>());
    CHECK(e["beta_ci"][1].get<double>() > e["beta"].get<double>());
    CHECK(e["A2_over_p_half"].get<double>() == Approx(P.anchors[i].A2_over_p_half).epsilon(0.3));
    const double C = P.anchors[i].A2_over_p_half * std::pow(P.p_tilde_ref, 1.0 - P.anchors[i].beta);
    CHECK(e["C"].get<double>() == Approx(C).epsilon(0.5));
  }
  // Stage (b)'s normalisers: the one (p_tilde, e_n) with unvibrated runs at the scans' I = 1e-3.
  REQUIRE(j["mu_s0_by_group"].is_array());
  REQUIRE(j["mu_s0_by_group"].size() == 1);
  const auto& g = j["mu_s0_by_group"][0];
  CHECK(g["p_tilde"].get<double>() == Approx(1e-3));
  CHECK(g["e_n"].get<double>() == Approx(0.5));
  CHECK(g["I"].get<double>() == Approx(1e-3));
  CHECK(g["mu_s0"].get<double>() == Approx(P.mu_s0).margin(0.01));
  CHECK(g["stderr"].get<double>() > 0.0);
  CHECK(g["n"].get<int>() == 1);
  const auto read = rh::read_law_file(law);
  REQUIRE(read.calibration.has_value());
  CHECK(read.calibration->dataset_hash.rfind("rows-fnv1a64:", 0) == 0);
  CHECK(read.calibration->n_runs == 8 + 9 * 8);
  CHECK(read.envelope.p_tilde.lo == Approx(1e-4));
  CHECK(read.envelope.f_tilde.hi == Approx(3.0));

  // The plain report and a checked law file.
  const auto plain = run("fit " + data + " --out " + law, dir);
  CHECK(plain.rc == 0);
  CHECK(plain.out.find("vibrheo fit:") != std::string::npos);
  CHECK(run("law --law " + law, dir).rc == 0);
}

TEST_CASE("vibrheo fit refuses a missing or corrupt dataset naming the file", "[cli][fit]") {
  const vibrheo::test::TempDir tmp("vibrheo-cli-fit-bad");
  const auto& dir = tmp.path();
  const std::string missing = (dir / "missing.h5").string(), corrupt = (dir / "corrupt.h5").string();
  auto r = run("fit " + missing + " --out " + (dir / "law.json").string(), dir);
  CHECK(r.rc == 2);
  CHECK(r.err.find(missing) != std::string::npos);
  std::ofstream(corrupt) << "not an HDF5 file";
  r = run("fit " + corrupt + " --out " + (dir / "law.json").string(), dir);
  CHECK(r.rc == 2);
  CHECK(r.err.find(corrupt) != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "law.json"));
}

TEST_CASE("vibrheo dataset upgrade rewrites a format-1 dataset in HDF5's 1.8 format with the same content",
          "[cli][dataset]") {
  const vibrheo::test::TempDir tmp("vibrheo-cli-upgrade");
  const auto& dir = tmp.path();
  const std::string old = VIBRHEO_FORMAT_1_DATASET, upgraded = (dir / "upgraded.h5").string();
  // fit refuses the original format and names the way out...
  auto r = run("fit " + old + " --out " + (dir / "law.json").string(), dir);
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("superblock version 0") && Catch::Contains("vibrheo dataset upgrade"));
  // ...which writes superblock version 2, read without trust, holding the same rows.
  r = run("dataset upgrade " + old + " --out " + upgraded, dir);
  REQUIRE(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("3 rows"));
  std::ifstream in(upgraded, std::ios::binary);
  char header[9] = {};
  REQUIRE(in.read(header, 9));
  CHECK(header[8] == 2);
  const auto before = cal::read_dataset(old, vibrheo::dem::h5::LegacyFormat::trusted);
  const auto after = cal::read_dataset(upgraded);
  CHECK(after.rows.size() == 3);
  CHECK(cal::dataset_hash(after) == cal::dataset_hash(before));
}

TEST_CASE("vibrheo law --eval writes the library's own values of the law at every state, and refuses a bad file",
          "[cli][law]") {
  vibrheo::test::TempDir box("vibrheo-cli-law-eval");
  const auto points = box.path() / "points.csv";
  {
    std::ofstream f(points);
    // Columns in another order than the output's; states across the gates, the sigmoid and three pressures.
    f << "e_n,I,p_tilde,A_tilde,Gamma,f_tilde\n";
    f << "0.5,0.001,1e-4,0.03,100,0.1\n0.2,0.01,1e-3,0.1,30,0.5\n0.8,0.0001,1e-2,0.3,0.01,0.001\n0.5,0.001,1e-3,0,0,0\n";
  }
  for (const std::string law : {"builtin:calibrated", "builtin:paper-figures"}) {
    INFO(law);
    const auto out = box.path() / "values.csv";
    const Result r = run("law --law " + law + " --eval " + points.string() + " --out " + out.string(), box.path());
    REQUIRE(r.rc == 0);
    std::ifstream in(out);
    std::string line;
    std::getline(in, line);
    CHECK(line == "Gamma,f_tilde,A_tilde,p_tilde,e_n,I,mu_s0,A_star_squared,S,w,mu_s,melosh_ratio,mu");
    const rh::VibrationLaw expected(rh::load_law(law));
    int rows = 0;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream s(line);
      for (std::string c; std::getline(s, c, ',');) v.push_back(std::stod(c));
      REQUIRE(v.size() == 13);
      const rh::VibrationState st{v[0], v[1], v[2], v[3], v[4]};
      CHECK(v[6] == Approx(expected.static_friction(st.p_tilde)).epsilon(1e-15));
      CHECK(v[7] == Approx(expected.A_tilde_star_squared(st.p_tilde, st.e_n)).epsilon(1e-15));
      CHECK(v[8] == Approx(expected.amplitude_sigmoid(st.A_tilde, st.p_tilde, st.e_n)).epsilon(1e-15));
      CHECK(v[9] == Approx(expected.weakening(st).value).epsilon(1e-15));
      CHECK(v[10] == Approx(expected.mu_s(st).value).epsilon(1e-15));
      CHECK(v[11] == Approx(rh::melosh_ratio(st.A_tilde, st.Gamma, st.p_tilde)).epsilon(1e-15));
      CHECK(v[12] == Approx(expected.mu(v[5], st).value).epsilon(1e-15));
      ++rows;
    }
    CHECK(rows == 4);
  }
  // Each bad file: exit code 2 and a message that says where and what.
  const auto bad = box.path() / "bad.csv";
  auto refused = [&](const std::string& text, const std::string& message) {
    std::ofstream(bad) << text;
    const Result r = run("law --eval " + bad.string(), box.path());
    INFO(text << " -> " << r.err);
    CHECK(r.rc == 2);
    CHECK(r.err.find("eval") != std::string::npos);
    CHECK(r.err.find(message) != std::string::npos);
  };
  refused("Gamma,f_tilde,A_tilde,p_tilde\n1,1,1,1\n", "no column 'e_n'");
  refused("Gamma,f_tilde,A_tilde,p_tilde,e_n\n1,oops,1,1e-3,0.5\n", ":2: column f_tilde: 'oops' is not a number");
  refused("Gamma,f_tilde,A_tilde,p_tilde,e_n\n1,0.1,0.1,-1e-3,0.5\n", ":2) p_tilde: got -0.001; allowed: a finite number > 0");
  refused("Gamma,f_tilde,A_tilde,p_tilde,e_n\r\n# a comment\r\n1,0.1,0.1,1e-3,1.5\r\n", ":3) e_n");
  refused("Gamma,f_tilde,p_tilde,e_n\n1,0.1,1e-3,0.5\n", "exactly one of the columns 'A_tilde' and 'A2_over_p'");
  refused("Gamma,f_tilde,A_tilde,A2_over_p,p_tilde,e_n\n1,0.1,0.1,10,1e-3,0.5\n", "exactly one of the columns");
}

TEST_CASE("vibrheo law --eval takes the phase diagram's axes: A2_over_p for A_tilde, f_tilde derived from Gamma",
          "[cli][law]") {
  vibrheo::test::TempDir box("vibrheo-cli-law-eval-axes");
  const auto axes = box.path() / "axes.csv", groups = box.path() / "groups.csv";
  std::ofstream(axes) << "Gamma,A2_over_p,p_tilde,e_n\n100,10,1e-4,0.5\n3,0.5,1e-2,0.2\n";
  const double A1 = std::sqrt(10.0 * 1e-4), A2 = std::sqrt(0.5 * 1e-2);
  std::ofstream(groups) << std::setprecision(17) << "Gamma,f_tilde,A_tilde,p_tilde,e_n\n"
                        << "100," << rh::f_tilde_from_groups(100.0, A1, 1e-4) << "," << A1 << ",1e-4,0.5\n"
                        << "3," << rh::f_tilde_from_groups(3.0, A2, 1e-2) << "," << A2 << ",1e-2,0.2\n";
  const Result a = run("law --eval " + axes.string(), box.path());
  const Result g = run("law --eval " + groups.string(), box.path());
  REQUIRE(a.rc == 0);
  REQUIRE(g.rc == 0);
  // The same states: every value agrees to rounding in the input columns.
  std::stringstream sa(a.out), sg(g.out);
  std::string la, lg;
  std::getline(sa, la);
  std::getline(sg, lg);
  CHECK(la == lg);
  int rows = 0;
  while (std::getline(sa, la) && std::getline(sg, lg)) {
    std::stringstream ca(la), cg(lg);
    for (std::string x, y; std::getline(ca, x, ',') && std::getline(cg, y, ',');)
      CHECK(std::stod(x) == Approx(std::stod(y)).epsilon(1e-12));
    ++rows;
  }
  CHECK(rows == 2);
}

TEST_CASE("vibrheo fit --json writes what the calibration figures draw: runs, scan minima, curves, local betas",
          "[cli][fit]") {
  const vibrheo::test::TempDir tmp("vibrheo-cli-fit-figures");
  const auto& dir = tmp.path();
  const auto P = rh::VibrationLawParameters::paper_figures();
  const rh::VibrationLaw truth(P);
  const std::string data = (dir / "synthetic.h5").string(), law = (dir / "law.json").string();
  const auto j = fit_synthetic(P, data, law, dir);
  const auto d = cal::read_dataset(data);

  // Every run's static part: mu less stage (a)'s rate part at the run's I (the power law won on this curve).
  REQUIRE(j["rate_part"]["form"] == "power");
  const double b = j["rate_part"]["b"], a = j["rate_part"]["a"];
  REQUIRE(j["runs"].size() == d.rows.size());
  std::map<std::string, const cal::DatasetRow*> row_of;
  for (const auto& row : d.rows) row_of[row.name] = &row;
  std::map<std::string, double> mu_s_of, lowest_in_window;
  for (const auto& run_j : j["runs"]) {
    const auto& row = *row_of.at(run_j["name"].get<std::string>());
    CHECK(run_j["mu_s"].get<double>() == Approx(row.mu - b * std::pow(cal::inertial_number(row), a)).epsilon(1e-12));
    CHECK(run_j["scan"].is_null() == (row.A_tilde == 0.0));
    mu_s_of[row.name] = run_j["mu_s"];
    if (!run_j["scan"].is_null() && row.Gamma >= 30.0 && row.f_tilde < 1.0) {
      const std::string scan = run_j["scan"];
      if (!lowest_in_window.count(scan) || run_j["mu_s"].get<double>() < lowest_in_window[scan])
        lowest_in_window[scan] = run_j["mu_s"];
    }
  }
  // One minimum per scan with a point in the window (the f_tilde 3 runs are not), the lowest mu_s there; the
  // gates are open at Gamma 100, f_tilde 0.1, so the sigmoid read from it is the true law's within the noise.
  const auto& gates = j["stage_b"]["gates"];
  REQUIRE(gates.is_object());
  const cal::GateParameters held{gates["Gamma_on"], gates["Gamma_full"], gates["f_tilde_full"], gates["f_tilde_off"]};
  REQUIRE(j["minima"].size() == lowest_in_window.size());
  REQUIRE(j["minima"].size() == 9 * 7);
  std::map<std::pair<double, double>, double> A2_star;
  for (const auto& s : j["sigmoids"])
    if (s["identifiable"].get<bool>()) A2_star[{s["p_tilde"], s["en"]}] = s["A_star_squared"];
  for (const auto& m : j["minima"]) {
    const auto& row = *row_of.at(m["run"].get<std::string>());
    CHECK(m["mu_min"].get<double>() == mu_s_of[row.name]);
    CHECK(m["open"].get<double>() == Approx(cal::gate_opening(row.Gamma, row.f_tilde, held)));
    const double mu0 = m["mu_s0"], open = m["open"];
    REQUIRE(m["S_read"].is_number());
    CHECK(m["S_read"].get<double>() == Approx(1.0 - (1.0 - m["mu_min"].get<double>() / mu0) / open));
    CHECK(m["S_read"].get<double>() == Approx(truth.amplitude_sigmoid(row.A_tilde, row.p_tilde, row.e_n)).margin(0.06));
    const auto star = A2_star.find({row.p_tilde, row.e_n});
    REQUIRE(star != A2_star.end());
    CHECK(m["model"].get<double>() ==
          Approx(cal::gated_sigmoid_mu_min(std::log10(row.A_tilde * row.A_tilde), std::log10(star->second), mu0, open)));
  }
  // The curves: mu(I) over the unvibrated I (1e-4 .. 0.3) widened by 0.3 decades; each sigmoid through its half point.
  const auto& power = j["mu_of_I"]["power"];
  const double mu_s = power["parameters"]["mu_s"]["value"], pb = power["parameters"]["b"]["value"],
               pa = power["parameters"]["a"]["value"];
  REQUIRE(power["curve"]["I"].size() == 200);
  CHECK(power["curve"]["I"][0].get<double>() == Approx(1e-4 / std::pow(10.0, 0.3)));
  CHECK(power["curve"]["I"][199].get<double>() == Approx(0.3 * std::pow(10.0, 0.3)));
  for (std::size_t k = 0; k < 200; k += 37) {
    const double I = power["curve"]["I"][k];
    CHECK(power["curve"]["mu"][k].get<double>() == Approx(mu_s + pb * std::pow(I, pa)));
  }
  for (const auto& s : j["sigmoids"]) {
    REQUIRE(s["curve"].is_object());
    const double star = s["A_star_squared"];
    for (std::size_t k = 0; k < s["curve"]["S"].size(); k += 23) {
      const double x = s["curve"]["A_tilde_squared"][k];
      CHECK(s["curve"]["S"][k].get<double>() == Approx(0.5 * (1.0 - std::tanh(std::log10(x / star)))).margin(1e-12));
    }
  }
  // One power law per e_n made the data: every local exponent's interval holds its beta; and the sigmoid of the
  // fitted law falls to 0.1 at A2_over_p_tenth.
  REQUIRE(j["local_betas"].size() == 6);
  for (const auto& lb : j["local_betas"]) {
    const double en = lb["e_n"];
    double beta = 0.0;
    for (const auto& anchor : P.anchors)
      if (std::abs(anchor.e_n - en) < 1e-9) beta = anchor.beta;
    INFO("e_n " << en << ": local beta " << lb["beta"] << " in " << lb["ci95"]);
    CHECK(lb["ci95"][0].get<double>() <= beta);
    CHECK(lb["ci95"][1].get<double>() >= beta);
  }
  const rh::VibrationLaw fitted(rh::read_law_file(law));
  for (const auto& e : j["by_en"]) {
    const double x = e["A2_over_p_tenth"], p = j["p_tilde_ref"];
    CHECK(fitted.amplitude_sigmoid(std::sqrt(x * p), p, e["en"]) == Approx(0.1).epsilon(1e-9));
  }
}

TEST_CASE("vibrheo fit --form temperature writes a temperature law that vibrheo predict uses, and refuses gated options",
          "[cli][fit][temperature]") {
  const auto dir = fs::temp_directory_path() / ("vibrheo-cli-tfit-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // Runs made by a known temperature law: unvibrated ones for mu_0(I, p_tilde), shaken ones with 1 d profiles.
  auto P = cal::temperature_fit_start();
  P.label = "truth";
  P.envelope = {{0, 1e4}, {0, 10}, {0, 1}, {1e-5, 1e-2}, {0.2, 0.8}, {0, 1e4}, {1e-5, 0.2}};
  const rh::TemperatureLaw law(P);
  cal::Dataset d;
  d.source = "synthetic";
  d.code_version = "test";
  auto add = [&](double e_n, double p, double I, double A2p, double f) {
    cal::DatasetRow r;
    r.name = "run" + std::to_string(d.rows.size());
    r.record = r.name + ".h5";
    r.e_n = e_n;
    r.p_tilde = p;
    r.I = r.I_target = I;
    r.H_mean = 18.5;
    r.mu_stderr = 0.002;
    r.seed = 1;
    r.n_particles = 2000;
    r.vibration_input = A2p > 0.0 ? "f_tilde" : "none";
    if (A2p > 0.0) {
      r.A_tilde = std::sqrt(A2p * p);
      r.A2_over_p = A2p;
      r.f_tilde = f;
      r.Gamma = r.A_tilde * f * f / p;
    }
    const rh::VibrationState s{r.Gamma, r.f_tilde, r.A_tilde, r.p_tilde, r.e_n};
    r.mu = law.cell_friction(s, I, r.H_mean);
    const auto T = law.profile(s, I, r.H_mean);
    r.has_profile = true;
    for (double z = 0.5; z < r.H_mean; z += 1.0) {
      r.profile_z.push_back(z);
      r.profile_grains.push_back(50.0);
      r.profile_vx.push_back(0.0);
      r.profile_T.push_back(T.mean(z - 0.5, std::min(z + 0.5, r.H_mean)));
      r.profile_T_inst.push_back(r.profile_T.back());
      r.profile_phi.push_back(0.6);
    }
    d.rows.push_back(r);
  };
  for (double p : {1e-4, 1e-3, 1e-2})
    for (double I : {1e-3, 1e-2, 1e-1}) add(0.5, p, I, 0.0, 0.0);
  for (double e_n : {0.2, 0.8})
    for (double A2p : {1.0, 30.0})
      for (double f : {0.03, 0.3, 1.0, 2.0}) add(e_n, 1e-3, 1e-3, A2p, f);
  const auto dataset = (dir / "t.h5").string();
  cal::write_dataset(dataset, d);

  const auto law_file = (dir / "tlaw.json").string();
  const auto fit = run("fit " + dataset + " --form temperature --out " + law_file + " --json", dir);
  INFO(fit.err);
  REQUIRE(fit.rc == 0);
  const auto j = nlohmann::json::parse(fit.out);
  CHECK(j.at("form") == "temperature");
  CHECK(j.at("n_profiles") == d.rows.size());
  CHECK(j.at("stages").contains("sources"));
  CHECK(j.at("law_predictions").size() == d.rows.size());
  CHECK(rh::read_temperature_law_file(law_file).calibration->n_runs == static_cast<long long>(d.rows.size()));

  // A gated law's option is refused, naming it, and writes nothing.
  const auto refused = run("fit " + dataset + " --form temperature --bootstrap 5 --out " + (dir / "x.json").string(), dir);
  CHECK(refused.rc == 2);
  CHECK(refused.err.find("--bootstrap") != std::string::npos);
  CHECK(!fs::exists(dir / "x.json"));

  // vibrheo predict takes the temperature law: its cell solution, which a taller cell at the same I makes stronger.
  const std::string cell = "predict shear-cell --law " + law_file + " --p-tilde 0.001 --en 0.5 --A-tilde 0.1 --Gamma 30 --json";
  const auto short_cell = run(cell + " --H 18", dir), tall_cell = run(cell + " --H 72", dir);
  INFO(short_cell.err);
  REQUIRE(short_cell.rc == 0);
  REQUIRE(tall_cell.rc == 0);
  const auto a = nlohmann::json::parse(short_cell.out), b = nlohmann::json::parse(tall_cell.out);
  CHECK(a.at("law_form") == "temperature");
  CHECK(a.at("mu").get<double>() < law.unvibrated(1e-3, 1e-3));
  CHECK(b.at("mu").get<double>() > a.at("mu").get<double>());
  const auto decay = run(cell + " --H 18 --decay-length 2", dir);
  CHECK(decay.rc == 2);
  CHECK(decay.err.find("decay-length") != std::string::npos);
  fs::remove_all(dir);
}

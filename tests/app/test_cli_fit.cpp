// `vibrheo fit` as a user runs it, on a small synthetic dataset drawn from the law with noise.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "vibrheo/calibration/dataset.hpp"
#include "vibrheo/rheology/law_file.hpp"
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

}  // namespace

TEST_CASE("vibrheo fit writes a calibrated law file and prints by_en", "[cli][fit]") {
  const vibrheo::test::TempDir tmp("vibrheo-cli-fit");
  const auto& dir = tmp.path();
  const auto P = rh::VibrationLawParameters::paper_figures();
  const std::string data = (dir / "synthetic.h5").string(), law = (dir / "law.json").string();
  write_synthetic(data, P);

  const auto r = run("fit " + data + " --out " + law + " --json --no-joint", dir);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const auto j = nlohmann::json::parse(r.out);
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
    CHECK(line == "Gamma,f_tilde,A_tilde,p_tilde,e_n,I,mu_s0,A_star_squared,S,w,mu_s,mu");
    const rh::VibrationLaw expected(rh::load_law(law));
    int rows = 0;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream s(line);
      for (std::string c; std::getline(s, c, ',');) v.push_back(std::stod(c));
      REQUIRE(v.size() == 12);
      const rh::VibrationState st{v[0], v[1], v[2], v[3], v[4]};
      CHECK(v[6] == Approx(expected.static_friction(st.p_tilde)).epsilon(1e-15));
      CHECK(v[7] == Approx(expected.A_tilde_star_squared(st.p_tilde, st.e_n)).epsilon(1e-15));
      CHECK(v[8] == Approx(expected.amplitude_sigmoid(st.A_tilde, st.p_tilde, st.e_n)).epsilon(1e-15));
      CHECK(v[9] == Approx(expected.weakening(st).value).epsilon(1e-15));
      CHECK(v[10] == Approx(expected.mu_s(st).value).epsilon(1e-15));
      CHECK(v[11] == Approx(expected.mu(v[5], st).value).epsilon(1e-15));
      ++rows;
    }
    CHECK(rows == 4);
  }
  const auto bad = box.path() / "bad.csv";
  std::ofstream(bad) << "Gamma,f_tilde,A_tilde,p_tilde\n1,1,1,1\n";
  Result r = run("law --eval " + bad.string(), box.path());
  CHECK(r.rc == 2);
  CHECK(r.err.find("eval") != std::string::npos);
  CHECK(r.err.find("no column 'e_n'") != std::string::npos);
  std::ofstream(bad) << "Gamma,f_tilde,A_tilde,p_tilde,e_n\n1,oops,1,1e-3,0.5\n";
  r = run("law --eval " + bad.string(), box.path());
  CHECK(r.rc == 2);
  CHECK(r.err.find(":2, column f_tilde") != std::string::npos);
  std::ofstream(bad) << "Gamma,f_tilde,A_tilde,p_tilde,e_n\n1,0.1,0.1,-1e-3,0.5\n";
  r = run("law --eval " + bad.string(), box.path());
  CHECK(r.rc == 2);
  CHECK(r.err.find("p_tilde > 0") != std::string::npos);
}

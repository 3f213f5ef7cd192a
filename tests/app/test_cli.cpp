// The real `vibrheo` executable: outputs, exit codes and error messages.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result run(const std::vector<std::string>& args) {
  static vibrheo::test::TempDir box("vibrheo-cli-test");
  std::string cmd = quote(VIBRHEO_EXE);
  // Appends only: GCC 12 warns falsely (-Wrestrict, PR 105329) on "literal" + std::string&&.
  for (const auto& a : args) {
    cmd += ' ';
    cmd += quote(a);
  }
  const fs::path err = box.path() / "stderr.txt";
  cmd += " 2>";
  cmd += quote(err.string());
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err);
  return r;
}

// A bad input: exit code 2, one message naming the field and what is allowed, no result.
void expect_bad_input(const std::vector<std::string>& args, const std::string& field, const std::string& allowed) {
  const Result r = run(args);
  INFO("stderr: " << r.err);
  CHECK(r.rc == 2);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Catch::StartsWith("error: ") && Catch::Contains(field) && Catch::Contains(allowed));
}

}  // namespace

TEST_CASE("vibrheo --version names the commit the binary was built from, as every output records it", "[cli][version]") {
  const Result v = run({"--version"});
  REQUIRE(v.rc == 0);
  CHECK_THAT(v.out, Catch::StartsWith("vibrheo 0.1.0"));
  if (!fs::exists(fs::path(VIBRHEO_SOURCE_DIR) / ".git") || std::system("git --version > /dev/null 2>&1") != 0) {
    WARN("not a git checkout: the version carries no commit");
    return;
  }
  // The checkout's commit now (the build step finds it at every build, not at configure time).
  FILE* pipe = ::popen(("git -C " + quote(VIBRHEO_SOURCE_DIR) + " rev-parse --short=7 HEAD").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[64] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, pipe);
  ::pclose(pipe);
  std::string head(buffer, n);
  while (!head.empty() && (head.back() == '\n' || head.back() == '\r')) head.pop_back();
  REQUIRE(!head.empty());
  INFO("vibrheo --version: " << v.out << "; HEAD " << head << " (a binary older than the checkout's last commit fails here: rebuild)");
  CHECK(v.out.find("(git " + head) != std::string::npos);
}

TEST_CASE("scenario --json with the paper's example prints the paper's numbers", "[cli][paper]") {
  const Result r = run({"scenario", "--A", "1e-3", "--f", "10", "--d", "1e-4", "--E", "70e9", "--p", "0.25e6",
                        "--rho", "2650", "--en", "0.5", "--json"});
  REQUIRE(r.rc == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("Gamma").get<double>() == Approx(4e-6).epsilon(0.125));
  CHECK(j.at("A2_over_p").get<double>() == Approx(3e7).epsilon(0.17));
  CHECK(j.at("melosh_ratio").get<double>() == Approx(3.0).epsilon(0.17));
  CHECK(j.at("A_tilde").get<double>() == Approx(10.0));
  CHECK(j.at("p_tilde").get<double>() == Approx(0.25e6 / 70e9));
  CHECK(j.at("f_tilde").get<double>() > 0.0);
  CHECK(j.at("mu_s_ratio").get<double>() > 0.95);
  CHECK(j.at("weakened").at("melosh").get<bool>());
  CHECK_FALSE(j.at("weakened").at("dijksman").get<bool>());
  CHECK_FALSE(j.at("weakened").at("vibrheo").get<bool>());
  // The same numbers are the embedded default.
  const auto d = nlohmann::json::parse(run({"scenario", "--json"}).out);
  CHECK(d.at("Gamma").get<double>() == j.at("Gamma").get<double>());
  CHECK(d.at("inputs").at("E").at("from") == "default");
  CHECK(j.at("inputs").at("E").at("from") == "flag");
}

TEST_CASE("scenario prints a readable table by default", "[cli]") {
  const Result r = run({"scenario"});
  REQUIRE(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("Dimensionless groups") && Catch::Contains("Verdicts") &&
                        Catch::Contains("Melosh (ratio > 1)") && Catch::Contains("WEAKENED") &&
                        Catch::Contains("vibration: on"));
  CHECK_THAT(r.err, Catch::Contains("outside the law's validity envelope"));
}

TEST_CASE("config file: values are read, flags override them, unknown keys are refused", "[cli][config]") {
  vibrheo::test::TempDir box("vibrheo-cli-test");
  const auto cfg = box.write("scene.toml",
                             "# a soft, shallow, strongly shaken layer\n"
                             "A = 1e-4\nf = 3183.098861837907\nd = 1e-3\nrho = 2500\nE = 1e8\np = 1e3\nen = 0.8\n");
  auto j = nlohmann::json::parse(run({"scenario", "--config", cfg.string(), "--json"}).out);
  CHECK(j.at("Gamma").get<double>() == Approx(100.0).epsilon(1e-9));
  CHECK(j.at("inputs").at("A").at("from") == "config");
  CHECK(j.at("weakened").at("vibrheo").get<bool>());
  j = nlohmann::json::parse(run({"scenario", "--config", cfg.string(), "--A", "2e-4", "--json"}).out);
  CHECK(j.at("A_tilde").get<double>() == Approx(0.2));
  CHECK(j.at("inputs").at("A").at("from") == "flag");

  expect_bad_input({"scenario", "--config", box.write("typo.toml", "A = 1e-4\nfrequency = 10\n").string()},
                   "frequency", "unknown key");
  CHECK_THAT(run({"scenario", "--config", (box.path() / "typo.toml").string()}).err, Catch::Contains("typo.toml:2"));
  expect_bad_input({"scenario", "--config", box.write("bad.toml", "A = [1,\n").string()}, "config", "malformed TOML");
  expect_bad_input({"scenario", "--config", box.write("str.toml", "E = \"hard\"\n").string()}, "E",
                   "expected a number");
  expect_bad_input({"scenario", "--config", box.write("neg.toml", "E = -7e10\n").string()}, "E", "> 0");
  expect_bad_input({"scenario", "--config", (box.path() / "missing.toml").string()}, "config", "does not exist");
}

TEST_CASE("each bad input gets one clear message and exit code 2", "[cli][errors]") {
  expect_bad_input({"scenario", "--E", "-70e9"}, "E", "allowed: a finite number > 0 Pa");
  expect_bad_input({"scenario", "--E", "0"}, "E", "> 0");
  expect_bad_input({"scenario", "--d", "0"}, "d", "> 0");
  expect_bad_input({"scenario", "--d", "-1e-4"}, "d", "> 0");
  expect_bad_input({"scenario", "--rho", "-2650"}, "rho", "> 0");
  expect_bad_input({"scenario", "--rho", "0"}, "rho", "> 0");
  expect_bad_input({"scenario", "--p", "-1"}, "p", "> 0");
  expect_bad_input({"scenario", "--p", "0"}, "p", "> 0");
  expect_bad_input({"scenario", "--en", "0"}, "en", "(0, 1]");
  expect_bad_input({"scenario", "--en", "1.2"}, "en", "(0, 1]");
  expect_bad_input({"scenario", "--en", "-0.5"}, "en", "(0, 1]");
  expect_bad_input({"scenario", "--E", "abc"}, "--E", "not a number");
  expect_bad_input({"scenario", "--p", "2.5e5Pa"}, "--p", "not a number");
  expect_bad_input({"scenario", "--A", "nan"}, "--A", "not a number");
  expect_bad_input({"scenario", "--gamma-dot", "1", "--I", "1e-3"}, "gamma-dot", "not both");
  expect_bad_input({"scenario", "--depth", "0:10"}, "depth", "FROM:TO:STEP");
  expect_bad_input({"scenario", "--depth", "0:10:1"}, "rho-bulk", "required with --depth");
  expect_bad_input({"scenario", "--depth", "0:10:-1", "--rho-bulk", "1800"}, "depth", "> 0");
  expect_bad_input({"scenario", "--frequency", "10"}, "--frequency", "not expected");
  expect_bad_input({"scenario", "--law", "/nonexistent/law.json"}, "law", "does not exist");
}

TEST_CASE("depth profile as CSV and JSON", "[cli][depth]") {
  const Result csv = run({"scenario", "--A", "1e-4", "--f", "100", "--d", "1e-3", "--E", "1e9", "--p", "100",
                          "--en", "0.8", "--depth", "0:10:0.5", "--rho-bulk", "1800", "--csv"});
  REQUIRE(csv.rc == 0);
  std::istringstream lines(csv.out);
  std::string line;
  std::getline(lines, line);
  CHECK_THAT(line, Catch::StartsWith("z_m,p_Pa,p_tilde,Gamma"));
  int rows = 0;
  double last_p = 0;
  while (std::getline(lines, line)) {
    ++rows;
    last_p = std::stod(line.substr(line.find(',') + 1));
  }
  CHECK(rows == 21);
  CHECK(last_p == Approx(100.0 + 1800 * 9.80665 * 10));
  const Result js = run({"scenario", "--A", "1e-4", "--f", "100", "--d", "1e-3", "--E", "1e9", "--p", "100",
                         "--en", "0.8", "--depth", "0:10:0.5", "--rho-bulk", "1800", "--json"});
  const auto j = nlohmann::json::parse(js.out);
  CHECK(j.at("rows").size() == 21);
  CHECK(j.at("weakened_depths").at("dijksman").at(0).at(0).get<double>() == 0.0);
}

TEST_CASE("law file: export, edit, use, and a corrupt one is refused", "[cli][law_file]") {
  vibrheo::test::TempDir box("vibrheo-cli-test");
  const auto file = (box.path() / "law.json").string();
  REQUIRE(run({"law", "--out", file}).rc == 0);
  auto with_default = nlohmann::json::parse(run({"scenario", "--A", "3e-5", "--json"}).out);
  auto with_file = nlohmann::json::parse(run({"scenario", "--A", "3e-5", "--law", file, "--json"}).out);
  CHECK(with_file.at("mu_s_ratio") == with_default.at("mu_s_ratio"));
  CHECK(with_file.at("law").at("file") == file);
  // Halve the threshold for weakening verdicts, and see the verdict move.
  auto law = nlohmann::json::parse(slurp(file));
  law["weakened_below"] = 1.0 - 1e-12;
  const auto edited = box.write("edited.json", law.dump(2));
  const std::vector<std::string> strong = {"scenario", "--A", "1e-4", "--f", "400", "--d", "1e-3", "--E", "1e8",
                                           "--p",      "1e4", "--en", "0.8", "--json"};
  auto args = strong;
  const double w = nlohmann::json::parse(run(args).out).at("mu_s_ratio").get<double>();
  REQUIRE(w < 1.0 - 1e-9);
  args.insert(args.end(), {"--law", edited.string()});
  CHECK(nlohmann::json::parse(run(args).out).at("weakened").at("vibrheo").get<bool>());

  const auto corrupt = box.write("corrupt.json", slurp(file).substr(0, 200));
  expect_bad_input({"scenario", "--law", corrupt.string()}, "corrupt.json", "not valid JSON at line");
  expect_bad_input({"law", "--law", box.write("unknown.json", [&] {
                      auto l = nlohmann::json::parse(slurp(file));
                      l["gates"]["Gamma_onset"] = 0.2;
                      return l.dump();
                    }()).string()},
                   "gates.Gamma_onset", "unknown key");
}

TEST_CASE("dem run: a tiny cell end to end, with its record and JSON summary", "[cli][dem]") {
  vibrheo::test::TempDir box("vibrheo-cli-test");
  const auto record = (box.path() / "run.h5").string();
  const Result r = run({"dem", "run", "--n-particles", "60", "--L", "4", "--I", "2e-2", "--strain", "0.1", "--out",
                        record, "--json"});
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mu", "mu_stderr", "I", "H_mean", "n_particles", "steps", "wall_s", "particle_steps_per_s"})
    CHECK(j.contains(key));
  CHECK(j.at("n_particles").get<int>() == 60);
  CHECK(j.at("mu").get<double>() > 0.0);
  CHECK(fs::exists(record));
  CHECK_FALSE(fs::exists(record + ".checkpoint"));
  CHECK(r.err.empty());  // not a terminal: no progress output

  // dem profile reads the same record back: the run's numbers, and the profile with its shear rate.
  const Result p = run({"dem", "profile", record, "--json"});
  INFO(p.err);
  REQUIRE(p.rc == 0);
  const auto all = nlohmann::json::parse(p.out);
  REQUIRE(all.size() == 1);
  const auto& q = all.at(0);
  CHECK(q.at("mu").get<double>() == Approx(j.at("mu").get<double>()));
  CHECK(q.at("H_mean").get<double>() == Approx(j.at("H_mean").get<double>()));
  const auto& profile = q.at("profile");
  const auto bins = profile.at("z").size();
  CHECK(bins > 3);
  for (const char* key : {"vx", "gamma_dot", "phi", "T", "T_inst", "grains"}) CHECK(profile.at(key).size() == bins);
  for (const char* key : {"lower_half_share", "T_decay", "T_inst_decay", "v_top", "Gamma", "f_tilde"})
    CHECK(q.contains(key));
  expect_bad_input({"dem", "profile", (box.path() / "none.h5").string()}, "records", "does not exist");
}

TEST_CASE("predict shear-cell: the FEM's cell with dem run's flags, localised by a decaying vibration",
          "[cli][predict]") {
  const Result r = run({"predict", "shear-cell", "--json", "--strain", "2", "--seed", "3", "--threads", "2"});
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("mu").get<double>() > 0.05);
  CHECK(j.at("vibration").get<std::string>().find("none") != std::string::npos);
  CHECK(j.at("lower_half_share").get<double>() == Approx(0.5).epsilon(1e-6));
  for (const char* key : {"z", "u", "I", "mu", "A_tilde", "Gamma", "f_tilde", "A2_over_p", "mu_s_ratio"})
    CHECK(j.at("profile").contains(key));

  const Result d = run({"predict", "shear-cell", "--A-tilde", "0.316", "--Gamma", "64.6", "--H", "80",
                        "--decay-length", "5", "--json"});
  INFO(d.err);
  REQUIRE(d.rc == 0);
  const auto k = nlohmann::json::parse(d.out);
  CHECK(k.at("lower_half_share").get<double>() > 0.9);
  CHECK(k.at("vibration").get<std::string>().find("exp(-z / 5 d)") != std::string::npos);
  const auto& Gamma = k.at("profile").at("Gamma");
  CHECK(Gamma.back().get<double>() < 1e-3 * Gamma.front().get<double>());

  expect_bad_input({"predict", "shear-cell", "--Gamma", "10"}, "Gamma", "with A-tilde > 0");
  expect_bad_input({"predict", "shear-cell", "--H", "20", "--n-particles", "1000"}, "H", "one of them");
  expect_bad_input({"predict", "shear-cell", "--mu-g", "0.5"}, "mu-g", "allowed: 0");
  expect_bad_input({"predict", "shear-cell", "--en", "2"}, "en", "allowed");
}

TEST_CASE("dem run --scene incline and predict incline: one word apart, with the same flags", "[cli][incline]") {
  vibrheo::test::TempDir box("vibrheo-cli-test");
  const auto record = (box.path() / "layer.json").string();
  const std::vector<std::string> flags{"--theta", "10", "--height", "7", "--L", "4.5", "--time", "40",
                                       "--steps-per-collision", "25", "--A-tilde", "0.1", "--Gamma-g", "2"};
  std::vector<std::string> dem{"dem", "run", "--scene", "incline", "--out", record, "--json"};
  dem.insert(dem.end(), flags.begin(), flags.end());
  const Result r = run(dem);
  INFO(r.err);
  REQUIRE(r.rc == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"flux", "flux_stderr", "surface_velocity", "H_mean", "base_friction", "tan_theta", "flowing",
                          "profile", "profile_shape", "T_inst_decay", "active"})
    CHECK(j.contains(key));
  CHECK(j.at("flux").get<double>() > 0.0);
  // The record: the summary and the time series, and dem profile reads it back.
  const auto rec = nlohmann::json::parse(slurp(record));
  CHECK(rec.at("series").at("flux").size() == rec.at("series").at("time").size());
  CHECK_FALSE(fs::exists(record + ".checkpoint"));
  const Result p = run({"dem", "profile", record, "--json"});
  INFO(p.err);
  REQUIRE(p.rc == 0);
  const auto q = nlohmann::json::parse(p.out).at(0);
  CHECK(q.at("scene") == "incline");
  CHECK(q.at("flux").get<double>() == j.at("flux").get<double>());
  CHECK(q.at("T_inst_decay").at("length").get<double>() == j.at("T_inst_decay").at("length").get<double>());

  // The prediction takes the same line with one word changed, and says what vibration the law saw at each depth.
  std::vector<std::string> predict{"predict", "incline", "--scene", "incline", "--json"};
  predict.insert(predict.end(), flags.begin(), flags.end());
  const Result f = run(predict);
  INFO(f.err);
  REQUIRE(f.rc == 0);
  const auto k = nlohmann::json::parse(f.out);
  CHECK(k.at("flux").get<double>() > 0.0);
  CHECK(k.at("vibration").get<std::string>().find("every height") != std::string::npos);
  for (const char* key : {"z", "u", "p", "A_tilde", "Gamma", "f_tilde", "A2_over_p", "mu_s_ratio"})
    CHECK(k.at("profile").at(key).size() == k.at("profile").at("z").size());
  CHECK_FALSE(k.at("profile").contains("Theta"));
  // The same layer under the temperature law: Theta is a field of the prediction, positive everywhere and hottest at
  // the free surface (its bulk term grows as 1/p there).
  predict.insert(predict.end(), {"--law", "builtin:temperature"});
  const Result t = run(predict);
  INFO(t.err);
  REQUIRE(t.rc == 0);
  const auto kt = nlohmann::json::parse(t.out);
  CHECK(kt.at("law").get<std::string>() == "temperature law");
  const auto Theta = kt.at("profile").at("Theta").get<std::vector<double>>();
  REQUIRE(Theta.size() == kt.at("profile").at("z").size());
  CHECK(*std::min_element(Theta.begin(), Theta.end()) > 0.0);
  CHECK(Theta.back() == *std::max_element(Theta.begin(), Theta.end()));
  CHECK(kt.at("flux").get<double>() > 0.0);
  expect_bad_input({"predict", "incline", "--theta", "10", "--mu-g", "0.5"}, "mu-g", "allowed: 0");
  expect_bad_input({"dem", "run", "--scene", "incline", "--theta", "10", "--n-particles", "100"}, "n-particles",
                   "shear-cell input");
}

TEST_CASE("dem run: bad inputs get one message and exit code 2", "[cli][dem][errors]") {
  expect_bad_input({"dem", "run", "--en", "1.5"}, "en", "allowed: (0, 1]");
  expect_bad_input({"dem", "run", "--p-tilde", "-1e-3"}, "p-tilde", "allowed");
  expect_bad_input({"dem", "run", "--contact", "hook"}, "contact", "\"linear\", \"hertz\"");
  expect_bad_input({"dem", "run", "--A-tilde", "0.1"}, "Gamma", "allowed: Gamma or f-tilde");
  expect_bad_input({"dem", "run", "--threads", "0"}, "threads", "allowed: auto or an integer in [1, 64]");
  expect_bad_input({"dem", "run", "--threads", "two"}, "threads", "allowed: auto or an integer in [1, 64]");
  expect_bad_input({"dem", "run", "--n-particles", "12.5"}, "n-particles", "an integer");
  expect_bad_input({"dem", "run", "--steps-per-collision", "1.5"}, "steps-per-collision", "stability limit");
  expect_bad_input({"dem", "run", "--resume", "--out", "/tmp/nonexistent-vibrheo.h5"}, "resume", "no checkpoint");
  expect_bad_input({"dem", "run", "--checkpoint-every", "0.1"}, "checkpoint-every", "needs --out");
  expect_bad_input({"dem", "run", "--strain", "abc"}, "--strain", "not a number");
}

namespace {

// The rows of a `vibrheo fem` history.csv.
struct HistoryRow {
  double t = 0.0, rate = 0.0, slip = 0.0, friction = 0.0, band = 0.0;
  int shaking = 0;
};

std::vector<HistoryRow> read_history(const fs::path& path) {
  std::istringstream h(slurp(path));
  std::string line;
  std::getline(h, line);  // header
  std::vector<HistoryRow> rows;
  while (std::getline(h, line)) {
    HistoryRow r;
    REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%d", &r.t, &r.rate, &r.slip, &r.friction, &r.band,
                        &r.shaking) == 6);
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST_CASE("fem: every shipped 1D scene runs, with the Bagnold error where there is a reference", "[cli][fem]") {
  static vibrheo::test::TempDir box("vibrheo-cli-test");
  const std::string examples = std::string(VIBRHEO_SOURCE_DIR) + "/examples/fem/";
  for (const std::string name :
       {"bagnold-1d", "near-yield", "shaking-onset", "fault-gouge", "fault-gouge-rate", "fault-gouge-rate-temperature"}) {
    INFO(name);
    const auto out = box.path() / name;
    const Result r = run({"fem", "--config", examples + name + ".toml", "--out", out.string(), "--json"});
    INFO("stderr: " << r.err.substr(0, 2000));
    REQUIRE(r.rc == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["converged"] == true);
    CHECK(j["newton_iterations"].get<int>() > 0);
    CHECK(j["wall_s"].get<double>() < 60.0);
    if (name == "bagnold-1d" || name == "near-yield") {
      REQUIRE(j.contains("l2_error"));
      CHECK(j["l2_error"].get<double>() < 1e-4);
    } else {
      CHECK(!j.contains("l2_error"));
    }
    CHECK(fs::exists(out / "profiles.csv"));
    CHECK(fs::exists(out / "history.csv"));
    CHECK(fs::exists(out / "solution.pvd"));
    // The shaken transients restart IDA where the shaking switches on and off (t = 0.1 s and 1.1 s).
    if (name.rfind("fault-gouge", 0) == 0) CHECK(j["restarts"] == 2);
    CHECK(j["law_form"] == (name == "fault-gouge-rate-temperature" ? "temperature" : "gated"));
    if (name == "fault-gouge") {
      // The pre-stressed gouge slips while shaken (cm/s) and locks after: back to the regularisation's creep.
      double before = 0.0, during = 0.0, after = 0.0;
      for (const auto& row : read_history(out / "history.csv")) {
        if (row.t < 0.09) before = std::max(before, row.rate);
        if (row.shaking) during = std::max(during, row.rate);
        if (row.t > 1.5) after = std::max(after, row.rate);
      }
      CHECK(during > 1e-2);
      CHECK(before < 1e-2 * during);
      CHECK(after < 1e-2 * during);
      CHECK(j["slip"].get<double>() > 0.01);
    }
    if (name == "fault-gouge-rate" || name == "fault-gouge-rate-temperature") {
      // The shaken gouge's friction drops below the unshaken value and comes back.
      double before = 0.0, during = 1.0, after = 0.0;
      for (const auto& row : read_history(out / "history.csv")) {
        if (row.t < 0.09) before = row.friction;
        if (row.shaking) during = std::min(during, row.friction);
        after = row.friction;
      }
      CHECK(during < 0.8 * before);
      CHECK(after == Approx(before).epsilon(0.01));
    }
  }
}

TEST_CASE("fem: every shipped 2D scene runs and reports its error against the reference where it has one",
          "[cli][fem]") {
  static vibrheo::test::TempDir box("vibrheo-cli-test");
  const std::string examples = std::string(VIBRHEO_SOURCE_DIR) + "/examples/fem/";
  for (const std::string name : {"bagnold-2d", "plane-shear-2d", "slope-2d"}) {
    INFO(name);
    const auto out = box.path() / name;
    const Result r = run({"fem", "--config", examples + name + ".toml", "--out", out.string(), "--json"});
    INFO("stderr: " << r.err.substr(0, 2000));
    REQUIRE(r.rc == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["converged"] == true);
    CHECK(j["ranks"] == 1);
    CHECK(j["wall_s"].get<double>() < 60.0);
    CHECK(j["resolution_estimate"].get<double>() < 0.01);
    CHECK(fs::exists(out / "solution_00.pvtu"));
    if (name == "slope-2d") {
      CHECK(!j.contains("l2_error"));
      CHECK(j["max_speed"].get<double>() > 1e-2);          // the shaken slope flows ...
      // ... well posed under Barker-Gray but for a sliver: with the default law's pressure-dependent mu_s0
      // 0.02 % of the flowing area is ill posed (docs/fem.md, "Known limits").
      CHECK(j["ill_posed_flowing_fraction"].get<double>() < 1e-3);
      CHECK(j["cycles"].size() == 4);                      // 2 adaptive cycles + the check
    } else {
      REQUIRE(j.contains("l2_error"));
      CHECK(j["l2_error"].get<double>() < 1e-4);
      CHECK(fs::exists(out / "profile.csv"));
    }
  }
}

TEST_CASE("fem: bad 2D scene files are refused with the key", "[cli][fem][errors]") {
  static vibrheo::test::TempDir box("vibrheo-cli-test");
  const std::string strip = "[geometry]\nkind = \"strip\"\nthickness = 0.05\nlength = 0.02\nangle_deg = 10\n";
  expect_bad_input({"fem", "--config", box.write("steady.toml", strip + "[numerics]\nsteady = false\n").string()},
                   "numerics.steady", "the 2D solver is steady");
  expect_bad_input({"fem", "--config", box.write("cells.toml", strip + "[numerics]\ncells = 10\n").string()},
                   "numerics.cells", "allowed in [numerics]");
  expect_bad_input({"fem", "--config", box.write("deg.toml", strip + "[numerics]\ndegree = 1\n").string()},
                   "numerics.degree", "Taylor-Hood");
  expect_bad_input({"fem", "--config", box.write("vel.toml", strip + "[loading]\ndrive = \"top_velocity\"\n").string()},
                   "loading.drive", "1D layer drive");
  expect_bad_input(
      {"fem", "--config",
       box.write("crest.toml", "[geometry]\nkind = \"slope\"\nheight = 0.1\nbase_width = 0.2\ncrest_width = 0.3\n").string()},
      "geometry.crest_width", "");
  expect_bad_input({"fem", "--config", box.write("mesh.toml", "[geometry]\nkind = \"mesh\"\nfile = \"none.msh\"\n").string()},
                   "geometry.file", "cannot read");
  expect_bad_input({"fem", "--config", box.write("alpha.toml", strip + "[numerics]\nregularisation = \"barker_gray\"\nalpha = 3\n").string()},
                   "numerics.alpha", "");
}

TEST_CASE("fem: bad scene files are refused with the key and its line", "[cli][fem][errors]") {
  static vibrheo::test::TempDir box("vibrheo-cli-test");
  const std::string ok = "[geometry]\nthickness = 0.05\nangle_deg = 10\n";
  expect_bad_input({"fem", "--config", box.write("typo.toml", ok + "[numerics]\ncels = 10\n").string()},
                   "numerics.cels", "allowed in [numerics]");
  expect_bad_input({"fem", "--config", box.write("neg.toml", "[geometry]\nthickness = -1\n").string()},
                   "geometry.thickness", "> 0");
  expect_bad_input({"fem", "--config", box.write("missing.toml", "[geometry]\nangle_deg = 10\n").string()},
                   "geometry.thickness", "missing");
  expect_bad_input({"fem", "--config", box.write("type.toml", ok + "[material]\nd = \"fine\"\n").string()},
                   "material.d", "type.toml:5: expected a number");
  expect_bad_input({"fem", "--config", box.write("drive.toml", ok + "[loading]\ndrive = \"wind\"\n").string()},
                   "loading.drive", "allowed: gravity, top_stress, top_velocity");
  expect_bad_input({"fem", "--config", box.write("kind.toml", "[geometry]\nkind = \"dome\"\nthickness = 1\n").string()},
                   "geometry.kind", "allowed: layer");
  expect_bad_input({"fem", "--config", box.write("toml.toml", "[geometry\nthickness = 1\n").string()}, "scene",
                   "malformed TOML");
  expect_bad_input({"fem", "--config", box.write("en.toml", ok + "[material]\ne_n = 0\n").string()}, "material.e_n",
                   "(0, 1]");
  // The law's form: a name it does not know, a temperature law without its file, a form the file contradicts, and an
  // analytic reference (the gated law's) with the temperature law.
  const std::string temperature_law = std::string(VIBRHEO_SOURCE_DIR) + "/data/reference-temperature-law.json";
  expect_bad_input({"fem", "--config", box.write("form.toml", ok + "[law]\nform = \"kinetic\"\n").string()}, "law.form",
                   "allowed: gated");
  expect_bad_input({"fem", "--config",
                    box.write("nofile.toml", ok + "[law]\nform = \"temperature\"\nfile = \"builtin:paper-figures\"\n").string()},
                   "law.file", "allowed: builtin:temperature");
  expect_bad_input({"fem", "--config",
                    box.write("clash.toml", ok + "[law]\nform = \"gated\"\nfile = \"" + temperature_law + "\"\n").string()},
                   "law.form", "holds a temperature law");
  expect_bad_input({"fem", "--config",
                    box.write("ref.toml", ok + "[law]\nfile = \"" + temperature_law + "\"\n[reference]\nsolution = \"bagnold\"\n")
                        .string()},
                   "reference.solution", "the gated law's");
}

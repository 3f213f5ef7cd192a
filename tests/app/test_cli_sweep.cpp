// `vibrheo sweep` and `vibrheo dataset build` as a user runs them: outputs, exit codes, messages.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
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

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  q += '\'';
  return q;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs vibrheo with stderr to a file (not a terminal) and stdout captured.
Result run_vibrheo(const vibrheo::test::TempDir& box, const std::vector<std::string>& args) {
  std::string cmd = quoted(VIBRHEO_EXE);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += quoted(a);
  }
  const std::string err = box.file("stderr.txt");
  cmd += " 2>";
  cmd += quoted(err);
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

const std::string tiny_cell = R"([sweep]
name = "cli"
checkpoint_every = 0.05

[cell]
n_particles = 100
L = 4
I = 1e-2
strain = 0.1
steps_per_collision = 25
)";

}  // namespace

TEST_CASE("sweep --dry-run prints the expanded design and its cost and runs nothing", "[cli][sweep]") {
  vibrheo::test::TempDir box("vibrheo-cli-sweep");
  const auto file = box.write("s.toml", tiny_cell + R"(
[[grid]]
label = "scan"
A2_over_p = 10
Gamma = [30, 300]
f_tilde = 0.5
Gamma_window = [30, 300]
)");
  const auto r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("out"), "--dry-run"});
  INFO(r.err);
  REQUIRE(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("total: 3 runs") && Catch::Contains("core-hours") &&
                        Catch::Contains("en0.5_p0.001_I0.01_A0.1_G30_s1_") &&
                        Catch::Contains("crossing f_tilde = 1: 1"));
  CHECK_FALSE(fs::exists(box.file("out")));
  const auto j = run_vibrheo(box, {"sweep", "--config", file, "--dry-run", "--json"});
  REQUIRE(j.rc == 0);
  const auto o = nlohmann::json::parse(j.out);
  CHECK(o.at("runs") == 3);
  CHECK(o.at("core_hours").get<double>() > 0.0);
  CHECK(o.at("design").size() == 3);
  CHECK(o.at("design")[2].at("f_tilde") == 0.5);
}

TEST_CASE("sweep: bad sweep files and options get one message naming the key and exit code 2", "[cli][sweep][errors]") {
  vibrheo::test::TempDir box("vibrheo-cli-sweep");
  const auto bad = box.write("bad.toml", tiny_cell + "\n[[grid]]\nen = [0.5]\n");
  auto r = run_vibrheo(box, {"sweep", "--config", bad, "--out", box.file("out")});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::StartsWith("error: grid[0].en: ") && Catch::Contains("bad.toml:13") &&
                        Catch::Contains("unknown key"));
  CHECK_FALSE(fs::exists(box.file("out")));
  const auto range = box.write("range.toml", tiny_cell + "\n[[grid]]\ne_n = 2\n");
  r = run_vibrheo(box, {"sweep", "--config", range, "--out", box.file("out")});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("grid[0].e_n") && Catch::Contains("allowed: (0, 1]"));
  const auto good = box.write("good.toml", tiny_cell);
  r = run_vibrheo(box, {"sweep", "--config", good, "--out", box.file("out"), "--workers", "0"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("workers") && Catch::Contains("[1, 4096]"));
  r = run_vibrheo(box, {"sweep", "--config", good});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("out"));
}

TEST_CASE("sweep --adaptive: its options are checked and a replay repeats the sweep's choice", "[cli][sweep][adaptive]") {
  vibrheo::test::TempDir box("vibrheo-cli-sweep");
  const auto file = box.write("adaptive.toml", tiny_cell + R"(p_tilde = 1e-3

[[grid]]
label = "plain"
A_tilde = 0
I = [1e-2, 2e-2]

[[grid]]
label = "scan"
A2_over_p = [3, 10, 30, 100]
Gamma = 30
)");
  // The coarse start: the two unvibrated runs and three of the four amplitude levels.
  auto r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("a"), "--adaptive", "--budget", "4"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::StartsWith("error: budget: ") && Catch::Contains(">= 5"));
  CHECK_FALSE(fs::exists(box.file("a")));
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("a"), "--adaptive"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::StartsWith("error: budget: ") && Catch::Contains("missing"));
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("a"), "--budget", "6"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::StartsWith("error: budget: ") && Catch::Contains("--adaptive"));
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("a"), "--replay", box.file("x")});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::StartsWith("error: replay: "));
  r = run_vibrheo(box, {"sweep", "--config", file, "--dry-run", "--adaptive", "--budget", "6", "--json"});
  REQUIRE(r.rc == 0);
  CHECK(nlohmann::json::parse(r.out).at("adaptive").at("coarse_start") == 5);

  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("a"), "--adaptive", "--budget", "6", "--workers", "1",
                    "--json"});
  REQUIRE(r.rc == 0);
  const auto a = nlohmann::json::parse(r.out);
  CHECK(a.at("adaptive").at("done") == 6);
  CHECK(a.at("adaptive").at("ran") == 6);
  CHECK(a.at("adaptive").at("budget_reached") == true);
  CHECK(a.at("widths").contains("log10_A2_star"));
  CHECK(r.err.empty());
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("b"), "--adaptive", "--budget", "6", "--replay",
                    box.file("a"), "--json"});
  REQUIRE(r.rc == 0);
  CHECK(nlohmann::json::parse(r.out).at("adaptive").at("ran") == 6);
  auto chosen = [](const std::string& log) {
    std::vector<std::string> names;
    const auto j = nlohmann::json::parse(slurp(log));
    for (const auto& round : j.at("rounds"))
      for (const auto& run : round.at("runs")) names.push_back(run.at("name"));
    return names;
  };
  CHECK(chosen(box.file("a/adaptive.json")).size() == 6);
  CHECK(chosen(box.file("b/adaptive.json")) == chosen(box.file("a/adaptive.json")));
  // The replayed folder is an ordinary sweep folder.
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", box.file("b"), "--dry-run", "--json"});
  REQUIRE(r.rc == 0);
  std::size_t done = 0;
  const auto status = nlohmann::json::parse(r.out);
  for (const auto& run : status.at("design")) done += run.at("state") == "done";
  CHECK(done == 6);
}

TEST_CASE("sweep and dataset build end to end: quiet off a terminal and failures exit 1 after the others",
          "[cli][sweep][dataset]") {
  vibrheo::test::TempDir box("vibrheo-cli-sweep");
  const auto file = box.write("s.toml", tiny_cell + R"(
[[grid]]
label = "plain"
seed = [1, 2]

[[list]]
label = "soft"
p_tilde = 1e-2
cell = { max_overlap = 0.01 }
)");
  const auto out = box.file("out");
  auto r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--workers", "2", "--json"});
  INFO(r.err);
  CHECK(r.rc == 1);  // the soft run blew up twice
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("share").at("ran") == 2);
  CHECK(j.at("share").at("failed_now") == 1);
  CHECK(j.at("sweep").at("done") == 2);
  CHECK(j.at("sweep").at("failed") == 1);
  // Not a terminal: no progress line, only the two warnings of the failed run.
  CHECK(r.err.find('\r') == std::string::npos);
  CHECK_THAT(r.err, Catch::Contains("warning: run en0.5_p0.01_") && Catch::Contains("failed twice"));
  CHECK(fs::exists(fs::path(out) / "sweep.json"));

  // Again: nothing new to run, the failure still counts.
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", out});
  CHECK(r.rc == 1);
  CHECK_THAT(r.out, Catch::Contains("0 ran") && Catch::Contains("3 skipped") && Catch::Contains("2 done (0 from known datasets), 1 failed"));

  r = run_vibrheo(box, {"dataset", "build", out, "--out", box.file("d.h5"), "--json"});
  CHECK(r.rc == 0);
  CHECK(nlohmann::json::parse(r.out).at("rows") == 2);
  CHECK(r.err.empty());

  // A corrupt record: a warning naming it, the others kept.
  std::vector<fs::path> records;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "runs"))
    if (e.path().extension() == ".h5") records.push_back(e.path());
  REQUIRE(records.size() == 2);
  fs::resize_file(records[0], 100);
  r = run_vibrheo(box, {"dataset", "build", out, "--out", box.file("d2.h5")});
  CHECK(r.rc == 0);
  CHECK_THAT(r.out, Catch::Contains("1 rows") && Catch::Contains("1 records refused"));
  CHECK_THAT(r.err, Catch::StartsWith("warning: refused ") && Catch::Contains(records[0].string()));
  // Nothing readable: exit 1, no file.
  fs::resize_file(records[1], 100);
  r = run_vibrheo(box, {"dataset", "build", out, "--out", box.file("d3.h5")});
  CHECK(r.rc == 1);
  CHECK_THAT(r.err, Catch::Contains("no readable run record"));
  CHECK_FALSE(fs::exists(box.file("d3.h5")));
}

TEST_CASE("sweep --engine lammps: LAMMPS shears the runs into the same records, a failing LAMMPS is a failure record, "
          "--emit-jobs writes decks that a later sweep collects",
          "[cli][sweep][lammps]") {
  if (std::system("command -v lmp > /dev/null 2>&1") != 0)
    FAIL("lmp not found: the LAMMPS engine's tests need Debian's lammps (scripts/install_packages.sh)");
  vibrheo::test::TempDir box("vibrheo-cli-sweep");
  const auto file = box.write("s.toml", tiny_cell + R"(
[[grid]]
label = "plain"
A_tilde = 0
)");
  const auto out = box.file("out");
  // The LAMMPS options need the engine.
  auto r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--lmp", "lmp"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("lmp") && Catch::Contains("--engine lammps"));
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--engine", "gromacs"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("engine") && Catch::Contains("\"vibrheo\" or \"lammps\""));

  // A contact law the decks cannot reproduce is refused before any run, naming the run and the field.
  const auto low_e = box.write("low-e.toml", tiny_cell + R"(contact = "hertz"
e_n = 0.05

[[grid]]
label = "plain"
A_tilde = 0
)");
  r = run_vibrheo(box, {"sweep", "--config", low_e, "--out", box.file("low-e"), "--engine", "lammps"});
  CHECK(r.rc == 2);
  CHECK_THAT(r.err, Catch::Contains("engine: run en0.05_") && Catch::Contains("contact.e_n"));
  CHECK_FALSE(fs::exists(box.file("low-e")));

  // A LAMMPS that exits non-zero: a failure record with its diagnosis, no number.
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--engine", "lammps", "--lmp", "false", "--json"});
  CHECK(r.rc == 1);
  auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("engine") == "lammps");
  CHECK(j.at("sweep").at("failed") == 1);
  fs::path failed;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "runs"))
    if (e.path().string().ends_with(".failed.json")) failed = e.path();
  REQUIRE_FALSE(failed.empty());
  const auto record = nlohmann::json::parse(slurp(failed));
  CHECK(record.at("kind") == "lammps");
  CHECK_THAT(record.at("diagnosis").get<std::string>(), Catch::Contains("LAMMPS failed (exit status 1)"));

  // --emit-jobs: the deck and the job array, no run; the run stays pending.
  const auto jobs = box.file("jobs");
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--engine", "lammps", "--retry-failed", "--emit-jobs",
                        jobs, "--json"});
  INFO(r.err);
  CHECK(r.rc == 0);
  j = nlohmann::json::parse(r.out);
  CHECK(j.at("share").at("emitted") == 1);
  CHECK(j.at("sweep").at("pending") == 1);
  REQUIRE(fs::exists(fs::path(jobs) / "lammps-array.sh"));
  const auto run_dir = slurp(fs::path(jobs) / "runs.txt");
  REQUIRE(run_dir.ends_with(".lammps\n"));
  const fs::path deck = fs::path(run_dir.substr(0, run_dir.size() - 1)) / "in.shear";
  REQUIRE(fs::exists(deck));
  CHECK_THAT(slurp(deck), Catch::Contains("read_data cell.data\n"));  // the folder can move to a cluster
  // The job array's task 1, as a scheduler would start it; then the same sweep collects it.
  REQUIRE(std::system(("sh " + quoted((fs::path(jobs) / "lammps-array.sh").string()) + " 1").c_str()) == 0);
  r = run_vibrheo(box, {"sweep", "--config", file, "--out", out, "--engine", "lammps", "--json"});
  CHECK(r.rc == 0);
  j = nlohmann::json::parse(r.out);
  CHECK(j.at("share").at("ran") == 1);
  CHECK(j.at("sweep").at("done") == 1);

  // The record reads like an embedded one; the dataset counts it under its engine.
  r = run_vibrheo(box, {"dataset", "build", out, "--out", box.file("d.h5"), "--json"});
  CHECK(r.rc == 0);
  const auto engines = nlohmann::json::parse(r.out).at("engines");
  REQUIRE(engines.size() == 1);
  CHECK_THAT(engines.begin().key(), Catch::StartsWith("LAMMPS ("));
}

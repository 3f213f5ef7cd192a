// The sweep file: parsing, strict rejection naming key and line, the design's expansion, run names, costs.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>

#include "vibrheo/calibration/sweep_design.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace cal = vibrheo::calibration;
using vibrheo::rheology::InputError;

namespace {

const std::string cell = R"(
[sweep]
name = "test"
checkpoint_every = 0.2

[cell]
n_particles = 150
L = 5
strain = 0.5
steps_per_collision = 25
)";

// The error a bad file raises: its field and message.
InputError error_of(const std::string& text) {
  try {
    (void)cal::parse_sweep(text, "bad.toml");
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError for:\n" << text);
  return InputError("", "");
}

void expect_rejected(const std::string& text, const std::string& field, const std::string& where,
                     const std::string& says) {
  const auto e = error_of(text);
  INFO(e.what());
  CHECK(e.field() == field);
  CHECK_THAT(e.what(), Catch::Contains(where) && Catch::Contains(says));
}

}  // namespace

TEST_CASE("the paper's protocol: a Gamma scan for each e_n x p_tilde x A2_over_p with Gamma and f_tilde points",
          "[calibration][design]") {
  const auto d = cal::parse_sweep(cell + R"(
[[grid]]
label = "scans"
e_n = [0.2, 0.5, 0.8]
p_tilde = [1e-4, 1e-3, 1e-2]
A2_over_p = { from = 1e-2, to = 1e3, n = 6, spacing = "log" }
Gamma = [30, 100]
f_tilde = 0.5
Gamma_window = [30, 300]
)",
                                  "scan.toml");
  REQUIRE(d.runs.size() == 3 * 3 * 6 * 3);
  REQUIRE(d.scans.size() == 3 * 3 * 6);
  CHECK(d.duplicates == 0);
  CHECK(d.settings.name == "test");
  CHECK(d.settings.checkpoint_every == 0.2);
  // The log range gives the decades exactly, and A_tilde = (A2_over_p p_tilde)^(1/2).
  std::set<double> a2;
  for (const auto& r : d.runs) {
    a2.insert(r.A2_over_p);
    CHECK(r.config.n_particles == 150);
    CHECK(r.config.steps_per_collision == 25.0);
    CHECK(r.A2_over_p == Approx(r.config.A_tilde * r.config.A_tilde / r.config.p_tilde).epsilon(1e-14));
    CHECK(r.labels == std::vector<std::string>{"scans"});
  }
  std::set<double> decades;
  for (double v : a2) decades.insert(std::round(std::log10(v)));
  CHECK(decades == std::set<double>{-2, -1, 0, 1, 2, 3});
  for (double v : a2) CHECK(v == Approx(std::pow(10.0, std::round(std::log10(v)))).epsilon(1e-11));
  // Each scan: the Gamma points, then the f_tilde point, at one (e_n, p_tilde, A_tilde).
  for (const auto& s : d.scans) {
    REQUIRE(s.runs.size() == 3);
    const auto& g30 = d.runs[s.runs[0]];
    const auto& g100 = d.runs[s.runs[1]];
    const auto& f05 = d.runs[s.runs[2]];
    for (const auto* r : {&g30, &g100, &f05}) {
      CHECK(r->config.e_n == s.e_n);
      CHECK(r->config.p_tilde == s.p_tilde);
      CHECK(r->config.A_tilde == s.A_tilde);
    }
    CHECK(*g30.config.Gamma == 30.0);
    CHECK_FALSE(g30.config.f_tilde);
    CHECK(g30.f_tilde == Approx(std::sqrt(30.0 * s.p_tilde / s.A_tilde)).epsilon(1e-14));
    CHECK(*g100.config.Gamma == 100.0);
    CHECK(*f05.config.f_tilde == 0.5);
    CHECK_FALSE(f05.config.Gamma);
    CHECK(f05.Gamma == Approx(0.25 * s.A_tilde / s.p_tilde).epsilon(1e-14));  // f_tilde^2 = Gamma p / A
    // f_tilde < 1 inside the window needs Gamma < A_tilde / p_tilde.
    const auto c = cal::scan_coverage(d, s);
    CHECK(c.Gamma_at_f_tilde_1 == Approx(s.A_tilde / s.p_tilde));
    CHECK(c.below_1_in_window == (30.0 < c.Gamma_at_f_tilde_1));
    // Gamma 30 and 100, and the f_tilde = 0.5 point (at Gamma = A/(4 p)) when it falls inside [30, 300].
    const double G05 = 0.25 * s.A_tilde / s.p_tilde;
    CHECK(c.in_window == 2u + (G05 >= 30.0 && G05 <= 300.0 ? 1u : 0u));
    CHECK(c.crosses_1 == (std::min(30.0, G05) < c.Gamma_at_f_tilde_1 && 100.0 > c.Gamma_at_f_tilde_1));
  }
}

TEST_CASE("run names are stable and readable and change with any input", "[calibration][design]") {
  const std::string text = cell + "[[grid]]\nI = [1e-3, 1e-2]\nseed = [1, 2]\n";
  const auto a = cal::parse_sweep(text, "a.toml");
  const auto b = cal::parse_sweep(text, "b.toml");
  REQUIRE(a.runs.size() == 4);
  std::set<std::string> names;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    CHECK(a.runs[i].name == b.runs[i].name);
    names.insert(a.runs[i].name);
  }
  CHECK(names.size() == 4);
  CHECK_THAT(a.runs[0].name, Catch::StartsWith("en0.5_p0.001_I0.001_A0_s1_"));
  // Any field, e.g. the strain, changes the hash.
  auto c = a.runs[0].config;
  c.strain = 0.6;
  CHECK(cal::run_name(c) != a.runs[0].name);
  c = a.runs[0].config;
  c.samples_per_strain = 401;
  CHECK(cal::run_name(c) != a.runs[0].name);
  CHECK(cal::run_name(a.runs[0].config) == a.runs[0].name);
}

TEST_CASE("explicit lists and merged duplicates and unvibrated points and f_tilde_max", "[calibration][design]") {
  const auto d = cal::parse_sweep(cell + R"(
[[list]]
label = "mu-of-I"
I = [1e-3, 1e-2, 1e-1]
e_n = 0.5

[[grid]]
label = "mu_s0"
e_n = [0.2, 0.5]
A_tilde = 0
Gamma = [10, 100]       # no vibration: the Gamma axis does not apply

[[grid]]
label = "cut"
A_tilde = 0.01
p_tilde = 1e-3
f_tilde = [0.5, 2, 20]
f_tilde_max = 10
)",
                                  "mixed.toml");
  // 3 + (2 e_n, the Gamma axis collapsed: 4 points, 2 duplicates of which e_n = 0.5, I = 1e-3 is also mu-of-I's)
  // + 2 (f_tilde = 20 left out).
  CHECK(d.runs.size() == 3 + 1 + 2);
  CHECK(d.duplicates == 3);
  REQUIRE(d.left_out.size() == 1);
  CHECK_THAT(d.left_out[0].reason, Catch::Contains("f_tilde = 20") && Catch::Contains("f_tilde_max = 10"));
  CHECK(d.blocks.size() == 3);
  CHECK(d.blocks[1].points == 4);
  const auto& shared = d.runs[0];  // I = 1e-3, e_n = 0.5, no vibration: asked for by both blocks
  CHECK(shared.labels == std::vector<std::string>{"mu-of-I", "mu_s0"});
  CHECK_FALSE(shared.config.Gamma);
  CHECK(shared.Gamma == 0.0);
  CHECK(d.runs[1].config.I == 1e-2);
  CHECK(d.runs[2].config.I == 1e-1);
  CHECK(d.runs[3].config.e_n == 0.2);
  REQUIRE(d.scans.size() == 1);
  CHECK(d.scans[0].runs.size() == 2);
}

TEST_CASE("a file with no design block is one run of its fixed settings", "[calibration][design]") {
  const auto d = cal::parse_sweep(cell, "one.toml");
  REQUIRE(d.runs.size() == 1);
  CHECK(d.runs[0].config.n_particles == 150);
  CHECK(d.runs[0].labels == std::vector<std::string>{"cell"});
}

TEST_CASE("bad sweep files are refused naming the key and its line", "[calibration][design][errors]") {
  expect_rejected("[sweeps]\nname = 'x'\n", "sweeps", "bad.toml:1", "unknown key");
  expect_rejected("[cell]\nn_particles = 100\nnparticles = 3\n", "cell.nparticles", "bad.toml:3",
                  "allowed in cell: A_tilde");
  expect_rejected("[cell]\nn_particles = 1.5\n", "cell.n_particles", "bad.toml:2", "expected an integer");
  expect_rejected("[cell]\ne_n = \"half\"\n", "cell.e_n", "bad.toml:2", "expected a number");
  expect_rejected("[cell]\np_tilde = 0.5\n", "cell.p_tilde", "bad.toml:2", "allowed");
  expect_rejected("[sweep]\ncheckpoint_every = -1\n", "sweep.checkpoint_every", "bad.toml:2", "allowed: > 0");
  expect_rejected("[[grid]]\ne_n = [0.5, 1.5]\n", "grid[0].e_n", "bad.toml:2", "allowed: (0, 1]");
  expect_rejected("[[grid]]\nA_tilde = 0.1\nA2_over_p = 3\nGamma = 1\n", "grid[0].A2_over_p", "bad.toml:3",
                  "not both");
  expect_rejected("[[grid]]\nA_tilde = 0.1\n", "grid[0].Gamma", "bad.toml:1", "Gamma or f-tilde");
  expect_rejected("[[grid]]\nI = []\n", "grid[0].I", "bad.toml:2", "empty list");
  expect_rejected("[[grid]]\nI = [1e-3, \"x\"]\n", "grid[0].I", "bad.toml:2", "expected a number");
  expect_rejected("[[grid]]\nI = { from = 1e-3, to = 1e-1, n = 3 }\n", "grid[0].I.spacing", "bad.toml:2",
                  "missing");
  expect_rejected("[[grid]]\nI = { from = 1e-3, to = 1e-1, n = 3, spacing = \"geometric\" }\n",
                  "grid[0].I.spacing", "bad.toml:2", "allowed: \"log\", \"linear\"");
  expect_rejected("[[grid]]\nA_tilde = { from = 0, to = 1, n = 3, spacing = \"log\" }\nGamma = 1\n",
                  "grid[0].A_tilde.from", "bad.toml:2", "from > 0");
  expect_rejected("[[grid]]\nI = 1e-3\n\n[[grid]]\nseed = 1.5\n", "grid[1].seed", "bad.toml:5", "integer");
  expect_rejected("[[grid]]\nwindow = [1, 2]\n", "grid[0].window", "bad.toml:2", "allowed in grid[0]");
  expect_rejected("[[grid]]\nGamma_window = [300, 30]\n", "grid[0].Gamma_window", "bad.toml:2", "low < high");
  expect_rejected("[[grid]]\ncell = { strain = -1 }\n", "grid[0].cell.strain", "bad.toml:2", "allowed");
  expect_rejected("[[list]]\nI = [1e-3, 1e-2]\ne_n = [0.2, 0.5, 0.8]\n", "list[0].e_n", "bad.toml:3",
                  "3 values, but I has 2");
  expect_rejected("[[list]]\nA_tilde = 0.1\nGamma = 1\nf_tilde = 0.5\n", "list[0].f_tilde", "bad.toml:4",
                  "Gamma or f_tilde");
  expect_rejected("[[grid]]\nA_tilde = 0.1\nf_tilde = [0.5, 2]\nf_tilde_max = 0.1\n", "grid", "bad.toml",
                  "no runs");
  expect_rejected("[cell]\nI = 1e-3\nstrain = \n", "sweep file", "bad.toml:3", "malformed TOML");
  expect_rejected("grid = 3\n", "grid", "bad.toml:1", "design blocks");
}

TEST_CASE("the cost estimate follows the time step: steps ~ strain / (I sqrt(p_tilde))", "[calibration][design]") {
  const auto d = cal::parse_sweep(cell + "[[grid]]\np_tilde = [1e-4, 1e-2]\nI = [1e-3, 1e-2]\n", "cost.toml");
  const auto cost = cal::estimate_cost(d);
  REQUIRE(cost.runs.size() == 4);
  // Runs in order (p 1e-4, I 1e-3), (1e-4, 1e-2), (1e-2, 1e-3), (1e-2, 1e-2).
  const auto steps = [&](std::size_t i) { return static_cast<double>(cost.runs[i].steps); };
  CHECK(steps(0) / steps(1) == Approx(10.0).epsilon(1e-4));  // 1/I
  CHECK(steps(0) / steps(2) == Approx(10.0).epsilon(1e-4));  // 1/sqrt(p_tilde)
  CHECK(cost.runs[0].particles > 150);                       // the walls count too
  double total = 0.0;
  for (const auto& r : cost.runs) {
    CHECK(r.core_seconds == Approx(r.particle_steps / d.settings.particle_steps_per_s));
    total += r.core_seconds;
  }
  CHECK(cost.core_seconds == Approx(total));
}

// Adaptive sampling (calibration/adaptive.hpp): on the synthetic oracle (the law with the DEM's noise), the
// choice of slope points, the priority of parameters not yet identifiable, resuming, the budget's check;
// and on real tiny cells, the folder source and its replay.


#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "vibrheo/calibration/adaptive.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "test_support.hpp"

namespace cal = vibrheo::calibration;
namespace fs = std::filesystem;
namespace rh = vibrheo::rheology;

namespace {

rh::VibrationLawParameters true_law() {
  auto P = rh::VibrationLawParameters::paper_figures();
  P.anchors = {{0.2, 0.76, 1e2}, {0.5, 0.92, 1e1}, {0.8, 0.90, 1e0}};
  return P;
}

const char* cell = R"(
[cell]
n_particles = 1000
L = 7.07
strain = 2
steps_per_collision = 25
I = 1e-3

[[grid]]
label = "mu-of-I"
e_n = 0.5
p_tilde = 1e-4
A_tilde = 0
I = [1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
)";

// A fine grid: two pressures, 17 amplitude levels over four decades, each scan a readable Gamma = 30
// point and an f_tilde = 2 point the staged fit does not read.
cal::SweepDesign fine_grid() {
  return cal::parse_sweep(std::string(cell) + R"(
[[grid]]
label = "scans"
e_n = 0.5
p_tilde = [1e-5, 1e-4]
A2_over_p = { from = 1e-1, to = 1e3, n = 17, spacing = "log" }
Gamma = 30
f_tilde = 2
)",
                          "fine.toml");
}

// One pressure, amplitude levels one decade apart.
cal::SweepDesign decades(const std::string& pressures = "1e-4") {
  return cal::parse_sweep(std::string(cell) + R"(
[[grid]]
label = "scans"
e_n = 0.5
p_tilde = [)" + pressures + R"(]
A2_over_p = [1e-2, 1e-1, 1, 10, 100, 1e3, 1e4]
Gamma = 30
)",
                          "decades.toml");
}

std::vector<cal::RunOutcome> outcomes_with(cal::SyntheticSource& source, const std::vector<std::size_t>& done) {
  source.reset();
  source.run(done);
  return source.outcomes();
}

std::size_t run_at(const cal::SweepDesign& d, double p, double A2p) {
  for (std::size_t i = 0; i < d.runs.size(); ++i)
    if (d.runs[i].config.A_tilde > 0.0 && std::abs(d.runs[i].config.p_tilde - p) < 1e-12 * p &&
        std::abs(std::log10(d.runs[i].A2_over_p / A2p)) < 1e-6)
      return i;
  throw std::logic_error("no such run");
}

std::vector<std::size_t> unvibrated(const cal::SweepDesign& d) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < d.runs.size(); ++i)
    if (d.runs[i].config.A_tilde == 0.0) v.push_back(i);
  return v;
}

// The names in the order the rounds chose them.
std::vector<std::string> sequence(const cal::AdaptiveResult& r) {
  std::vector<std::string> s;
  for (const auto& round : r.rounds) s.insert(s.end(), round.names.begin(), round.names.end());
  return s;
}

// Whether every (p_tilde, e_n)'s log10 A*^2 width is within (1 + tol) of the target's.
bool reached(const cal::ParameterWidths& w, const cal::ParameterWidths& target, double tol) {
  if (!w.fitted) return false;
  for (std::size_t g = 0; g < target.sigmoids.size(); ++g) {
    if (!target.sigmoids[g].log10_A2_star) continue;
    if (!w.sigmoids[g].log10_A2_star || *w.sigmoids[g].log10_A2_star > (1.0 + tol) * *target.sigmoids[g].log10_A2_star)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("the coarse start takes the unvibrated runs and three readable levels per scan family", "[adaptive]") {
  const auto d = fine_grid();
  REQUIRE(d.runs.size() == 5 + 2 * 17 * 2);
  const auto coarse = cal::coarse_start(d, {});
  REQUIRE(coarse.size() == 5 + 2 * 3);
  std::map<double, std::vector<double>> levels;
  for (auto i : coarse) {
    const auto& r = d.runs[i];
    if (r.config.A_tilde == 0.0) continue;
    CHECK(r.Gamma == Approx(30.0));  // the readable run, not the f_tilde = 2 one
    levels[r.config.p_tilde].push_back(r.A2_over_p);
  }
  for (const auto& [p, a] : levels) {
    INFO("p_tilde " << p);
    REQUIRE(a.size() == 3);
    CHECK(a[0] == Approx(1e-1));
    CHECK(a[1] == Approx(10.0));  // the middle level of 17 spanning 1e-1 .. 1e3
    CHECK(a[2] == Approx(1e3));
  }
}

TEST_CASE("a budget below the coarse start is an input error naming the budget", "[adaptive][errors]") {
  const auto d = fine_grid();
  cal::SyntheticSource source(d, true_law(), 1);
  cal::AdaptiveOptions o;
  o.budget = 10;  // the coarse start has 11 runs
  try {
    cal::run_adaptive(d, source, o);
    FAIL("no error");
  } catch (const rh::InputError& e) {
    CHECK(e.field() == "budget");
    CHECK_THAT(std::string(e.what()), Catch::Contains("11"));
  }
  o.budget = 20;
  o.coarse_levels = 1;
  CHECK_THROWS_AS(cal::run_adaptive(d, source, o), rh::InputError);
  const auto no_mu_s0 = cal::parse_sweep(R"(
[[grid]]
A2_over_p = [1, 10]
Gamma = 30
)",
                                         "vibrated-only.toml");
  try {
    cal::coarse_start(no_mu_s0, {});
    FAIL("no error");
  } catch (const rh::InputError& e) {
    CHECK(e.field() == "config");
  }
}

TEST_CASE("adaptive sampling prefers a slope point over a plateau point", "[adaptive]") {
  const auto d = decades();
  cal::SyntheticSource source(d, true_law(), 3);
  // At p_tilde 1e-4 the fit reads the levels 0.1 - 1e4 (at 1e-2, f_tilde > 1 at Gamma = 30): the coarse start
  // takes 0.1, 100 and 1e4. The law's half point is at A2_over_p = 12: 1 and 10 lie on the slope, 1e3 on a
  // plateau, and 1e-2 is not read at all.
  const auto coarse = cal::coarse_start(d, {});
  REQUIRE(coarse.size() == 5 + 3);
  const auto outcomes = outcomes_with(source, coarse);
  const auto sel = cal::select_runs(d, outcomes, {}, 4);
  REQUIRE(sel.runs.size() == 4);
  auto A2p = [&](std::size_t k) { return d.runs[sel.runs[k]].A2_over_p; };
  CHECK(std::min(A2p(0), A2p(1)) == Approx(1.0));
  CHECK(std::max(A2p(0), A2p(1)) == Approx(10.0));
  CHECK(A2p(2) == Approx(1e3));
  CHECK(A2p(3) == Approx(1e-2));
  CHECK(sel.criterion[0] >= sel.criterion[1]);
  CHECK(sel.criterion[1] > 2.0 * sel.criterion[2]);  // a plateau point brings far less
  CHECK(sel.criterion[3] == 0.0);                     // and a run the fit does not read nothing
  CHECK(sel.widths.sigmoids.at(0).log10_A2_star.has_value());
  // The same records give the same choice.
  const auto again = cal::select_runs(d, outcomes, {}, 4);
  CHECK(again.runs == sel.runs);
  CHECK(again.criterion == sel.criterion);
}

TEST_CASE("an amplitude law that is not identifiable comes first until it is", "[adaptive]") {
  const auto d = decades("1e-5, 1e-4");
  cal::SyntheticSource source(d, true_law(), 5);
  // p_tilde 1e-4: its coarse levels, its A*^2 identifiable. p_tilde 1e-5 (half point at A2_over_p = 14):
  // only two points on the upper plateau, 1e-2 and 0.1.
  auto done = unvibrated(d);
  for (double a : {0.1, 100.0, 1e4}) done.push_back(run_at(d, 1e-4, a));
  for (double a : {1e-2, 0.1}) done.push_back(run_at(d, 1e-5, a));
  auto outcomes = outcomes_with(source, done);
  // Groups by e_n, then p_tilde: 1e-5 first.
  auto sel = cal::select_runs(d, outcomes, {}, 1);
  REQUIRE(sel.runs.size() == 1);
  CHECK_FALSE(sel.widths.sigmoids.at(0).log10_A2_star.has_value());
  CHECK(sel.widths.sigmoids.at(1).log10_A2_star.has_value());
  // Its runs come first, the first one beyond the plateau, until its A*^2 is identifiable.
  std::size_t picks = 0;
  while (!sel.widths.sigmoids.at(0).log10_A2_star && picks < 5) {
    REQUIRE(sel.runs.size() == 1);
    const auto& pick = d.runs[sel.runs[0]];
    INFO("pick " << picks << ": p_tilde " << pick.config.p_tilde << ", A2_over_p " << pick.A2_over_p);
    CHECK(pick.config.p_tilde == Approx(1e-5));
    CHECK(pick.A2_over_p > 0.5);
    done.push_back(sel.runs[0]);
    ++picks;
    outcomes = outcomes_with(source, done);
    sel = cal::select_runs(d, outcomes, {}, 1);
  }
  CHECK(picks <= 2);
  CHECK(sel.widths.sigmoids.at(0).log10_A2_star.has_value());
}

TEST_CASE("adaptive sampling reaches the full grid's log10 A*^2 widths with far fewer runs", "[adaptive]") {
  const auto d = fine_grid();
  for (std::uint64_t seed : {1, 2, 3}) {
    INFO("noise seed " << seed);
    cal::SyntheticSource source(d, true_law(), seed);
    std::vector<cal::DatasetRow> all;
    for (std::size_t i = 0; i < d.runs.size(); ++i) all.push_back(source.row(i));
    const auto grid = cal::parameter_widths(cal::fit_staged(all), d);
    REQUIRE(grid.sigmoids.size() == 2);
    REQUIRE(grid.sigmoids[0].log10_A2_star.has_value());
    REQUIRE(grid.sigmoids[1].log10_A2_star.has_value());

    cal::AdaptiveOptions o;
    o.budget = d.runs.size();
    const auto r = cal::run_adaptive(d, source, o);
    CHECK(r.exhausted);
    std::size_t needed = 0;
    for (const auto& round : r.rounds)
      if (reached(round.widths, grid, 0.1)) {
        needed = round.done_before;
        break;
      }
    INFO("adaptive: " << needed << " runs; grid: " << d.runs.size());
    CHECK(needed > 0);
    CHECK(needed <= d.runs.size() / 2);
  }
}

TEST_CASE("resuming an adaptive sweep gives the same sequence", "[adaptive]") {
  vibrheo::test::TempDir tmp("vibrheo-adaptive-test");
  const auto d = decades("1e-4, 1e-3");
  cal::AdaptiveOptions o;
  o.batch = 2;
  o.budget = 14;
  o.log_path = tmp.file("whole.json");
  cal::SyntheticSource whole_source(d, true_law(), 7);
  const auto whole = cal::run_adaptive(d, whole_source, o);
  CHECK(whole.budget_reached);
  CHECK(whole.done == 14);

  SECTION("stopped at a smaller budget, then continued") {
    cal::SyntheticSource source(d, true_law(), 7);
    o.log_path = tmp.file("parts.json");
    o.budget = 11;
    const auto first = cal::run_adaptive(d, source, o);
    CHECK(first.done == 11);
    o.budget = 14;
    const auto second = cal::run_adaptive(d, source, o);
    CHECK(second.done == 14);
    CHECK(second.rounds_this_session < second.rounds.size() - 1);
    CHECK(sequence(second) == sequence(whole));
  }
  SECTION("killed in the middle of a round") {
    // A source that dies after the first run of the third round.
    struct Dying final : cal::RunSource {
      cal::SyntheticSource& inner;
      int rounds = 0;
      explicit Dying(cal::SyntheticSource& s) : inner(s) {}
      std::vector<cal::RunOutcome> outcomes() override { return inner.outcomes(); }
      void run(const std::vector<std::size_t>& runs) override {
        if (++rounds < 3) return inner.run(runs);
        inner.run({runs.front()});
        throw std::runtime_error("killed");
      }
    };
    cal::SyntheticSource source(d, true_law(), 7);
    Dying dying(source);
    o.log_path = tmp.file("killed.json");
    CHECK_THROWS_WITH(cal::run_adaptive(d, dying, o), "killed");
    const auto resumed = cal::run_adaptive(d, source, o);
    CHECK(resumed.done == 14);
    CHECK(sequence(resumed) == sequence(whole));
  }
  // The log: rounds with their runs, criteria and widths, and the final widths.
  std::ifstream in(tmp.file("whole.json"));
  const auto j = nlohmann::json::parse(in);
  CHECK(j.at("format") == "vibrheo-adaptive-1");
  CHECK(j.at("rounds").at(0).at("kind") == "coarse");
  CHECK(j.at("rounds").at(1).at("runs").size() == 2);
  CHECK(j.at("rounds").at(1).at("runs").at(0).contains("criterion"));
  CHECK(j.at("rounds").at(1).at("widths").at("log10_A2_star").size() == 2);
  CHECK(j.at("final").at("done") == 14);
}

TEST_CASE("adaptive sampling runs real tiny cells in a sweep folder and a replay repeats it", "[adaptive][sweep]") {
  vibrheo::test::TempDir tmp("vibrheo-adaptive-test");
  // Tiny cells (100 grains, I = 1e-2, strain 0.2): a fraction of a second each.
  const auto d = cal::parse_sweep(R"(
[sweep]
checkpoint_every = 0.05

[cell]
n_particles = 100
L = 4
I = 1e-2
p_tilde = 1e-3
steps_per_collision = 25
strain = 0.2

[[grid]]
label = "plain"
A_tilde = 0
I = [1e-2, 2e-2]

[[grid]]
label = "scan"
A2_over_p = [1, 3, 10, 30, 100]
Gamma = 30
)",
                                  "tiny.toml");
  REQUIRE(d.runs.size() == 7);
  cal::AdaptiveOptions o;
  o.budget = 6;
  std::vector<std::string> messages;
  cal::SweepOptions so;
  so.workers = 1;
  so.warn = [&](const std::string& m) { messages.push_back(m); };

  so.out_dir = tmp.file("dem");
  o.log_path = tmp.file("dem/adaptive.json");
  cal::AdaptiveResult dem;
  {
    cal::SweepFolderSource source(d, so);
    dem = cal::run_adaptive(d, source, o);
    CHECK(source.ran() == 6);
  }
  CHECK(dem.done == 6);
  CHECK(dem.budget_reached);
  CHECK(messages.empty());
  CHECK(fs::exists(tmp.file("dem/sweep.json")));
  CHECK_FALSE(fs::exists(tmp.file("dem/adaptive.lock")));
  {
    // Run again: nothing left to do within the budget.
    cal::SweepFolderSource source(d, so);
    const auto again = cal::run_adaptive(d, source, o);
    CHECK(source.ran() == 0);
    CHECK(sequence(again) == sequence(dem));
  }

  so.out_dir = tmp.file("replay");
  o.log_path = tmp.file("replay/adaptive.json");
  {
    cal::SweepFolderSource source(d, so, tmp.file("dem"));
    const auto replay = cal::run_adaptive(d, source, o);
    CHECK(source.ran() == 6);
    CHECK(sequence(replay) == sequence(dem));
  }
  // One run more than the source folder has: the replay names it.
  o.budget = 7;
  {
    cal::SweepFolderSource source(d, so, tmp.file("dem"));
    try {
      cal::run_adaptive(d, source, o);
      FAIL("no error");
    } catch (const rh::InputError& e) {
      CHECK(e.field() == "replay");
      CHECK_THAT(std::string(e.what()), Catch::Contains("has no record of run"));
    }
  }
}

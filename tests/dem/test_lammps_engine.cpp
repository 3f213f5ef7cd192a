// LAMMPS as the engine of a shear-cell run (dem/lammps_engine.hpp): its failures become errors with LAMMPS's own
// message, its garbage is refused, and on the same prepared cell it measures the embedded engine's mu.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include "test_support.hpp"
#include "vibrheo/dem/lammps_engine.hpp"
#include "vibrheo/dem/lammps_export.hpp"
#include "vibrheo/dem/shear_cell.hpp"

using namespace vibrheo::dem;
namespace fs = std::filesystem;

namespace {

// A small cell of the standard protocol, fast enough for a test: 200 grains, I = 1e-2, t_c/25.
ShearCellConfig small_cell(double mu_g, double A_tilde, double strain) {
  ShearCellConfig c;
  c.n_particles = 200;
  c.L = 5.0;
  c.I = 1e-2;
  c.p_tilde = 1e-3;
  c.e_n = 0.5;
  c.mu_g = mu_g;
  c.strain = strain;
  c.steps_per_collision = 25.0;
  if (A_tilde > 0.0) {
    c.A_tilde = A_tilde;
    c.Gamma = 30.0;
  }
  return c;
}

// A stand-in for lmp: a shell script that writes the given log and series and exits with `rc`.
std::string fake_lammps(const vibrheo::test::TempDir& box, const std::string& log, const std::string& series, int rc) {
  const auto log_file = box.write("fake.log", log);
  const auto series_file = box.write("fake.series", series);
  const auto script = box.write("fake-lmp.sh", "#!/bin/sh\ncp '" + log_file.string() + "' log.lammps\ncp '" +
                                                   series_file.string() + "' series.txt\nexit " + std::to_string(rc) +
                                                   "\n");
  return "sh '" + script.string() + "'";
}

bool lmp_available() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }

}  // namespace

TEST_CASE("read_lammps_series: a line that is not finite numbers is refused with its file and line", "[dem][lammps]") {
  vibrheo::test::TempDir box("vibrheo-lammps");
  const auto good = box.write("good.txt", "# Time-averaged data\n# TimeStep v_Ftau v_Fn v_H\n10 1.5 25 7.5\n20 1.25 24 7.25\n");
  const auto s = read_lammps_series(good.string(), 0.1, 0.5);
  REQUIRE(s.size() == 2);
  CHECK(s[1].step == 20);
  CHECK(s[1].time == Approx(10.0));
  CHECK(s[1].strain == Approx(1.0));
  CHECK(s[1].F_tau == 1.25);
  const auto nan = box.write("nan.txt", "10 1.5 25 7.5\n20 nan 24 7.25\n");
  CHECK_THROWS_WITH(read_lammps_series(nan.string(), 0.1, 0.5),
                    Catch::Contains("nan.txt:2") && Catch::Contains("not a finite number"));
  const auto cut = box.write("cut.txt", "10 1.5 25 7.5\n20 1.5 25\n");
  CHECK_THROWS_WITH(read_lammps_series(cut.string(), 0.1, 0.5), Catch::Contains("cut.txt:2: 3 columns"));
  CHECK_THROWS_AS(read_lammps_series(box.file("missing.txt"), 0.1, 0.5), LammpsError);
}

TEST_CASE("LAMMPS export: contact laws its pair styles cannot reproduce are refused naming the field", "[dem][lammps]") {
  auto c = small_cell(0.0, 0.0, 0.1);
  c.contact = "jkr";
  CHECK_THROWS_WITH(check_lammps_exportable(c), Catch::Contains("contact.normal") && Catch::Contains("hertz"));
  c.contact = "hertz";
  CHECK_NOTHROW(check_lammps_exportable(c));
  c.damping = "mean_pair";
  CHECK_THROWS_WITH(check_lammps_exportable(c), Catch::Contains("contact.damping"));
  c.contact = "linear";
  c.damping = "per_pair";
  c.mu_g = 0.5;
  CHECK_NOTHROW(check_lammps_exportable(c));
  // A restitution so low that Tsuji's alpha cannot match the engine's damping.
  c.contact = "hertz";
  c.e_n = 0.05;
  CHECK_THROWS_WITH(check_lammps_exportable(c), Catch::Contains("contact.e_n"));
}

TEST_CASE("LAMMPS export: the restitution given to Tsuji's damping reproduces the engine's per-pair damping",
          "[dem][lammps]") {
  // Tsuji's alpha(e) at the returned e is the engine's alpha: 2 zeta (linear), sqrt(5) zeta (Hertz).
  const auto tsuji = [](double e) {
    return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) + 27.467 * std::pow(e, 4) -
           18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
  };
  for (const double e_n : {0.2, 0.5, 0.8, 0.95}) {
    auto c = small_cell(0.0, 0.0, 0.1);
    c.e_n = e_n;
    const double zeta = -std::log(e_n) / std::sqrt(M_PI * M_PI + std::log(e_n) * std::log(e_n));
    CHECK(per_pair_alpha(c) == Approx(2.0 * zeta).epsilon(1e-14));
    c.contact = "hertz";
    CHECK(per_pair_alpha(c) == Approx(std::sqrt(5.0) * zeta).epsilon(1e-14));
    const double e = tsuji_restitution(per_pair_alpha(c));
    CHECK(tsuji(e) == Approx(per_pair_alpha(c)).epsilon(1e-12));
    CHECK(e < e_n);  // Tsuji's fit damps less than the engine's Hertz damping at the same e
  }
  CHECK_THROWS_AS(tsuji_restitution(1.5), std::invalid_argument);
  CHECK_THROWS_AS(tsuji_restitution(0.0), std::invalid_argument);
}

TEST_CASE("run_lammps_shear: a LAMMPS that fails or writes garbage is an error with its message, never a number",
          "[dem][lammps]") {
  vibrheo::test::TempDir box("vibrheo-lammps");
  ShearCell cell(small_cell(0.0, 0.0, 0.1));
  cell.prepare();
  cell.start_shear();
  LammpsEngineOptions o;
  o.work_dir = box.file("run");
  const std::string error_log = "LAMMPS (29 Sep 2021 - Update 2)\nERROR: Unknown pair style gran/hooke (src/force.cpp:271)\n";
  o.command = fake_lammps(box, error_log, "", 1);
  CHECK_THROWS_WITH(run_lammps_shear(cell, o), Catch::Contains("LAMMPS failed (exit status 1)") &&
                                                   Catch::Contains("ERROR: Unknown pair style gran/hooke"));
  // An ERROR in the log fails the run even when the launcher exits 0 (some MPI launchers do).
  o.command = fake_lammps(box, error_log, "", 0);
  CHECK_THROWS_WITH(run_lammps_shear(cell, o), Catch::Contains("ERROR: Unknown pair style"));
  o.command = box.file("no-such-lmp");
  CHECK_THROWS_WITH(run_lammps_shear(cell, o), Catch::Contains("LAMMPS failed (exit status 127)") &&
                                                   Catch::Contains("not found"));
  const std::string finished = "LAMMPS (29 Sep 2021 - Update 2)\nTotal wall time: 0:00:03\n";
  o.command = fake_lammps(box, finished, "100 1 25 7\n200 1 25 7\n", 0);
  CHECK_THROWS_WITH(run_lammps_shear(cell, o), Catch::Contains("LAMMPS wrote 2 samples of the"));
  o.command = fake_lammps(box, finished, "100 1 25 7\n200 inf 25 7\n", 0);
  CHECK_THROWS_WITH(run_lammps_shear(cell, o), Catch::Contains("series.txt:2") && Catch::Contains("not a finite"));
  // A run is collected only from a finished log ("Total wall time", no ERROR).
  CHECK(lammps_run_finished(o.work_dir));
  std::ofstream(fs::path(o.work_dir) / "log.lammps") << "LAMMPS (29 Sep 2021 - Update 2)\nStep Temp\n";
  CHECK_FALSE(lammps_run_finished(o.work_dir));
  std::ofstream(fs::path(o.work_dir) / "log.lammps") << error_log << "Total wall time: 0:00:01\n";
  CHECK_FALSE(lammps_run_finished(o.work_dir));
}

TEST_CASE("a sweep killed while LAMMPS runs leaves no LAMMPS behind", "[dem][lammps]") {
  vibrheo::test::TempDir box("vibrheo-lammps-orphan");
  ShearCell cell(small_cell(0.0, 0.0, 0.1));
  cell.prepare();
  cell.start_shear();
  // A stand-in LAMMPS that says who it is and runs for a minute.
  const std::string pid_file = box.file("lmp.pid");
  const auto script = box.write("slow-lmp.sh", "#!/bin/sh\necho $$ > '" + pid_file + ".tmp'\nmv '" + pid_file +
                                                   ".tmp' '" + pid_file + "'\nexec sleep 60\n");
  LammpsEngineOptions o;
  o.work_dir = box.file("run");
  o.command = "sh '" + script.string() + "'";
  const pid_t runner = ::fork();  // the process that gets killed (this test's process stays)
  REQUIRE(runner >= 0);
  if (runner == 0) {
    try {
      run_lammps_shear(cell, o);
    } catch (...) {
    }
    ::_exit(0);
  }
  int lmp = 0;
  for (int k = 0; k < 200 && lmp == 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream(pid_file) >> lmp;
  }
  REQUIRE(lmp > 0);
  ::kill(runner, SIGKILL);
  int status = 0;
  ::waitpid(runner, &status, 0);
  // Gone, or a zombie waiting for the system to reap it: either way no longer running.
  auto running = [lmp] {
    std::ifstream stat("/proc/" + std::to_string(lmp) + "/stat");
    std::string s;
    if (!std::getline(stat, s)) return false;
    const auto close = s.rfind(')');
    return close != std::string::npos && close + 2 < s.size() && s[close + 2] != 'Z';
  };
  bool still = running();
  for (int k = 0; k < 100 && still; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    still = running();
  }
  CHECK_FALSE(still);
  if (still) ::kill(lmp, SIGKILL);
}

TEST_CASE("LAMMPS shears the prepared cell to the embedded engine's mu, frictionless, frictional and Hertz",
          "[dem][lammps][slow]") {
  if (!lmp_available()) FAIL("lmp not found: the LAMMPS engine's tests need Debian's lammps (scripts/install_packages.sh)");
  struct Case {
    const char* what;
    double mu_g, A_tilde;
    const char* contact;
  };
  for (const Case k : {Case{"frictionless", 0.0, 0.0, "linear"}, Case{"frictionless, vibrated", 0.0, 0.1, "linear"},
                       Case{"frictional (Cundall-Strack, mu_g 0.5)", 0.5, 0.0, "linear"},
                       Case{"Hertz, per-pair damping", 0.0, 0.0, "hertz"}}) {
    SECTION(k.what) {
      vibrheo::test::TempDir box("vibrheo-lammps");
      auto c = small_cell(k.mu_g, k.A_tilde, 3.0);
      c.contact = k.contact;
      ShearCell ours(c);
      ours.prepare();
      ours.start_shear();
      // The peer starts from the same prepared state: a second cell built and prepared the same way.
      ShearCell peer(c);
      peer.prepare();
      peer.start_shear();
      LammpsEngineOptions o;
      o.work_dir = box.file("run");
      const auto shear = run_lammps_shear(peer, o);
      CHECK_THAT(shear.version, Catch::StartsWith("LAMMPS ("));
      peer.adopt_peer_shear(shear.samples, shear.steps, shear.wall_s, shear.version);
      ours.run();
      const auto a = ours.summarise(), b = peer.summarise();
      const double combined = std::hypot(a.mu_stderr, b.mu_stderr);
      INFO(k.what << ": vibrheo mu " << a.mu << " +- " << a.mu_stderr << ", LAMMPS " << b.mu << " +- " << b.mu_stderr);
      CHECK(std::abs(a.mu - b.mu) < 3.0 * combined);
      CHECK(b.H_mean == Approx(a.H_mean).epsilon(0.02));
      CHECK(peer.engine() == shear.version);
      CHECK_THAT(peer.active_physics().front(), Catch::StartsWith("engine: LAMMPS ("));
      CHECK_THROWS_AS(peer.adopt_peer_shear(shear.samples, shear.steps, shear.wall_s, "again"), std::logic_error);
    }
  }
}

// The paper's shear cell, in small honest versions: steady state, physics bands, vibration weakening,
// checkpoint-resume equality, hard cases, the run record.

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "vibrheo/dem/hdf5_file.hpp"
#include "vibrheo/dem/run_record.hpp"
#include "vibrheo/dem/shear_cell.hpp"
#include "test_support.hpp"

using namespace vibrheo::dem;
namespace fs = std::filesystem;

namespace {

ShearCellConfig small_cell() {
  ShearCellConfig c;
  c.n_particles = 200;
  c.L = 5.0;
  c.I = 1e-2;
  c.p_tilde = 1e-3;
  c.e_n = 0.5;
  c.strain = 0.6;
  c.seed = 3;
  return c;
}

// The unvibrated small cell, shared by the tests that compare against it.
const ShearCell& reference_cell() {
  static const std::unique_ptr<ShearCell> cell = [] {
    auto c = std::make_unique<ShearCell>(small_cell());
    c->run();
    return c;
  }();
  return *cell;
}

// The test program's scratch folder, removed when the program ends.
fs::path temp_path(const std::string& name) {
  static const vibrheo::test::TempDir dir("vibrheo-shear");
  return dir.path() / name;
}

}  // namespace

TEST_CASE("a small frictionless cell reaches a steady state with a sensible mu", "[shear_cell]") {
  const auto& cell = reference_cell();
  const auto s = cell.summarise();
  INFO("mu = " << s.mu << " +- " << s.mu_stderr << ", I = " << s.I << ", H = " << s.H_mean);
  CHECK(s.steady_state_reached);
  // Frictionless spheres: mu_s0 ~ 0.1-0.12, a little more at I = 1e-2 (paper; Peyneau and Roux 2008).
  CHECK(s.mu > 0.07);
  CHECK(s.mu < 0.25);
  CHECK(s.mu_stderr > 0.0);
  CHECK(s.mu_stderr < 0.2 * s.mu);
  // The load is carried: the mean wall normal force equals F_p.
  CHECK(s.F_normal_mean == Approx(cell.F_p()).epsilon(0.01));
  // I is measured from <H>; the cell barely dilates, so it stays near the target.
  CHECK(s.I == Approx(1e-2).epsilon(0.05));
  // <H> ~ N V / (phi L^2) with phi ~ 0.6: the grains fill the gap.
  CHECK(s.H_mean > 5.0);
  CHECK(s.H_mean < 12.0);
  // Momentum balance in steady state: the bottom wall feels the same shear force on average.
  double top = 0.0, bottom = 0.0;
  for (const auto& sample : cell.samples())
    if (sample.strain > 0.2) {
      top += sample.F_tau;
      bottom += sample.F_tau_bottom;
    }
  CHECK(bottom == Approx(top).epsilon(0.1));
  CHECK(s.coordination_mean > 3.0);  // a dense flowing packing (isostatic frictionless: 6 at jamming)
}

TEST_CASE("strong vibration (Gamma = 100, A~^2/p~ = 100) lowers mu clearly", "[shear_cell][vibration]") {
  auto c = small_cell();
  c.A_tilde = std::sqrt(100.0 * c.p_tilde);  // A~^2/p~ = 100
  c.Gamma = 100.0;                            // f_tilde = sqrt(Gamma p~ / A~) = 0.56 < 1
  c.e_n = 0.5;
  ShearCell vibrated(c);
  vibrated.run();
  const auto v = vibrated.summarise();
  const auto r = reference_cell().summarise();
  INFO("vibrated mu = " << v.mu << " +- " << v.mu_stderr << ", unvibrated " << r.mu << " +- " << r.mu_stderr);
  const double combined = std::sqrt(v.mu_stderr * v.mu_stderr + r.mu_stderr * r.mu_stderr);
  CHECK(v.mu < r.mu - 3.0 * combined);
  CHECK(v.mu < 0.7 * r.mu);
  CHECK(vibrated.active_physics()[2].find("vibration: on") == 0);
}

TEST_CASE("a resumed run ends bit for bit where an uninterrupted one does", "[shear_cell][checkpoint]") {
  auto c = small_cell();
  c.n_particles = 120;
  c.strain = 0.2;
  ShearCell straight(c);
  straight.run();

  const auto ckpt = temp_path("resume.ckpt");
  {
    // Emulate a run killed after strain 0.1: a checkpoint at 0.08, then the process is gone.
    ShearRunOptions options;
    options.checkpoint_path = ckpt.string();
    options.checkpoint_every_strain = 0.08;
    auto half = c;
    half.strain = 0.1;
    ShearCell partial(half);
    partial.run(options);
    REQUIRE(fs::exists(ckpt));
  }
  auto resumed = ShearCell::resume(ckpt.string(), c);  // same inputs, the full strain
  REQUIRE(resumed->samples().size() < straight.samples().size());
  resumed->run();
  REQUIRE(resumed->samples().size() == straight.samples().size());
  for (std::size_t k = 0; k < straight.samples().size(); ++k) {
    CHECK(resumed->samples()[k].F_tau == straight.samples()[k].F_tau);
    CHECK(resumed->samples()[k].H == straight.samples()[k].H);
  }
  CHECK(resumed->summarise().mu == straight.summarise().mu);
  // The height profiles carry over the checkpoint too.
  CHECK(resumed->profile_blocks().blocks() == straight.profile_blocks().blocks());
  CHECK(resumed->height_profile(resumed->summarise()).T_bulk == straight.height_profile(straight.summarise()).T_bulk);
  // A checkpoint for other inputs is refused, naming the field.
  auto other = c;
  other.e_n = 0.6;
  CHECK_THROWS_WITH(ShearCell::resume(ckpt.string(), other), Catch::Contains("en"));
  // A corrupt checkpoint is refused.
  { std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << "garbage"; }
  CHECK_THROWS_WITH(ShearCell::resume(ckpt.string(), c), Catch::Contains("not a vibrheo shear-cell checkpoint"));
  fs::remove(ckpt);
}

TEST_CASE("hard cases run to the end or stop with a diagnosis, never silently wrong", "[shear_cell][hard]") {
  struct Case {
    const char* name;
    ShearCellConfig config;
  };
  auto base = small_cell();
  base.n_particles = 100;
  base.L = 4.0;
  base.strain = 0.05;
  std::vector<Case> cases;
  auto c = base;
  c.e_n = 0.99;
  cases.push_back({"e_n = 0.99", c});
  c = base;
  c.p_tilde = 1e-5;  // stiff: tiny steps
  cases.push_back({"p_tilde = 1e-5", c});
  c = base;
  c.p_tilde = 1e-2;  // soft: large overlaps
  cases.push_back({"p_tilde = 1e-2", c});
  c = base;
  c.A_tilde = 0.1;
  c.f_tilde = 0.9;  // vibration period near the collision time
  cases.push_back({"f_tilde = 0.9", c});
  c = base;
  c.A_tilde = 0.3;
  c.Gamma = 1000.0;  // violent shaking, grains leaving the wall
  cases.push_back({"Gamma = 1000, A_tilde = 0.3", c});
  for (const auto& k : cases) {
    INFO(k.name);
    try {
      ShearCell cell(k.config);
      cell.run();
      const auto s = cell.summarise();
      CHECK(std::isfinite(s.mu));
      CHECK(std::isfinite(s.mu_stderr));
      CHECK(std::isfinite(s.H_mean));
      for (const auto& sample : cell.samples()) CHECK(std::isfinite(sample.F_tau + sample.H + sample.kinetic_energy));
    } catch (const BlowUp& e) {
      // A diagnosis: where and what.
      CHECK_THAT(e.what(), Catch::Contains("step") && Catch::Contains("t = "));
    } catch (const Fluidised& e) {
      CHECK_THAT(e.what(), Catch::Contains("step") && Catch::Contains("left the packing"));
    }
  }
}

TEST_CASE("the neighbour list holds every contact of a strongly vibrated cell between rebuilds", "[shear_cell][list]") {
  // The list is rebuilt only when the bounding box of the displacements since the build (free particles and the
  // walls, each wall one point) has a diagonal of one skin. A vibrated base moving by more than the skin per
  // period, with the bed partly riding on it, is the case that criterion must get right: after every few steps,
  // every pair in contact (brute force over all pairs, minimum image) must be in the list.
  auto c = small_cell();
  c.A_tilde = 0.4;  // peak-to-peak 0.8 d, over two skins
  c.Gamma = 500.0;  // f_tilde = 1.1: a period of ~2000 steps at t_c/25
  c.steps_per_collision = 25.0;
  c.strain = 0.05;
  ShearCell cell(c);
  cell.prepare();
  cell.start_shear();
  auto& sim = cell.simulation();
  const auto builds_at_start = sim.neighbor_list().builds();
  std::size_t checked = 0, contacts = 0, wall_contacts = 0, missing = 0;
  for (int step = 0; step < 6000; ++step) {
    sim.step();
    if (step % 3 != 0) continue;
    const auto& p = sim.particles();
    const auto& list = sim.neighbor_list();
    const auto& box = sim.box();
    const std::size_t n = p.size();
    std::vector<std::vector<char>> listed(n);
    for (std::size_t i = 0; i < n; ++i) {
      listed[i].assign(n, 0);
      for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k)
        listed[i][NeighborList::index_of(list.neighbors[k])] = 1;
    }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        if (p.body[i] >= 0 && p.body[j] >= 0) continue;
        double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
        dx -= box.Lx * std::nearbyint(dx / box.Lx);
        dy -= box.Ly * std::nearbyint(dy / box.Ly);
        const double dz = p.z[i] - p.z[j], r = p.radius[i] + p.radius[j];
        if (dx * dx + dy * dy + dz * dz >= r * r) continue;
        ++contacts;
        if (p.body[i] >= 0 || p.body[j] >= 0) ++wall_contacts;
        if (!listed[i][j]) ++missing;
      }
    ++checked;
  }
  INFO(checked << " checks, " << contacts << " contacts (" << wall_contacts << " with a wall), "
               << sim.neighbor_list().builds() - builds_at_start << " rebuilds");
  CHECK(missing == 0);
  CHECK(wall_contacts > 1000);                                   // the vibrated walls were touched throughout
  CHECK(sim.neighbor_list().builds() - builds_at_start > 3);     // and the run crossed rebuilds
}

TEST_CASE("a lid thrown off the bed by the vibration is reported as fluidised, not as a blow-up",
          "[shear_cell][hard]") {
  auto c = small_cell();
  c.n_particles = 100;
  c.L = 4.0;
  c.steps_per_collision = 25.0;
  c.A_tilde = 1.0;  // A2/p = 1e3 at p_tilde = 1e-3
  c.Gamma = 100.0;  // one throw at the base's peak speed lifts the lid ~A_tilde Gamma / 2 = 50 d
  ShearCell cell(c);
  bool fluidised = false;
  try {
    cell.run();
  } catch (const Fluidised& e) {
    fluidised = true;
    CHECK_THAT(e.what(), Catch::Contains("left the packing") && Catch::Contains("throws the lid"));
  }
  CHECK(fluidised);
  // The same cell unvibrated gives a dense flow: the guard is about the shaking, not the cell.
  c.A_tilde = 0.0;
  c.Gamma.reset();
  c.strain = 0.2;
  ShearCell still(c);
  still.run();
  CHECK(still.summarise().H_mean < 2.0 * still.H_prepared());
}

TEST_CASE("bad shear-cell inputs are refused by name", "[shear_cell][errors]") {
  auto expect = [](ShearCellConfig c, const std::string& field) {
    try {
      ShearCell cell(c);
      FAIL("accepted bad " << field);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::StartsWith(field + ":") && Catch::Contains("allowed"));
    }
  };
  auto c = small_cell();
  c.e_n = 1.2;
  expect(c, "en");
  c = small_cell();
  c.p_tilde = -1e-3;
  expect(c, "p-tilde");
  c = small_cell();
  c.A_tilde = 0.1;  // no Gamma or f_tilde
  expect(c, "Gamma");
  c = small_cell();
  c.L = 2.0;
  expect(c, "L");
  c = small_cell();
  c.contact = "hook";
  expect(c, "contact");
  c = small_cell();
  c.steps_per_collision = 1.5;  // dt = t_c / 1.5 is above the stability limit of velocity Verlet (~t_c / 1.95)
  expect(c, "steps-per-collision");
  c = small_cell();
  c.preparation_max_time = 0.0;
  expect(c, "preparation-max-time");
}

TEST_CASE("a packing that does not settle in time says which setting to change", "[shear_cell][errors]") {
  // Drag-limited compression: the lid pushes the loose grains against the drag of every grain ahead of it.
  // With a heavy drag and two time units it cannot settle; the message names both settings.
  auto c = small_cell();
  c.preparation_drag = 30.0;
  c.preparation_max_time = 2.0;
  ShearCell cell(c);
  CHECK_THROWS_WITH(cell.prepare(), Catch::Contains("did not settle within preparation-max-time") &&
                                        Catch::Contains("lower preparation-drag"));
}

TEST_CASE("the run record holds inputs, groups, series and summary, in the H5MD layout", "[shear_cell][record]") {
  const auto& cell = reference_cell();
  const auto s = cell.summarise();
  const auto path = temp_path("record.h5");
  write_run_record(path.string(), cell, s);
  const auto back = read_run_record(path.string());
  CHECK(back.summary.mu == s.mu);
  CHECK(back.summary.mu_stderr == s.mu_stderr);
  CHECK(back.config.n_particles == cell.config().n_particles);
  CHECK(back.steps == cell.shear_steps());
  CHECK(back.particle_steps_per_s > 0.0);
  const auto file = h5::File::open_read(path.string());
  const auto root = file.root();
  CHECK(root.open_group("h5md").attribute_ints("version") == std::vector<std::int64_t>{1, 1});
  const auto tau = root.open_group("observables/F_tau");
  CHECK(tau.read_doubles("value").size() == cell.samples().size());
  CHECK(tau.dataset("value").attribute_string("unit") == "p d^2");
  CHECK(root.open_group("parameters").attribute_double("p_tilde") == 1e-3);
  // The results version and the height profiles come back as written.
  CHECK(back.results_version == results_version());
  REQUIRE(back.profile);
  const auto profile = cell.height_profile(s);
  CHECK(back.profile->T == profile.T);
  CHECK(back.profile->T_bulk == profile.T_bulk);
  CHECK(back.profile->T_bulk > 0.0);
  CHECK(root.open_group("profiles/blocks").shape("sums") ==
        std::vector<std::size_t>{cell.profile_blocks().block_first_sample().size(),
                                 cell.profile_blocks().n_bins() * HeightProfileAccumulator::n_fields});
  // The raw blocks come back too, and sum again to the recorded profile from its steady start.
  REQUIRE(back.profile_blocks);
  CHECK(back.profile_blocks->blocks() == cell.profile_blocks().blocks());
  const auto first = back.profile_blocks->first_sample_of_last(back.profile->snapshots);
  REQUIRE(first);
  CHECK(back.profile_blocks->steady(*first, cell.config().L).T == back.profile->T);
  // A truncated record is refused, naming the file.
  const auto broken = temp_path("broken.h5");
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(broken, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  }
  CHECK_THROWS_WITH(read_run_record(broken.string()), Catch::Contains(broken.string()));
  fs::remove(path);
  fs::remove(broken);
}

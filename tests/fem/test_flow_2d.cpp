// The 2D steady solver: Bagnold on the periodic strip and plane shear with a plug converge at the element's
// rate; force balance on the base; a slope flows above yield and not below; the resolution check refuses a
// far too coarse mesh; adaptive refinement; shaking weakens the strip as in 1D; Barker-Gray regularisation
// removes the ill-posed region. MPI is initialised once in main (one rank here; tests/fem/mpi_same_answer.sh
// runs the CLI on two ranks).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "vibrheo/fem/flow_2d.hpp"
#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/input_error.hpp"

#include "test_support.hpp"

using namespace vibrheo;

namespace {

const rheology::VibrationLaw& paper_law() {
  static const rheology::VibrationLaw law(rheology::VibrationLawParameters::paper_figures());
  return law;
}

// 50 grains of 1 mm on a 10 degree incline, free surface: the Bagnold case.
fem::Flow2DScene bagnold_strip(unsigned cells_y, double grading, unsigned degree = 2) {
  fem::Flow2DScene s;
  s.geometry = fem::Flow2DGeometry::strip;
  s.thickness = 0.05;
  s.length = 0.02;
  s.angle = 10.0 * M_PI / 180.0;
  s.cells_x = 1;
  s.cells_y = cells_y;
  s.grading = grading;
  s.degree = degree;
  s.regularisation.lambda = 1e-7;
  s.resolution_check = false;
  return s;
}

// The same numbers as a 1D layer scene (for the references and the 1D solver).
fem::Layer1DScene as_layer(const fem::Flow2DScene& f) {
  fem::Layer1DScene s;
  s.thickness = f.thickness;
  s.angle = f.angle;
  s.sigma_top = f.sigma_top;
  s.gravity = f.gravity;
  s.material = f.material;
  s.shaking = f.shaking;
  s.regularisation = f.regularisation;
  if (f.top_shear > 0.0) {
    s.drive = fem::LayerDrive::top_stress;
    s.top_value = f.top_shear;
  }
  return s;
}

// A 10 cm slope cross-section with a 20 cm crest: the face's angle follows from base_width.
fem::Flow2DScene slope(double base_width, unsigned cells_x = 8, unsigned cells_y = 4) {
  fem::Flow2DScene s;
  s.geometry = fem::Flow2DGeometry::slope;
  s.height = 0.1;
  s.base_width = base_width;
  s.crest_width = 0.2;
  s.cells_x = cells_x;
  s.cells_y = cells_y;
  s.regularisation.lambda = 1e-5;
  s.resolution_check = false;
  return s;
}

double rate(double coarse, double fine) { return std::log2(coarse / fine); }

}  // namespace

int main(int argc, char** argv) {
  const fem::MpiSession mpi;
  return Catch::Session().run(argc, argv);
}

TEST_CASE("2D strip: the Bagnold profile converges at rate 3 (Q2, graded) and 2 (uniform), base friction = tan theta",
          "[fem][flow2d]") {
  for (const double grading : {2.0, 1.0}) {
    std::vector<double> errors;
    for (const unsigned n : {4u, 8u, 16u}) {
      const auto scene = bagnold_strip(n, grading);
      const auto layer = as_layer(scene);
      fem::Flow2D flow(scene, paper_law());
      flow.set_reference([&](double y) { return fem::bagnold_velocity(layer, paper_law(), y); });
      const auto result = flow.run();
      INFO("grading " << grading << ", cells " << n << ": " << result.diagnosis);
      REQUIRE(result.converged);
      CHECK(result.newton_iterations < 40);
      CHECK(result.effective_friction == Approx(std::tan(scene.angle)).epsilon(2e-3));
      errors.push_back(result.cycles.back().l2_error);
    }
    const double expected = grading > 1.0 ? 3.0 : 2.0;
    for (std::size_t k = 1; k < errors.size(); ++k) {
      INFO("grading " << grading << ": errors " << errors[k - 1] << " -> " << errors[k]);
      CHECK(rate(errors[k - 1], errors[k]) == Approx(expected).margin(0.2));
    }
    CHECK(errors.back() < 1e-4);
  }
}

TEST_CASE("2D strip: plane shear under a wall leaves a plug below the flowing layer, converging at rate 3",
          "[fem][flow2d]") {
  std::vector<double> errors;
  for (const unsigned n : {8u, 16u, 32u}) {
    auto scene = bagnold_strip(n, 1.0);
    scene.angle = 0.0;
    scene.sigma_top = 1000.0;
    scene.top_shear = 168.0;  // tau / mu_s = 1400 Pa: flow in the top ~19 mm, a plug below
    const auto layer = as_layer(scene);
    fem::Flow2D flow(scene, paper_law());
    flow.set_reference([&](double y) { return fem::plane_shear_velocity(layer, paper_law(), y); });
    const auto result = flow.run();
    INFO("cells " << n << ": " << result.diagnosis);
    REQUIRE(result.converged);
    CHECK(result.newton_iterations < 100);
    // tau / p at the base: 168 / (1000 + phi rho_s g h).
    // (the base stress is evaluated pointwise, not as the consistent reaction: it converges with the mesh)
    CHECK(result.effective_friction == Approx(168.0 / layer.pressure(0.0)).epsilon(3e-3));
    CHECK(fem::plane_shear_velocity(layer, paper_law(), 0.02) == 0.0);  // the reference has its plug
    errors.push_back(result.cycles.back().l2_error);
  }
  for (std::size_t k = 1; k < errors.size(); ++k) CHECK(rate(errors[k - 1], errors[k]) == Approx(3.0).margin(0.3));
}

TEST_CASE("2D slope: flows when its face is steeper than the yield angle, not (no creep of order one) below",
          "[fem][flow2d]") {
  auto s = slope(0.6);  // face 14 degrees: above atan(mu_s0 = 0.12) = 6.8 degrees
  fem::Flow2D steep(s, paper_law());
  const auto flowing = steep.run();
  REQUIRE(flowing.converged);
  s.base_width = 1.4;  // face 4.8 degrees: below yield
  fem::Flow2D gentle(s, paper_law());
  const auto resting = gentle.run();
  REQUIRE(resting.converged);
  CHECK(flowing.max_speed > 0.1);
  CHECK(resting.max_speed < 1e-5 * flowing.max_speed / 1e-2);  // creep of order lambda x size, not a flow
  CHECK(resting.effective_friction < std::tan(6.8 * M_PI / 180.0));
}

TEST_CASE("2D resolution check: a far too coarse mesh is refused with a diagnosis, a fine one reports its error",
          "[fem][flow2d]") {
  auto scene = bagnold_strip(1, 1.0);
  scene.angle = 0.0;
  scene.sigma_top = 1000.0;
  scene.top_shear = 168.0;
  scene.resolution_check = true;
  fem::Flow2D coarse(scene, paper_law());
  const auto bad = coarse.run();
  CHECK_FALSE(bad.converged);
  CHECK(bad.diagnosis.find("mesh far too coarse") != std::string::npos);
  CHECK(bad.resolution_estimate > 0.1);
  scene.cells_y = 16;
  fem::Flow2D fine(scene, paper_law());
  const auto good = fine.run();
  REQUIRE(good.converged);
  CHECK(good.resolution_estimate < 1e-3);
  CHECK(good.cycles.back().check);
  CHECK(good.cycles.back().dofs > good.cycles.front().dofs);
}

TEST_CASE("2D adaptive refinement: the Kelly-refined strip lowers the error with fewer cells than uniform refinement",
          "[fem][flow2d]") {
  auto scene = bagnold_strip(4, 1.0);
  scene.refinement_cycles = 3;
  const auto layer = as_layer(scene);
  fem::Flow2D flow(scene, paper_law());
  flow.set_reference([&](double y) { return fem::bagnold_velocity(layer, paper_law(), y); });
  const auto result = flow.run();
  REQUIRE(result.converged);
  REQUIRE(result.cycles.size() == 4);
  const auto& first = result.cycles.front();
  const auto& last = result.cycles.back();
  CHECK(last.l2_error < first.l2_error / 4.0);
  CHECK(last.cells < 4 * 4 * 4 * 4 * first.cells / 4);  // uniform refinement x3 would have 64x the cells
  CHECK(last.newton_iterations < first.newton_iterations);  // each cycle starts from the last solution
}

TEST_CASE("2D strip shaken: weakened flow on a sub-yield incline, the same as the 1D layer", "[fem][flow2d]") {
  auto scene = bagnold_strip(16, 2.0);
  scene.angle = 6.0 * M_PI / 180.0;  // tan 6 = 0.105 < mu_s0 = 0.12: no flow unshaken
  scene.shaking.A = 1e-4;
  scene.shaking.f = 300.0;
  fem::Flow2D flow(scene, paper_law());
  const auto result = flow.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  auto layer_scene = as_layer(scene);
  layer_scene.degree = 2;
  layer_scene.cells = 16;
  layer_scene.grading = 2.0;
  fem::Layer1D layer(layer_scene, paper_law());
  const auto one_d = layer.run();
  REQUIRE(one_d.converged);
  const double u_top_1d = one_d.history.back().slip_rate;
  CHECK(u_top_1d > 1e-3);  // it flows while shaken
  CHECK(result.surface_velocity == Approx(u_top_1d).epsilon(1e-3));
  bool weakening_active = false;
  for (const auto& line : result.active) weakening_active = weakening_active || line.find("shaking: on") == 0;
  CHECK(weakening_active);
}

TEST_CASE("2D well-posedness: the slope's slow margins are ill posed, and Barker-Gray regularisation removes them",
          "[fem][flow2d]") {
  auto s = slope(0.6);
  fem::Flow2D plain(s, paper_law());
  const auto a = plain.run();
  REQUIRE(a.converged);
  CHECK(a.ill_posed_flowing_fraction > 0.0);
  bool warned = false;
  for (const auto& line : a.active) warned = warned || line.find("ill-posed") != std::string::npos;
  CHECK(warned);
  s.regularisation.kind = fem::RegularisationKind::barker_gray;
  fem::Flow2D regularised(s, paper_law());
  const auto b = regularised.run();
  REQUIRE(b.converged);
  CHECK(b.ill_posed_flowing_fraction == 0.0);
  CHECK(b.max_speed == Approx(a.max_speed).epsilon(0.05));  // the fast flow is the same law
}

TEST_CASE("2D slope near yield with a JFP law: a Newton stall falls back to Picard and converges", "[fem][flow2d]") {
  // The shipped slope-2d geometry unshaken (face 5.7 degrees, tan = 0.1 < mu_s0 = 0.108 but yielding near the
  // face) with a calibrated law's static and rate parts (near_yield_jfp_parameters) and the Barker-Gray
  // branch: on 32 x 8 cells the first Newton step at lambda = 7.7 1/s finds no descent; Picard iterations
  // bring the solve where Newton converges.
  const rheology::VibrationLaw jfp(vibrheo::test::near_yield_jfp_parameters());
  auto s = slope(1.2, 32, 8);
  s.regularisation.kind = fem::RegularisationKind::barker_gray;
  s.refinement_cycles = 0;
  fem::Flow2D flow(s, jfp);
  const auto r = flow.run();
  INFO(r.diagnosis);
  REQUIRE(r.converged);
  CHECK(r.picard_iterations > 10);  // the fallback ran
  CHECK(r.max_speed > 0.0);
  CHECK(r.max_speed < 1e-3);  // at rest but for the face's slow yield (unrefined here, 3e-6 m/s; 3e-4 refined)
  CHECK(r.effective_friction < 0.108);
}

TEST_CASE("2D scene validation names the key", "[fem][flow2d]") {
  auto s = bagnold_strip(4, 1.0);
  s.degree = 1;
  CHECK_THROWS_WITH(fem::Flow2D(s, paper_law()), Catch::Contains("numerics.degree"));
  s = bagnold_strip(4, 1.0);
  s.geometry = fem::Flow2DGeometry::slope;
  s.crest_width = 0.5;
  s.base_width = 0.4;
  CHECK_THROWS_WITH(fem::Flow2D(s, paper_law()), Catch::Contains("geometry.crest_width"));
  s = bagnold_strip(4, 1.0);
  s.geometry = fem::Flow2DGeometry::mesh_file;
  s.mesh_file = "/nonexistent.msh";
  CHECK_THROWS_WITH(fem::Flow2D(s, paper_law()), Catch::Contains("geometry.file"));
}

TEST_CASE("2D Gmsh mesh: the slope read from a .msh file gives the generated slope's answer", "[fem][flow2d]") {
  auto s = slope(1.2, 2, 1);
  s.shaking.A = 1e-4;  // shaken, so that it flows
  s.shaking.f = 300.0;
  fem::Flow2D generated(s, paper_law());
  const auto a = generated.run();
  REQUIRE(a.converged);
  s.geometry = fem::Flow2DGeometry::mesh_file;
  s.mesh_file = std::string(VIBRHEO_SOURCE_DIR) + "/examples/fem/meshes/slope-trapezoid.msh";  // the same 2 cells
  fem::Flow2D read(s, paper_law());
  const auto b = read.run();
  REQUIRE(b.converged);
  CHECK(b.n_cells == a.n_cells);
  CHECK(b.max_speed == Approx(a.max_speed).epsilon(1e-8));
  CHECK(b.surface_velocity == Approx(a.surface_velocity).epsilon(1e-8));
  CHECK(a.max_speed > 1e-3);
}

namespace {

// The 1D temperature tests' cell as a strip: 20 grains under sigma_top = 1e5 Pa and a shear stress 0.15 of it, no
// gravity, the base shaken at A_tilde 0.1, f = 2e4 Hz.
fem::Flow2DScene heated_strip(unsigned cells_y) {
  fem::Flow2DScene s;
  s.geometry = fem::Flow2DGeometry::strip;
  s.thickness = 0.02;
  s.length = 0.005;
  s.gravity = 0.0;
  s.sigma_top = 1e5;
  s.top_shear = 0.15 * s.sigma_top;
  s.shaking.A = 1e-4;
  s.shaking.f = 2e4;
  s.cells_x = 1;
  s.cells_y = cells_y;
  s.regularisation.lambda = 1e-6;
  s.resolution_check = false;
  return s;
}

}  // namespace

TEST_CASE("2D strip with the temperature law, heated by its base alone: u and Theta converge at rate 3 (Q2) to the "
          "exact solution",
          "[fem][flow2d][temperature]") {
  auto P = test::reference_like_temperature_parameters();
  P.shear_temperature = 0.0;
  const rheology::TemperatureLaw law(P);
  const auto probe = heated_strip(4);
  const auto& m = probe.material;
  const auto exact = test::base_heated_shear(law, probe.thickness, probe.sigma_top, probe.top_shear, probe.shaking.A,
                                             probe.shaking.f, m.d, m.rho_s, m.E, m.e_n);
  std::vector<double> eu, eT;
  for (const unsigned n : {4u, 8u, 16u, 32u}) {
    fem::Flow2D flow(heated_strip(n), law);
    flow.set_reference(exact.u);
    const auto result = flow.run();
    INFO("cells " << n << ": " << result.diagnosis);
    REQUIRE(result.converged);
    CHECK(result.newton_iterations < 80);
    eu.push_back(result.cycles.back().l2_error);
    eT.push_back(flow.relative_temperature_l2_error(exact.Theta));
  }
  for (std::size_t k = 2; k < eu.size(); ++k) {
    INFO("u errors " << eu[k - 1] << " -> " << eu[k] << ", Theta errors " << eT[k - 1] << " -> " << eT[k]);
    CHECK(rate(eu[k - 1], eu[k]) > 2.65);
    CHECK(rate(eT[k - 1], eT[k]) > 2.65);
  }
  CHECK(eu.back() < 1e-4);
  CHECK(eT.back() < 3e-4);  // 32 cells of 0.35 ell: the base's boundary layer is the error
}

TEST_CASE("2D strip, temperature law with the shear's heating: the same flow and temperature as the 1D layer",
          "[fem][flow2d][temperature]") {
  // The base value's shear part comes from the face's own shear rate in 2D and from the wall reaction in 1D: both
  // converge to the same continuum solution.
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  const auto scene = heated_strip(32);
  auto layer_scene = as_layer(scene);
  layer_scene.degree = 2;
  layer_scene.cells = 128;
  layer_scene.resolution_check = false;
  fem::Layer1D layer(layer_scene, law);
  REQUIRE(layer.run().converged);
  fem::Flow2D flow(scene, law);
  flow.set_reference([&](double y) { return layer.velocity(y); });
  const auto result = flow.run();
  INFO(result.diagnosis);
  REQUIRE(result.converged);
  CHECK(result.cycles.back().l2_error < 1e-3);
  CHECK(flow.relative_temperature_l2_error([&](double y) { return layer.temperature(y); }) < 1e-3);
  // And weakened: the strip's surface runs faster than the unshaken one's.
  auto cold = scene;
  cold.shaking = fem::GroundMotion{};
  fem::Flow2D unshaken(cold, law);
  const auto r0 = unshaken.run();
  REQUIRE(r0.converged);
  CHECK(result.surface_velocity > 1.5 * r0.surface_velocity);
}

TEST_CASE("2D slope with the temperature law: shaking heats and weakens a face the cold law holds", "[fem][flow2d][temperature]") {
  const rheology::TemperatureLaw law(test::reference_like_temperature_parameters());
  auto s = slope(1.2, 4, 2);  // face 5.2 degrees: below atan(mu_s0 0.112) = 6.4 degrees
  s.regularisation.lambda = 1e-5;
  fem::Flow2D cold(s, law);
  const auto a = cold.run();
  INFO(a.diagnosis);
  REQUIRE(a.converged);
  s.shaking.A = 2e-4;
  s.shaking.f = 300.0;
  fem::Flow2D shaken(s, law);
  const auto b = shaken.run();
  INFO(b.diagnosis);
  REQUIRE(b.converged);
  CHECK(a.max_speed < 1e-3);
  CHECK(b.max_speed > 100.0 * a.max_speed);
}

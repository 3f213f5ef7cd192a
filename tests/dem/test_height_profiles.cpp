// Height profiles: the accumulator's averages on hand-made snapshots (time-averaged against instantaneous bin
// means, the steady start, the solid fraction), and in a shear cell: a vibrated wall heats the grains next to it.

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <optional>

#include "vibrheo/dem/height_profiles.hpp"
#include "vibrheo/dem/shear_cell.hpp"

using namespace vibrheo::dem;

namespace {

// Two free grains of radius 0.5 at heights z0 and z1, moving in x at u0 and u1.
ParticleSystem two_grains(double z0, double z1, double u0, double u1) {
  ParticleSystem p;
  p.add(0.5, 0.5, z0, 0.5, 1.0, -1);
  p.add(1.5, 0.5, z1, 0.5, 1.0, -1);
  p.vx = {u0, u1};
  return p;
}

}  // namespace

TEST_CASE("height profiles separate the local mean from the fluctuations, in time and per snapshot",
          "[profiles]") {
  HeightProfileAccumulator acc(3, 1.0, 2);
  // Samples 0-1 (one block): before the steady start, far off everything else.
  acc.add_snapshot(0, two_grains(0.5, 0.6, 100.0, -100.0), 0.0);
  acc.add_snapshot(1, two_grains(0.5, 0.6, 100.0, -100.0), 0.0);
  // Samples 2-3: bin 0 moves as a whole at 1, then at 3 (coherent); bin 1 holds a grain at 0 and one at 2.
  acc.add_snapshot(2, two_grains(0.5, 0.6, 1.0, 1.0), 0.0);
  acc.add_snapshot(3, two_grains(0.5, 0.6, 3.0, 3.0), 0.0);
  acc.add_snapshot(4, two_grains(1.2, 1.7, 0.0, 2.0), 0.0);
  acc.add_snapshot(5, two_grains(1.2, 1.7, 0.0, 2.0), 0.0);
  const double L = 2.0;
  const auto steady = acc.steady(2, L);
  REQUIRE(steady.z.size() == 2);  // the third bin was never visited
  CHECK(steady.snapshots == 4);
  CHECK(steady.z[0] == 0.5);
  // Bin 0: <vx> = 2; T = (<|v|^2> - <v>^2)/3 = (5 - 4)/3; about each snapshot's own mean: 0.
  CHECK(steady.vx[0] == Approx(2.0));
  CHECK(steady.T[0] == Approx(1.0 / 3.0));
  CHECK(steady.T_inst[0] == Approx(0.0).margin(1e-15));
  // Bin 1: <vx> = 1, fluctuations of 1 in both senses.
  CHECK(steady.vx[1] == Approx(1.0));
  CHECK(steady.T[1] == Approx(1.0 / 3.0));
  CHECK(steady.T_inst[1] == Approx(1.0 / 3.0));
  // Solid fraction: 2 grains of volume pi/6 in the bin's L^2 x 1 in half the snapshots.
  CHECK(steady.phi[0] == Approx(0.5 * 2.0 * std::numbers::pi / 6.0 / (L * L)));
  CHECK(steady.grains[0] == Approx(1.0));
  // Grain-weighted bulk means: equal grain counts, so the plain means.
  CHECK(steady.T_bulk == Approx(1.0 / 3.0));
  CHECK(steady.T_inst_bulk == Approx(1.0 / 6.0));
  // The pre-steady block counts when asked for.
  CHECK(acc.steady(0, L).T_bulk > 100.0);
  CHECK(acc.steady(6, L).z.empty());

  // The steady window in halves: block 2-3 (the coherent bin 0) and block 4-5 (bin 1 only).
  const auto halves = acc.steady_parts(2, L, 2);
  REQUIRE(halves.size() == 2);
  CHECK(halves[0].snapshots == 2);
  CHECK(halves[0].vx[0] == Approx(2.0));
  CHECK(halves[1].z.size() == 2);
  CHECK(halves[1].vx[1] == Approx(1.0));
  CHECK(acc.steady_parts(2, L, 5).size() == 2);  // no more parts than blocks
  // The steady start found back from a recorded snapshot count (4: the last two blocks), and a count no run
  // of last blocks holds.
  CHECK(acc.first_sample_of_last(4) == std::optional<std::size_t>(2));
  CHECK(acc.first_sample_of_last(6) == std::optional<std::size_t>(0));
  CHECK_FALSE(acc.first_sample_of_last(3).has_value());
  // A record's raw blocks rebuild the same accumulator; inconsistent ones are refused.
  const auto copy = HeightProfileAccumulator::from_blocks(acc.n_bins(), acc.bin_width(), acc.samples_per_block(),
                                                           acc.blocks(), acc.block_first_sample(),
                                                           acc.block_snapshots());
  CHECK(copy.steady(2, L).T_inst_bulk == steady.T_inst_bulk);
  auto short_sums = acc.blocks();
  short_sums.pop_back();
  CHECK_THROWS_AS(HeightProfileAccumulator::from_blocks(acc.n_bins(), 1.0, 2, short_sums, acc.block_first_sample(),
                                                        acc.block_snapshots()),
                  std::runtime_error);
  CHECK_THROWS_AS(HeightProfileAccumulator::from_blocks(acc.n_bins(), 1.0, 2, acc.blocks(), {4, 2, 0},
                                                        acc.block_snapshots()),
                  std::runtime_error);
}

TEST_CASE("a vibrated wall heats the grains next to it: T falls with the distance from it", "[profiles][vibration]") {
  ShearCellConfig c;
  c.n_particles = 300;
  c.L = 5.0;
  c.I = 1e-2;
  c.p_tilde = 1e-3;
  c.e_n = 0.5;
  c.strain = 0.6;
  c.seed = 5;
  ShearCell plain(c);
  plain.run();
  c.A_tilde = 0.1;
  c.Gamma = 10.0;
  ShearCell shaken(c);
  shaken.run();
  const auto p = plain.height_profile(plain.summarise());
  const auto s = shaken.height_profile(shaken.summarise());
  REQUIRE(s.z.size() >= 10);
  // The first grain layer (centres within 1.5 d of the wall) against two d at mid-gap, grain-weighted: the
  // bins are narrower than a grain, and a bin holding a grain or two measures no fluctuation about its mean.
  auto layer = [](const HeightProfile& q, const std::vector<double>& field, double lo, double hi) {
    double sum = 0.0, grains = 0.0;
    for (std::size_t k = 0; k < q.z.size(); ++k)
      if (q.z[k] >= lo && q.z[k] < hi) sum += q.grains[k] * field[k], grains += q.grains[k];
    return sum / grains;
  };
  const double mid = 0.5 * s.z.back();
  const double T_wall = layer(s, s.T, 0.0, 1.5), T_mid = layer(s, s.T, mid - 1.0, mid + 1.0);
  const double Ti_wall = layer(s, s.T_inst, 0.0, 1.5), Ti_mid = layer(s, s.T_inst, mid - 1.0, mid + 1.0);
  INFO("T_bulk plain " << p.T_bulk << ", shaken " << s.T_bulk << "; shaken T at the wall " << T_wall << ", mid-gap "
                       << T_mid << "; T_inst " << Ti_wall << ", " << Ti_mid);
  CHECK(s.T_bulk > 2.0 * p.T_bulk);
  CHECK(T_wall > 5.0 * T_mid);
  CHECK(Ti_wall > 5.0 * Ti_mid);
  // Without vibration no wall is special: the first layer within a factor 3 of mid-gap.
  const double p_mid = 0.5 * p.z.back();
  CHECK(layer(p, p.T, 0.0, 1.5) < 3.0 * layer(p, p.T, p_mid - 1.0, p_mid + 1.0));
  // The shear profile: <vx> grows from the fixed bottom wall to the moving top wall.
  CHECK(p.vx.back() > p.vx.front() + 0.5 * plain.velocity());
}

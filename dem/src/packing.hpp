#pragma once
// The pieces a DEM scene builds its bodies from (internal to the dem module): the grains' diameters, a rough
// wall of glued grains, a loose random packing. The shear cell uses them (docs/dem.md, "Preparation"); a scene
// that draws from the same generator in the same order builds the same bodies.

#include <cstddef>
#include <random>
#include <vector>

#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem::packing {

/// The mass of a grain of diameter d (rho = 1).
double sphere_mass(double d);

/// A truncated normal diameter: mean 1, standard deviation `sd`, within 1 +- cut sd (rejection sampling).
double draw_diameter(std::mt19937_64& rng, double sd, double cut);

/// One grain of a rigid wall: its offset from the wall's origin and its diameter.
struct WallParticle {
  double ox, oy, oz, d;
};

/// A rough wall of side L: two square-lattice layers of m x m grains (m = max(3, round(L / spacing))), the
/// inner one at z = 0, the outer one offset by half a cell in x and y and set half a cell outward (`outward`
/// -1: below, a base; +1: above, a lid), diameters from the flow's distribution (drawn in layer, row, column
/// order). The inner layer is the first m x m entries.
std::vector<WallParticle> rough_wall(std::mt19937_64& rng, double L, double spacing, double sd, double cut,
                                     double outward);

/// The inner layer's surface facing the grains: the mean over its m x m grains of the centre plus (a base,
/// `outward` -1) or minus (a lid, +1) the radius.
double inner_surface(const std::vector<WallParticle>& wall, double outward);

/// Random sequential addition: each grain of `diameters`, in that order, at a uniformly drawn point of
/// [0, L)^2 x [z_lo, z_lo + height] where it overlaps no grain placed before it (up to 1e5 tries each;
/// std::runtime_error when one cannot be placed). `d_max` is the largest diameter (the search grid's cell).
void place_loose(std::mt19937_64& rng, const PeriodicBox& box, const std::vector<double>& diameters, double z_lo,
                 double height, double d_max, ParticleSystem& p);

}  // namespace vibrheo::dem::packing

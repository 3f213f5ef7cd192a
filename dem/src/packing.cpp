#include "packing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vibrheo::dem::packing {

double sphere_mass(double d) { return std::numbers::pi / 6.0 * d * d * d; }

double draw_diameter(std::mt19937_64& rng, double sd, double cut) {
  std::normal_distribution<double> normal(1.0, sd);
  for (;;) {
    const double d = normal(rng);
    if (std::abs(d - 1.0) <= cut * sd) return d;
  }
}

std::vector<WallParticle> rough_wall(std::mt19937_64& rng, double L, double spacing, double sd, double cut,
                                     double outward) {
  const int m = std::max(3, static_cast<int>(std::lround(L / spacing)));
  const double s = L / m;
  std::vector<WallParticle> w;
  for (int layer = 0; layer < 2; ++layer)
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const double shift = layer == 0 ? 0.0 : 0.5 * s;
        w.push_back({(a + 0.5) * s + shift, (b + 0.5) * s + shift, outward * layer * 0.5 * s,
                     draw_diameter(rng, sd, cut)});
      }
  return w;
}

double inner_surface(const std::vector<WallParticle>& wall, double outward) {
  // The inner layer is the first half of the wall (two layers of m x m).
  const std::size_t n = wall.size() / 2;
  double surface = 0.0;
  for (std::size_t k = 0; k < n; ++k) surface -= outward * 0.5 * wall[k].d;
  return surface / static_cast<double>(n);
}

void place_loose(std::mt19937_64& rng, const PeriodicBox& box, const std::vector<double>& diameters, double z_lo,
                 double height, double d_max, ParticleSystem& p) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Grid of cells >= d_max for the overlap test.
  const int gx = std::max(1, static_cast<int>(box.Lx / d_max)), gy = std::max(1, static_cast<int>(box.Ly / d_max));
  const int gz = std::max(1, static_cast<int>(height / d_max)) + 1;
  const double hx = box.Lx / gx, hy = box.Ly / gy, hz = height / (gz - 1 > 0 ? gz - 1 : 1);
  std::vector<std::vector<std::size_t>> grid(static_cast<std::size_t>(gx) * gy * (gz + 1));
  auto cell_of = [&](double x, double y, double z) {
    const int ix = std::min(gx - 1, static_cast<int>(x / hx)), iy = std::min(gy - 1, static_cast<int>(y / hy));
    const int iz = std::clamp(static_cast<int>((z - z_lo) / hz), 0, gz);
    return std::array<int, 3>{ix, iy, iz};
  };
  for (const double d : diameters) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double x = box.Lx * uniform(rng), y = box.Ly * uniform(rng), z = z_lo + height * uniform(rng);
      const auto cc = cell_of(x, y, z);
      bool free = true;
      for (int dz = -1; dz <= 1 && free; ++dz) {
        const int iz = cc[2] + dz;
        if (iz < 0 || iz > gz) continue;
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int ix = (cc[0] + dx + gx) % gx, iy = (cc[1] + dy + gy) % gy;
            for (const std::size_t j : grid[(static_cast<std::size_t>(iz) * gy + iy) * gx + ix]) {
              const double ddx = box.wrap_dx(x - p.x[j]), ddy = box.wrap_dy(y - p.y[j]), ddz = z - p.z[j];
              const double reach = 0.5 * d + p.radius[j];
              if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) {
                free = false;
                break;
              }
            }
          }
      }
      if (!free) continue;
      const std::size_t i = p.add(x, y, z, 0.5 * d, sphere_mass(d), -1);
      grid[(static_cast<std::size_t>(cc[2]) * gy + cc[1]) * gx + cc[0]].push_back(i);
      placed = true;
    }
    if (!placed) throw std::runtime_error("could not place the grains loosely; lower initial-solid-fraction");
  }
}

}  // namespace vibrheo::dem::packing

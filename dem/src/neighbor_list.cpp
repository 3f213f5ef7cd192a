#include "vibrheo/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "binary_io.hpp"

namespace vibrheo::dem {

NeighborList::NeighborList(double skin, int history_width) : skin_(skin), history_width_(history_width) {
  if (!(skin > 0.0)) throw std::invalid_argument("neighbour skin must be > 0");
}

void NeighborList::save(std::ostream& out) const {
  binary::put(out, skin_);
  binary::put(out, history_width_);
  binary::put(out, builds_);
  binary::put(out, offsets);
  binary::put(out, neighbors);
  binary::put(out, history);
  binary::put(out, x0_);
  binary::put(out, y0_);
  binary::put(out, z0_);
}

void NeighborList::load(std::istream& in) {
  binary::get(in, skin_);
  binary::get(in, history_width_);
  binary::get(in, builds_);
  binary::get(in, offsets);
  binary::get(in, neighbors);
  binary::get(in, history);
  binary::get(in, x0_);
  binary::get(in, y0_);
  binary::get(in, z0_);
}

bool NeighborList::needs_rebuild(const ParticleSystem& p) const {
  if (x0_.size() != p.size()) return true;
  const double limit = 0.25 * skin_ * skin_;  // (skin/2)^2
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = p.x[i] - x0_[i], dy = p.y[i] - y0_[i], dz = p.z[i] - z0_[i];
    if (dx * dx + dy * dy + dz * dz > limit) return true;
  }
  return false;
}

void NeighborList::build(const ParticleSystem& p, const PeriodicBox& box) {
  const std::size_t n = p.size();
  double r_max = 0.0, z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.radius[i]);
    z_min = std::min(z_min, p.z[i]);
    z_max = std::max(z_max, p.z[i]);
  }
  const double cut = 2.0 * r_max + skin_;
  // Cell grid: cells at least `cut` wide, so that every neighbour lies in the 27 cells around.
  const int nx = std::max(1, static_cast<int>(box.Lx / cut));
  const int ny = std::max(1, static_cast<int>(box.Ly / cut));
  const int nz = std::max(1, static_cast<int>((z_max - z_min) / cut));
  const double hz = nz > 1 ? (z_max - z_min) / nz : 1.0;
  const std::size_t n_cells = static_cast<std::size_t>(nx) * ny * nz;
  std::vector<std::uint32_t> cell_of(n);
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>(box.fold_x(p.x[i]) / box.Lx * nx));
    const int cy = std::min(ny - 1, static_cast<int>(box.fold_y(p.y[i]) / box.Ly * ny));
    const int cz = nz > 1 ? std::clamp(static_cast<int>((p.z[i] - z_min) / hz), 0, nz - 1) : 0;
    cell_of[i] = static_cast<std::uint32_t>((cz * ny + cy) * nx + cx);
    ++cell_start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Keep the old list for the history transfer.
  std::vector<std::uint32_t> old_offsets, old_neighbors;
  std::vector<double> old_history;
  const bool transfer = history_width_ > 0 && offsets.size() == n + 1;
  if (transfer) {
    old_offsets.swap(offsets);
    old_neighbors.swap(neighbors);
    old_history.swap(history);
  }

  offsets.assign(n + 1, 0);
  neighbors.clear();
  history.clear();
  std::vector<std::uint32_t> row;
  std::vector<std::uint32_t> nearby_cells;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = cell_of[i];
    const int cx = static_cast<int>(c % nx), cy = static_cast<int>((c / nx) % ny), cz = static_cast<int>(c / (nx * ny));
    nearby_cells.clear();
    for (int dz = -1; dz <= 1; ++dz) {
      const int zz = cz + dz;
      if (zz < 0 || zz >= nz) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = (cx + dx + nx) % nx, yy = (cy + dy + ny) % ny;
          nearby_cells.push_back(static_cast<std::uint32_t>((zz * ny + yy) * nx + xx));
        }
    }
    // Small grids map several offsets to one cell: visit each cell once.
    std::sort(nearby_cells.begin(), nearby_cells.end());
    nearby_cells.erase(std::unique(nearby_cells.begin(), nearby_cells.end()), nearby_cells.end());
    row.clear();
    for (const std::uint32_t cell : nearby_cells)
      for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const std::uint32_t j = cell_particles_[k];
        if (j <= i) continue;
        if (p.body[i] >= 0 && p.body[j] >= 0) continue;  // rigid-rigid: no contact force
        const double dx = box.wrap_dx(p.x[i] - p.x[j]);
        const double dy = box.wrap_dy(p.y[i] - p.y[j]);
        const double dz = p.z[i] - p.z[j];
        const double reach = p.radius[i] + p.radius[j] + skin_;
        if (dx * dx + dy * dy + dz * dz < reach * reach) row.push_back(j);
      }
    // Sorted rows make the force summation order a function of the build positions only.
    std::sort(row.begin(), row.end());
    for (const std::uint32_t j : row) {
      neighbors.push_back(j);
      if (history_width_ > 0) {
        // Carry over the pair's history if it was in the old list.
        bool found = false;
        if (transfer)
          for (std::uint32_t k = old_offsets[i]; k < old_offsets[i + 1]; ++k)
            if (old_neighbors[k] == j) {
              for (int h = 0; h < history_width_; ++h) history.push_back(old_history[k * history_width_ + h]);
              found = true;
              break;
            }
        if (!found)
          for (int h = 0; h < history_width_; ++h) history.push_back(0.0);
      }
    }
    offsets[i + 1] = static_cast<std::uint32_t>(neighbors.size());
  }
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
}

}  // namespace vibrheo::dem

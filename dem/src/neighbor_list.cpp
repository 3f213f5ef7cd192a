#include "vibrheo/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "binary_io.hpp"

namespace vibrheo::dem {

NeighborList::NeighborList(double skin, int history_width) : skin_(skin), history_width_(history_width) {
  if (!(skin > 0.0)) throw std::invalid_argument("neighbour skin must be > 0");
}

void NeighborList::set_images(const PeriodicBox& box) {
  for (int sx = -1; sx <= 1; ++sx)
    for (int sy = -1; sy <= 1; ++sy) {
      image_dx_[image_code(sx, sy)] = sx * box.Lx;
      image_dy_[image_code(sx, sy)] = sy * box.Ly;
    }
}

void NeighborList::set_skin(double skin) {
  if (!(skin > 0.0)) throw std::invalid_argument("neighbour skin must be > 0");
  skin_ = skin;
  x0_.clear();
}

void NeighborList::save(std::ostream& out) const {
  binary::put(out, skin_);
  binary::put(out, history_width_);
  binary::put(out, builds_);
  binary::put(out, offsets);
  binary::put(out, neighbors);
  binary::put(out, settled_history());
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
  fill_owner();
  // The saved history is settled: every entry's spring is live. (Checkpoints written before the padding
  // existed hold the pairs' doubles only.)
  if (history_width_ > 0 && history.size() == neighbors.size() * static_cast<std::size_t>(history_width_))
    history.push_back(0.0);
  pass_ = 0;
  touched_.assign(history_width_ > 0 ? neighbors.size() : 0, pass_);
}

void NeighborList::finish_force_pass() {
  if (history_width_ == 0) return;
  ++pass_;
  if (pass_ == std::numeric_limits<std::uint32_t>::max() - 1) {  // before the stamps wrap round
    settle_history();
    pass_ = 0;
    std::fill(touched_.begin(), touched_.end(), pass_);
  }
}

std::vector<double> NeighborList::settled_history() const {
  std::vector<double> h = history;
  const auto w = static_cast<std::size_t>(history_width_);
  for (std::size_t k = 0; k < touched_.size(); ++k)
    if (touched_[k] != pass_) std::fill(h.begin() + k * w, h.begin() + (k + 1) * w, 0.0);
  return h;
}

void NeighborList::settle_history() {
  const auto w = static_cast<std::size_t>(history_width_);
  for (std::size_t k = 0; k < touched_.size(); ++k)
    if (touched_[k] != pass_) {
      std::fill(history.begin() + k * w, history.begin() + (k + 1) * w, 0.0);
      touched_[k] = pass_;
    }
}

void NeighborList::fill_owner() {
  owner.resize(neighbors.size());
  for (std::size_t i = 0; i + 1 < offsets.size(); ++i)
    std::fill(owner.begin() + offsets[i], owner.begin() + offsets[i + 1], static_cast<std::uint32_t>(i));
}

void NeighborList::build(const ParticleSystem& p, const PeriodicBox& box, const std::vector<std::uint32_t>* old_index) {
  const std::size_t n = p.size();
  if (n > index_mask) throw std::length_error("neighbour list: more than 2^28 particles");
  double r_max = 0.0, z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.radius[i]);
    z_min = std::min(z_min, p.z[i]);
    z_max = std::max(z_max, p.z[i]);
  }
  set_images(box);
  const double cut = 2.0 * r_max + skin_;
  // Cell grid: cells at least `cut` wide, so that every neighbour lies in the 27 cells around.
  const int nx = std::max(1, static_cast<int>(box.Lx / cut));
  const int ny = std::max(1, static_cast<int>(box.Ly / cut));
  const int nz = std::max(1, static_cast<int>((z_max - z_min) / cut));
  const double hz = nz > 1 ? (z_max - z_min) / nz : 1.0;
  const std::size_t n_cells = static_cast<std::size_t>(nx) * ny * nz;
  cell_of_.resize(n);
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::min(nx - 1, static_cast<int>(box.fold_x(p.x[i]) / box.Lx * nx));
    const int cy = std::min(ny - 1, static_cast<int>(box.fold_y(p.y[i]) / box.Ly * ny));
    const int cz = nz > 1 ? std::clamp(static_cast<int>((p.z[i] - z_min) / hz), 0, nz - 1) : 0;
    cell_of_[i] = static_cast<std::uint32_t>((cz * ny + cy) * nx + cx);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }
  // The stencil of each cell: the distinct cells among its 27 neighbours (small grids map several offsets
  // to one cell), computed once per build rather than once per particle.
  stencil_start_.assign(n_cells + 1, 0);
  stencil_.clear();
  {
    std::vector<std::uint32_t> near;
    for (int cz = 0; cz < nz; ++cz)
      for (int cy = 0; cy < ny; ++cy)
        for (int cx = 0; cx < nx; ++cx) {
          near.clear();
          for (int dz = -1; dz <= 1; ++dz) {
            const int zz = cz + dz;
            if (zz < 0 || zz >= nz) continue;
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int xx = (cx + dx + nx) % nx, yy = (cy + dy + ny) % ny;
                near.push_back(static_cast<std::uint32_t>((zz * ny + yy) * nx + xx));
              }
          }
          std::sort(near.begin(), near.end());
          near.erase(std::unique(near.begin(), near.end()), near.end());
          stencil_.insert(stencil_.end(), near.begin(), near.end());
          stencil_start_[static_cast<std::size_t>((cz * ny + cy) * nx + cx) + 1] =
              static_cast<std::uint32_t>(stencil_.size());
        }
  }

  // Keep the old list for the history transfer.
  std::vector<std::uint32_t> old_offsets, old_neighbors;
  std::vector<double> old_history;
  const bool transfer = history_width_ > 0 && offsets.size() == n + 1;
  if (transfer) {
    settle_history();
    old_offsets.swap(offsets);
    old_neighbors.swap(neighbors);
    old_history.swap(history);
  }

  offsets.assign(n + 1, 0);
  neighbors.clear();
  history.clear();
  const double inv_Lx = 1.0 / box.Lx, inv_Ly = 1.0 / box.Ly;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = cell_of_[i];
    const bool i_rigid = p.body[i] >= 0;
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i], ri = p.radius[i] + skin_;
    row_.clear();
    for (std::uint32_t s = stencil_start_[c]; s < stencil_start_[c + 1]; ++s) {
      const std::uint32_t cell = stencil_[s];
      for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const std::uint32_t j = cell_particles_[k];
        if (j <= i) continue;
        if (i_rigid && p.body[j] >= 0) continue;  // rigid-rigid: no contact force
        // Minimum image: j's image shifted by (sx Lx, sy Ly).
        const double rx = xi - p.x[j], ry = yi - p.y[j];
        const int sx = -static_cast<int>(std::nearbyint(rx * inv_Lx));
        const int sy = -static_cast<int>(std::nearbyint(ry * inv_Ly));
        const double dx = rx + sx * box.Lx, dy = ry + sy * box.Ly, dz = zi - p.z[j];
        const double reach = ri + p.radius[j];
        if (dx * dx + dy * dy + dz * dz < reach * reach)
          row_.push_back(j | image_code(sx, sy) << index_bits);
      }
    }
    // Sorted rows (by j) make the summation order a function of the build positions only and walk
    // memory forwards.
    std::sort(row_.begin(), row_.end(),
              [](std::uint32_t a, std::uint32_t b) { return index_of(a) < index_of(b); });
    for (const std::uint32_t e : row_) {
      neighbors.push_back(e);
      if (history_width_ > 0) {
        // Carry over the pair's history if it was in the old list: in the row of the pair's lower former
        // index; a spring seen from the other grain (the pair's order turned) changes sign.
        const std::uint32_t j = index_of(e);
        auto former = [&](std::uint32_t k) {
          return old_index != nullptr && k < old_index->size() ? (*old_index)[k] : k;
        };
        const std::uint32_t oi = former(static_cast<std::uint32_t>(i)), oj = former(j);
        const std::uint32_t row = std::min(oi, oj), other = std::max(oi, oj);
        const double sign = oi < oj ? 1.0 : -1.0;
        bool found = false;
        if (transfer)
          for (std::uint32_t k = old_offsets[row]; k < old_offsets[row + 1]; ++k)
            if (index_of(old_neighbors[k]) == other) {
              for (int h = 0; h < history_width_; ++h) history.push_back(sign * old_history[k * history_width_ + h]);
              found = true;
              break;
            }
        if (!found)
          for (int h = 0; h < history_width_; ++h) history.push_back(0.0);
      }
    }
    offsets[i + 1] = static_cast<std::uint32_t>(neighbors.size());
  }
  fill_owner();
  if (history_width_ > 0) {
    history.push_back(0.0);                      // the padding
    touched_.assign(neighbors.size(), pass_);  // every spring carried over is live
  }
  x0_ = p.x;
  y0_ = p.y;
  z0_ = p.z;
  ++builds_;
}

}  // namespace vibrheo::dem

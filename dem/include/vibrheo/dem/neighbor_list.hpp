#pragma once
/// \file neighbor_list.hpp
/// Verlet neighbour list with a skin, built from a cell grid (periodic in x, y).
///
/// Half list in compressed rows: for particle i, neighbors[offsets[i] .. offsets[i+1])
/// holds every j > i with |r_ij| < r_i + r_j + skin (minimum image), except pairs
/// of particles that both belong to rigid bodies.  The list stays valid while no
/// particle has moved more than skin/2 since the build.  With tangential history,
/// each entry carries three doubles that survive rebuilds for pairs that persist.

#include <cstdint>
#include <iosfwd>
#include <vector>

#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem {

class NeighborList {
public:
  /// `history_width` doubles of per-pair state (0: none, 3 for Cundall-Strack springs).
  explicit NeighborList(double skin = 0.3, int history_width = 0);

  /// Builds from the current positions (which must be folded into the box by the caller).
  void build(const ParticleSystem& p, const PeriodicBox& box);
  /// True when some particle moved more than skin/2 since the last build.
  bool needs_rebuild(const ParticleSystem& p) const;

  double skin() const { return skin_; }
  std::int64_t builds() const { return builds_; }
  std::size_t size() const { return neighbors.size(); }
  /// Exact state, for checkpoints (the list is part of the trajectory: restoring it makes a resumed
  /// run bit-identical to an uninterrupted one).
  void save(std::ostream& out) const;
  void load(std::istream& in);

  std::vector<std::uint32_t> offsets;    ///< n + 1 row starts
  std::vector<std::uint32_t> neighbors;  ///< j of each pair (j > i)
  std::vector<double> history;           ///< history_width per pair

private:
  double skin_;
  int history_width_;
  std::int64_t builds_ = 0;
  std::vector<double> x0_, y0_, z0_;
  std::vector<std::uint32_t> cell_start_, cell_particles_;
};

}  // namespace vibrheo::dem

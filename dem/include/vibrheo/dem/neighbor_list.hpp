#pragma once
/// \file neighbor_list.hpp
/// Verlet neighbour list with a skin, built from a cell grid (periodic in x, y).
///
/// Half list in compressed rows: for particle i, neighbors[offsets[i] .. offsets[i+1])
/// holds every j > i with |r_ij| < r_i + r_j + skin (minimum image), except pairs
/// of particles that both belong to rigid bodies.  The list stays valid while every pair's
/// distance has changed by less than the skin since the build; the engine bounds that by the
/// diagonal of the particles' displacements' bounding box (DisplacementBox).  With tangential history,
/// each entry carries three doubles that survive rebuilds for pairs that persist.
///
/// The history of a pair that stops touching is reset lazily: every force pass has a number, a contact pass
/// stamps each entry it finds touching with it (claim_history), and a stamp older than the previous pass
/// means the contact ended in between, so the spring counts as zero. Entries that leave contact are never
/// written, which keeps the cache lines of the many entries not in contact clean. Rebuilds and checkpoints
/// see the settled history (stale springs zeroed).
///
/// An entry packs j (low 28 bits) with the periodic image of j that is nearest to i at
/// the build (high 4 bits): the pair's separation is x_i - x_j + image_dx[code], with no
/// rounding or division per pair.  Positions are not folded between builds, so the image
/// found at the build stays the right one until the next.

#include <algorithm>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <vector>

#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem {

/// The range, per component, of the particles' displacements since the list was built. For any two
/// particles |d_i - d_j| <= the box's diagonal, so a pair that was not within the skin at the build cannot have
/// come into contact while the diagonal is below the skin. This is the list's validity criterion: it allows
/// twice the motion of the classic "no particle moved more than skin/2" when particles move apart, and any
/// common motion (a bed riding on its vibrated base, the whole cell drifting) costs nothing. A rigid wall
/// translates as one body: its displacement is one point of the box.
struct DisplacementBox {
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};
  void add(double dx, double dy, double dz) {
    const double d[3] = {dx, dy, dz};
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], d[c]);
      hi[c] = std::max(hi[c], d[c]);
    }
  }
  void add(const DisplacementBox& o) {
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], o.lo[c]);
      hi[c] = std::max(hi[c], o.hi[c]);
    }
  }
  bool empty() const { return lo[0] > hi[0]; }
  /// The squared diagonal (0 for an empty box).
  double diagonal2() const {
    if (empty()) return 0.0;
    double s = 0.0;
    for (int c = 0; c < 3; ++c) s += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    return s;
  }
};

class NeighborList {
public:
  /// `history_width` doubles of per-pair state (0: none, 3 for Cundall-Strack springs).
  explicit NeighborList(double skin = 0.3, int history_width = 0);

  /// Builds from the current positions (which must be folded into the box by the caller). When the free
  /// particles were renumbered since the last build, `old_index[k]` is the former index of free particle k:
  /// the springs of persisting pairs follow their particles (negated where the pair's order turned).
  void build(const ParticleSystem& p, const PeriodicBox& box, const std::vector<std::uint32_t>* old_index = nullptr);

  double skin() const { return skin_; }
  /// Sets the image shift tables for the box (build() does it; a loaded list needs it).
  void set_images(const PeriodicBox& box);
  /// Changes the skin; valid() answers false until the next build. (The engine rebuilds when the
  /// DisplacementBox of the moves from built_x/y/z reaches a diagonal of one skin; it measures that during
  /// the drift.)
  void set_skin(double skin);
  std::int64_t builds() const { return builds_; }
  std::size_t size() const { return neighbors.size(); }
  /// Exact state, for checkpoints (the list is part of the trajectory: restoring it makes a resumed
  /// run bit-identical to an uninterrupted one).
  void save(std::ostream& out) const;
  void load(std::istream& in);

  /// The packed entry's parts.
  static constexpr std::uint32_t index_bits = 28;
  static constexpr std::uint32_t index_mask = (1u << index_bits) - 1u;
  static std::uint32_t index_of(std::uint32_t entry) { return entry & index_mask; }
  static std::uint32_t image_of(std::uint32_t entry) { return entry >> index_bits; }
  static std::uint32_t image_code(int sx, int sy) { return static_cast<std::uint32_t>((sx + 1) | (sy + 1) << 2); }
  /// Image shifts by code: code = (sx + 1) | (sy + 1) << 2 with sx, sy in {-1, 0, 1}, so that
  /// image_dx = ((code & 3) - 1) Lx and image_dy = ((code >> 2) - 1) Ly (tables of 16, 9 used).
  const double* image_dx() const { return image_dx_; }
  const double* image_dy() const { return image_dy_; }
  /// Positions at the last build (displacements are measured from them).
  const std::vector<double>& built_x() const { return x0_; }
  const std::vector<double>& built_y() const { return x0_.empty() ? x0_ : y0_; }
  const std::vector<double>& built_z() const { return x0_.empty() ? x0_ : z0_; }
  /// False before the first build and after set_skin().
  bool valid() const { return !x0_.empty(); }

  /// Ends a force pass (once per force evaluation, after every contact pass of it).
  void finish_force_pass();
  /// For a contact pass that finds entry k touching: stamps the entry with the pass in progress and returns
  /// whether its history is live (it touched at the previous pass too); a pass that gets false must start
  /// the spring from zero. Entries of different rows may be claimed from different threads.
  bool claim_history(std::size_t k) {
    const bool live = touched_[k] == pass_;
    touched_[k] = pass_ + 1;
    return live;
  }
  /// The history with the springs of ended contacts zeroed (what an eager reset would hold).
  std::vector<double> settled_history() const;

  std::vector<std::uint32_t> offsets;    ///< n + 1 row starts
  std::vector<std::uint32_t> neighbors;  ///< packed (j, image) of each pair (j > i)
  /// history_width doubles per pair (live only as claim_history says), then one double of padding, so that a
  /// vectorised pass may load four doubles from any pair's start.
  std::vector<double> history;
  std::vector<std::uint32_t> owner;      ///< i of each entry (for passes over the flat list)

private:
  void fill_owner();
  /// Zeroes the stale springs and stamps every entry as touched at the current pass.
  void settle_history();
  std::vector<std::uint32_t> touched_;   ///< the last pass at which each entry touched
  std::uint32_t pass_ = 0;               ///< force passes finished (the one in progress is pass_ + 1)
  double skin_;
  int history_width_;
  std::int64_t builds_ = 0;
  std::vector<double> x0_, y0_, z0_;
  double image_dx_[16] = {}, image_dy_[16] = {};
  std::vector<std::uint32_t> cell_start_, cell_particles_, cell_of_, stencil_, stencil_start_;
  std::vector<std::uint32_t> row_;
};

}  // namespace vibrheo::dem

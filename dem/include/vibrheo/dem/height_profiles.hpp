#pragma once
/// \file height_profiles.hpp
/// Profiles across a shear cell's gap: velocity, solid fraction and granular temperature in height bins,
/// measured from the bottom wall's inner surface (docs/dem.md, "Height profiles").
///
/// At every time-series sample the free grains are binned by height (an instantaneous snapshot); per bin the
/// snapshot adds its grain count, the sums of v and |v|^2, the grains' volume, and the sum of
/// |v - v_bin(t)|^2 about that snapshot's own bin mean. Snapshots are summed in blocks of consecutive samples
/// (the raw data a record keeps), and the steady profile sums the blocks after the steady start:
///
///   <v>(z) = sum v / N,   T(z) = (sum |v|^2 / N - |<v>(z)|^2) / 3      (about the time-averaged local mean)
///   T_inst(z) = sum |v - v_bin(t)|^2 / N / 3                          (about each snapshot's bin mean)
///
/// T is the definition of Irmer, Brodsky and Clark (PRL 134, 048202): fluctuations about the local mean
/// profile. T_inst also removes what moves a whole bin together (the bed's coherent heave at the vibration
/// frequency), which T counts as fluctuation. Both include the mean shear across one bin, (gamma_dot w)^2/36
/// for a bin of width w. Units d = rho = p = 1: Theta = rho T / p = T.

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <vector>

#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem {

/// The steady, time-averaged profile.
struct HeightProfile {
  double bin_width = 1.0;
  std::vector<double> z;        ///< bin centres above the bottom wall's inner surface [d]
  std::vector<double> grains;   ///< mean grains per snapshot in the bin
  std::vector<double> vx;       ///< <v_x>(z) [sqrt(p/rho)]
  std::vector<double> T;        ///< about the time-averaged local mean [p/rho]
  std::vector<double> T_inst;   ///< about each snapshot's bin mean [p/rho]
  std::vector<double> phi;      ///< solid fraction (grain volume / bin volume)
  double T_bulk = 0.0;          ///< grain-weighted mean of T over the gap
  double T_inst_bulk = 0.0;
  std::size_t snapshots = 0;    ///< snapshots averaged
};

class HeightProfileAccumulator {
public:
  /// Quantities kept per bin and block, in this order.
  static constexpr std::size_t n_fields = 7;  // N, sum vx, sum vy, sum vz, sum |v|^2, sum |v - v_bin|^2, volume
  HeightProfileAccumulator() = default;
  /// `n_bins` bins of `bin_width` d (grains above the last go in it), `samples_per_block` snapshots a block.
  HeightProfileAccumulator(std::size_t n_bins, double bin_width, std::size_t samples_per_block);

  /// Adds the snapshot of time-series sample `sample` (its index): the free grains, heights from z_bottom.
  void add_snapshot(std::size_t sample, const ParticleSystem& particles, double z_bottom);

  /// The steady profile from the blocks that start at or after `first_sample`, over a cell of side L.
  /// Empty (no bins) when no block qualifies.
  HeightProfile steady(std::size_t first_sample, double L) const;
  /// The same blocks split into `parts` runs of consecutive blocks (as equal in count as they divide), one
  /// profile each: their spread is the profile's sampling error. Fewer parts when there are fewer blocks.
  std::vector<HeightProfile> steady_parts(std::size_t first_sample, double L, std::size_t parts) const;
  /// The first sample of the last blocks that hold `snapshots` snapshots together (the steady start a
  /// recorded profile was summed from); nullopt when no run of last blocks holds exactly that many.
  std::optional<std::size_t> first_sample_of_last(std::size_t snapshots) const;
  /// An accumulator from a record's raw blocks (n_blocks x n_bins x n_fields sums, each block's first sample
  /// and snapshot count); std::runtime_error when the sizes disagree or a count is negative.
  static HeightProfileAccumulator from_blocks(std::size_t n_bins, double bin_width, std::size_t samples_per_block,
                                              std::vector<double> sums, std::vector<std::int64_t> first_sample,
                                              std::vector<std::int64_t> snapshots);

  bool empty() const { return block_first_.empty(); }
  std::size_t n_bins() const { return n_bins_; }
  double bin_width() const { return bin_width_; }
  std::size_t samples_per_block() const { return per_block_; }
  /// Blocks x bins x n_fields, row-major, and each block's first sample and snapshot count.
  const std::vector<double>& blocks() const { return sums_; }
  const std::vector<std::int64_t>& block_first_sample() const { return block_first_; }
  const std::vector<std::int64_t>& block_snapshots() const { return block_count_; }

  void save(std::ostream& out) const;
  void load(std::istream& in);

private:
  /// The index of the first block that starts at or after `first_sample` (the block count when none does).
  std::size_t first_block_from(std::size_t first_sample) const;
  /// The profile of blocks [begin, end) (indices into the blocks).
  HeightProfile sum_blocks(std::size_t begin, std::size_t end, double L) const;
  std::size_t n_bins_ = 0, per_block_ = 1;
  double bin_width_ = 1.0;
  std::vector<double> sums_;
  std::vector<std::int64_t> block_first_, block_count_;
  std::vector<double> scratch_;  // one snapshot's bins
};

}  // namespace vibrheo::dem

#include "vibrheo/dem/height_profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "binary_io.hpp"

namespace vibrheo::dem {

namespace {
enum Field : std::size_t { N = 0, VX, VY, VZ, V2, DV2, VOLUME };
}

HeightProfileAccumulator::HeightProfileAccumulator(std::size_t n_bins, double bin_width, std::size_t samples_per_block)
    : n_bins_(n_bins), per_block_(samples_per_block), bin_width_(bin_width) {
  if (n_bins == 0 || !(bin_width > 0.0) || samples_per_block == 0)
    throw std::invalid_argument("height profiles: need at least one bin of positive width and one sample per block");
}

void HeightProfileAccumulator::add_snapshot(std::size_t sample, const ParticleSystem& p, double z_bottom) {
  if (n_bins_ == 0) return;
  const std::size_t block_of_sample = sample / per_block_;
  // A new block when the sample leaves the current block's range (the first after a resume included).
  if (block_first_.empty() ||
      static_cast<std::size_t>(block_first_.back()) / per_block_ != block_of_sample) {
    block_first_.push_back(static_cast<std::int64_t>(sample));
    block_count_.push_back(0);
    sums_.resize(sums_.size() + n_bins_ * n_fields, 0.0);
  }
  // Pass 1: this snapshot's bins (count, sums of v, |v|^2, volume).
  scratch_.assign(n_bins_ * n_fields, 0.0);
  std::vector<std::size_t> bin_of(p.n_free);
  const double inv_w = 1.0 / bin_width_;
  for (std::size_t i = 0; i < p.n_free; ++i) {
    const double h = (p.z[i] - z_bottom) * inv_w;
    const std::size_t b = h <= 0.0 ? 0 : std::min(static_cast<std::size_t>(h), n_bins_ - 1);
    bin_of[i] = b;
    double* s = &scratch_[b * n_fields];
    s[N] += 1.0;
    s[VX] += p.vx[i];
    s[VY] += p.vy[i];
    s[VZ] += p.vz[i];
    s[V2] += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    s[VOLUME] += 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
  }
  // Pass 2: fluctuations about the snapshot's own bin means.
  for (std::size_t i = 0; i < p.n_free; ++i) {
    double* s = &scratch_[bin_of[i] * n_fields];
    const double inv_n = 1.0 / s[N];
    const double dx = p.vx[i] - s[VX] * inv_n, dy = p.vy[i] - s[VY] * inv_n, dz = p.vz[i] - s[VZ] * inv_n;
    s[DV2] += dx * dx + dy * dy + dz * dz;
  }
  double* block = &sums_[(block_first_.size() - 1) * n_bins_ * n_fields];
  for (std::size_t k = 0; k < scratch_.size(); ++k) block[k] += scratch_[k];
  ++block_count_.back();
}

std::size_t HeightProfileAccumulator::first_block_from(std::size_t first_sample) const {
  std::size_t begin = 0;
  while (begin < block_first_.size() && static_cast<std::size_t>(block_first_[begin]) < first_sample) ++begin;
  return begin;
}

HeightProfile HeightProfileAccumulator::steady(std::size_t first_sample, double L) const {
  return sum_blocks(first_block_from(first_sample), block_first_.size(), L);
}

std::vector<HeightProfile> HeightProfileAccumulator::steady_parts(std::size_t first_sample, double L,
                                                                  std::size_t parts) const {
  const std::size_t begin = first_block_from(first_sample);
  const std::size_t n = block_first_.size() - begin;
  parts = std::min(parts, n);
  std::vector<HeightProfile> out;
  for (std::size_t k = 0; k < parts; ++k)
    out.push_back(sum_blocks(begin + k * n / parts, begin + (k + 1) * n / parts, L));
  return out;
}

std::optional<std::size_t> HeightProfileAccumulator::first_sample_of_last(std::size_t snapshots) const {
  std::size_t total = 0;
  for (std::size_t b = block_first_.size(); b-- > 0;) {
    total += static_cast<std::size_t>(block_count_[b]);
    if (total == snapshots) return static_cast<std::size_t>(block_first_[b]);
    if (total > snapshots) break;
  }
  return std::nullopt;
}

HeightProfileAccumulator HeightProfileAccumulator::from_blocks(std::size_t n_bins, double bin_width,
                                                               std::size_t samples_per_block, std::vector<double> sums,
                                                               std::vector<std::int64_t> first_sample,
                                                               std::vector<std::int64_t> snapshots) {
  if (n_bins == 0 || !(bin_width > 0.0) || samples_per_block == 0 || first_sample.size() != snapshots.size() ||
      sums.size() != first_sample.size() * n_bins * n_fields)
    throw std::runtime_error("height profile blocks: sizes disagree (corrupt)");
  for (std::size_t b = 0; b < first_sample.size(); ++b)
    if (first_sample[b] < 0 || snapshots[b] < 0 || (b > 0 && first_sample[b] <= first_sample[b - 1]))
      throw std::runtime_error("height profile blocks: a negative or unordered block (corrupt)");
  HeightProfileAccumulator a(n_bins, bin_width, samples_per_block);
  a.sums_ = std::move(sums);
  a.block_first_ = std::move(first_sample);
  a.block_count_ = std::move(snapshots);
  return a;
}

HeightProfile HeightProfileAccumulator::sum_blocks(std::size_t begin, std::size_t end, double L) const {
  HeightProfile out;
  out.bin_width = bin_width_;
  std::vector<double> total(n_bins_ * n_fields, 0.0);
  for (std::size_t b = begin; b < end; ++b) {
    out.snapshots += static_cast<std::size_t>(block_count_[b]);
    const double* s = &sums_[b * n_bins_ * n_fields];
    for (std::size_t k = 0; k < total.size(); ++k) total[k] += s[k];
  }
  if (out.snapshots == 0) return out;
  const double snapshots = static_cast<double>(out.snapshots);
  const double bin_volume = L * L * bin_width_;
  double grains = 0.0, T_sum = 0.0, T_inst_sum = 0.0;
  // Bins that no grain ever visited (above the bed) are left out.
  std::size_t last = 0;
  for (std::size_t b = 0; b < n_bins_; ++b)
    if (total[b * n_fields + N] > 0.0) last = b + 1;
  for (std::size_t b = 0; b < last; ++b) {
    const double* s = &total[b * n_fields];
    const double n = s[N];
    out.z.push_back((static_cast<double>(b) + 0.5) * bin_width_);
    out.grains.push_back(n / snapshots);
    out.phi.push_back(s[VOLUME] / snapshots / bin_volume);
    if (n > 0.0) {
      const double mx = s[VX] / n, my = s[VY] / n, mz = s[VZ] / n;
      const double T = std::max(0.0, s[V2] / n - (mx * mx + my * my + mz * mz)) / 3.0;
      const double T_inst = s[DV2] / n / 3.0;
      out.vx.push_back(mx);
      out.T.push_back(T);
      out.T_inst.push_back(T_inst);
      grains += n;
      T_sum += n * T;
      T_inst_sum += n * T_inst;
    } else {
      out.vx.push_back(0.0);
      out.T.push_back(0.0);
      out.T_inst.push_back(0.0);
    }
  }
  if (grains > 0.0) {
    out.T_bulk = T_sum / grains;
    out.T_inst_bulk = T_inst_sum / grains;
  }
  return out;
}

void HeightProfileAccumulator::save(std::ostream& out) const {
  binary::put<std::uint64_t>(out, n_bins_);
  binary::put<std::uint64_t>(out, per_block_);
  binary::put(out, bin_width_);
  binary::put(out, sums_);
  binary::put(out, block_first_);
  binary::put(out, block_count_);
}

void HeightProfileAccumulator::load(std::istream& in) {
  std::uint64_t n = 0, per = 0;
  binary::get(in, n);
  binary::get(in, per);
  binary::get(in, bin_width_);
  binary::get(in, sums_);
  binary::get(in, block_first_);
  binary::get(in, block_count_);
  n_bins_ = static_cast<std::size_t>(n);
  per_block_ = static_cast<std::size_t>(per);
  if (per_block_ == 0 || block_first_.size() != block_count_.size() ||
      sums_.size() != block_first_.size() * n_bins_ * n_fields)
    throw std::runtime_error("checkpoint corrupt (height profiles)");
}

}  // namespace vibrheo::dem

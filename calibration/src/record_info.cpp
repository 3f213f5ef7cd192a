#include "record_info.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "vibrheo/dem/hdf5_file.hpp"

namespace vibrheo::calibration::detail {

RecordInfo read_record_info(const std::string& path) {
  RecordInfo info;
  info.record = dem::read_run_record(path);
  const auto file = dem::h5::File::open_read(path);
  const auto root = file.root();
  const auto summary = root.open_group("summary");
  info.preparation_wall_s = summary.attribute_double("preparation_wall_s");
  info.particles_total = summary.attribute_int("n_particles_total");
  info.steps_per_collision = root.open_group("parameters").attribute_double("steps_per_collision");
  const auto& s = info.record.summary;
  for (const double v : {s.I, s.H_mean, info.record.wall_s, info.preparation_wall_s})
    if (!std::isfinite(v)) throw std::runtime_error(path + ": /summary: a value is not finite (corrupt record)");
  if (info.record.steps <= 0 || info.particles_total <= 0)
    throw std::runtime_error(path + ": /summary: no shear steps or no particles (incomplete record)");
  return info;
}

void read_decimated_series(const std::string& path, std::size_t max_points, std::vector<double>& strain,
                           std::vector<double>& mu) {
  const auto file = dem::h5::File::open_read(path);
  const auto root = file.root();
  const auto x = root.read_doubles("observables/strain/value");
  const auto F = root.read_doubles("observables/F_tau/value");
  const double F_p = root.open_group("parameters").attribute_double("F_p");
  if (x.size() != F.size())
    throw std::runtime_error(path + ": /observables: strain and F_tau have different lengths");
  if (!(F_p > 0.0)) throw std::runtime_error(path + ": /parameters: F_p is not positive");
  strain.clear();
  mu.clear();
  const std::size_t n = x.size();
  if (n == 0 || max_points == 0) return;
  const std::size_t block = (n + max_points - 1) / max_points;
  for (std::size_t b = 0; b < n; b += block) {
    const std::size_t e = std::min(n, b + block);
    double sx = 0.0, sF = 0.0;
    for (std::size_t k = b; k < e; ++k) {
      sx += x[k];
      sF += F[k];
    }
    const double inv = 1.0 / static_cast<double>(e - b);
    strain.push_back(sx * inv);
    mu.push_back(sF * inv / F_p);
  }
}

}  // namespace vibrheo::calibration::detail

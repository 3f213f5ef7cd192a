#pragma once
// A run record's summary (dem::read_run_record) and the few numbers more that a sweep's status and a
// dataset need: preparation time, the particle count with the walls, the time step's resolution.
// Not thread-safe (HDF5): callers serialise.

#include <cstdint>
#include <string>
#include <vector>

#include "vibrheo/dem/run_record.hpp"

namespace vibrheo::calibration::detail {

struct RecordInfo {
  dem::RunRecordSummary record;
  double preparation_wall_s = 0.0;
  std::int64_t particles_total = 0;   ///< flow and wall particles
  double steps_per_collision = 0.0;
  double core_seconds() const { return record.wall_s + preparation_wall_s; }
  double particle_steps() const {
    return static_cast<double>(record.steps) * static_cast<double>(particles_total);
  }
};

/// Throws (h5::Error naming the file, or std::runtime_error) for a missing, corrupt or incomplete record.
RecordInfo read_record_info(const std::string& path);

/// The shear stress ratio F_tau/F_p against strain, block-averaged to at most `max_points` points
/// (every point the mean of consecutive samples, so that the mean of the series is kept).
void read_decimated_series(const std::string& path, std::size_t max_points, std::vector<double>& strain,
                           std::vector<double>& mu);

}  // namespace vibrheo::calibration::detail

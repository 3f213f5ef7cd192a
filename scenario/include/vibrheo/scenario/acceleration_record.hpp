#pragma once
/// \file acceleration_record.hpp
/// A ground-acceleration record a(t): read from and written to a two-column CSV, its peak and its integrals.
///
/// The CSV (docs/scenarios.md): optional `#` comment lines and blank lines anywhere, then one header line, then
/// one row `t,a` per sample. Accepted headers (spaces around the names are ignored):
///   t_s,a_m_s2   time [s], acceleration [m/s^2]   (the canonical form, the one written)
///   t,a          the same units, unnamed
///   t_s,a_g      time [s], acceleration in units of standard gravity g = 9.80665 m/s^2 (converted on reading)
/// A record must have at least `minimum_record_samples` rows, strictly increasing times and finite values, and
/// be uniformly sampled: every step within `sampling_tolerance` (relative) of the mean step, which absorbs the
/// rounding of printed times. A non-uniform record is refused, or, on request, resampled linearly onto a uniform
/// grid. Every refusal is a rheology::InputError naming the key the record came from, the file and the line.

#include <cstddef>
#include <string>
#include <vector>

namespace vibrheo::scenario {

/// Standard gravity [m/s^2], the g of records given in units of g and of the critical acceleration.
inline constexpr double standard_gravity = 9.80665;
/// The fewest samples a record may have (a window analysis needs several per cycle and several cycles).
inline constexpr std::size_t minimum_record_samples = 16;

/// A uniformly sampled ground acceleration: a[k] [m/s^2] at t[k] [s].
struct AccelerationRecord {
  std::vector<double> t;  ///< [s], strictly increasing, uniform steps
  std::vector<double> a;  ///< [m/s^2]

  std::size_t size() const { return t.size(); }
  /// t.back() - t.front() [s].
  double duration() const;
  /// The mean step (t.back() - t.front()) / (size() - 1) [s].
  double time_step() const;
  /// Throws rheology::InputError naming `key` unless the columns pair up, there are at least
  /// minimum_record_samples, times increase strictly, values are finite and (with `require_uniform`) every
  /// step lies within `sampling_tolerance` of the mean step.
  void validate(const std::string& key, bool require_uniform = true, double sampling_tolerance = 0.01) const;
};

/// How a record file is read.
struct RecordReadOptions {
  double sampling_tolerance = 0.01;  ///< allowed relative deviation of a step from the mean step
  bool resample_non_uniform = false; ///< false: refuse a non-uniform record; true: resample it (median step)
};

/// Reads the CSV at `path`; throws rheology::InputError naming `key` (the scene key of the file), the file and
/// the line of the first bad row: a missing or unknown header, a wrong number of columns, a field that is not
/// a number or not finite, a time that does not increase, too few rows, a step off the uniform grid.
AccelerationRecord read_acceleration_record(const std::string& path, const std::string& key,
                                            const RecordReadOptions& options = {});

/// Writes `record` as CSV (header t_s,a_m_s2) after `comment_lines` (each written as "# line"), atomically;
/// values in shortest round-trip form, so that reading it back gives the same doubles.
void write_acceleration_record(const std::string& path, const AccelerationRecord& record,
                               const std::vector<std::string>& comment_lines = {});

/// The samples (t, a) (t strictly increasing) interpolated linearly at t.front() + k dt, k = 0, 1, ... while
/// <= t.back().
AccelerationRecord resample_uniformly(const std::vector<double>& t, const std::vector<double>& a, double dt);

/// Peak ground acceleration max_k |a[k]| [m/s^2].
double peak_ground_acceleration(const AccelerationRecord& record);

/// Ground velocity and displacement from a record, by the trapezoidal rule from rest (no baseline correction:
/// an uncorrected record may drift).
struct GroundKinematics {
  std::vector<double> velocity;      ///< v(t[k]) [m/s]
  std::vector<double> displacement;  ///< u(t[k]) [m]
  double peak_velocity = 0.0;        ///< max |v| [m/s]
  double peak_displacement = 0.0;    ///< max |u| [m]
};
GroundKinematics integrate_record(const AccelerationRecord& record);

/// Baseline correction of a record (Boore and Bommer 2005, Sec. 4): an offset in a(t), from the instrument or
/// a tilt, integrates to a velocity that grows linearly and a displacement that grows quadratically.
///   mean                remove the time-weighted (trapezoidal) mean of a: the ground ends at rest, v(end) = 0
///   velocity_linear     fit v(t) = c0 + c1 t by least squares, remove c1 from a (no linear trend left in v)
///   velocity_quadratic  fit v(t) = c0 + c1 t + c2 t^2, remove c1 + 2 c2 t from a (no quadratic trend left in v)
/// Each correction is linear in t, so the corrected record is still exact for a(t) linear between samples.
enum class BaselineCorrection { none, mean, velocity_linear, velocity_quadratic };
/// "none", "mean", "velocity-linear", "velocity-quadratic"; anything else is an InputError naming `key`.
BaselineCorrection parse_baseline_correction(const std::string& text, const std::string& key);
std::string to_string(BaselineCorrection correction);
/// The corrected record (the same times).
AccelerationRecord correct_baseline(const AccelerationRecord& record, BaselineCorrection correction);

}  // namespace vibrheo::scenario

#include "vibrheo/scenario/acceleration_record.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/numeric_csv.hpp"

namespace vibrheo::scenario {

using rheology::InputError;

double AccelerationRecord::duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }

double AccelerationRecord::time_step() const {
  return t.size() < 2 ? 0.0 : duration() / static_cast<double>(t.size() - 1);
}

namespace {

// The scale that turns the header's acceleration unit into m/s^2; 0 for a header that is not accepted.
double header_scale(const std::vector<std::string>& fields) {
  if (fields.size() != 2) return 0.0;
  if (fields[0] == "t_s" && fields[1] == "a_m_s2") return 1.0;
  if (fields[0] == "t" && fields[1] == "a") return 1.0;
  if (fields[0] == "t_s" && fields[1] == "a_g") return standard_gravity;
  return 0.0;
}

// Index of the first step that leaves the uniform grid by more than `tolerance` of the mean step, or n.
std::size_t first_off_grid_step(const std::vector<double>& t, double tolerance) {
  const double mean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k)
    if (std::abs((t[k] - t[k - 1]) - mean) > tolerance * mean) return k;
  return t.size();
}

std::string too_few_samples(std::size_t n) {
  return "got " + std::to_string(n) + " samples; a record needs at least " + std::to_string(minimum_record_samples);
}

}  // namespace

void AccelerationRecord::validate(const std::string& key, bool require_uniform, double sampling_tolerance) const {
  if (t.size() != a.size())
    throw InputError(key, "the record has " + std::to_string(t.size()) + " times and " + std::to_string(a.size()) +
                              " accelerations; they must pair up");
  if (t.size() < minimum_record_samples) throw InputError(key, too_few_samples(t.size()));
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(a[k]))
      throw InputError(key, "sample " + std::to_string(k + 1) + " is not finite");
    if (k > 0 && !(t[k] > t[k - 1]))
      throw InputError(key, "the time of sample " + std::to_string(k + 1) + " (" + rheology::format_number(t[k]) +
                                " s) is not after the previous one; times must increase strictly");
  }
  if (require_uniform) {
    const std::size_t k = first_off_grid_step(t, sampling_tolerance);
    if (k < t.size())
      throw InputError(key, "the step before sample " + std::to_string(k + 1) + " is " +
                                rheology::format_short(t[k] - t[k - 1]) + " s, the mean step " +
                                rheology::format_short(time_step()) + " s; allowed: uniform sampling within " +
                                rheology::format_short(100.0 * sampling_tolerance) + " %");
  }
}

AccelerationRecord read_acceleration_record(const std::string& path, const std::string& key,
                                            const RecordReadOptions& options) {
  rheology::require_in_interval(key + " (sampling tolerance)", options.sampling_tolerance, 0.0, true, 0.5, false);
  rheology::NumericCsvOptions csv_options;
  csv_options.what = "acceleration record (CSV)";
  csv_options.expected_header = "t_s,a_m_s2";
  csv_options.labels = {"time", "acceleration"};
  csv_options.check_header = [&key](const rheology::NumericCsv& csv) {
    if (header_scale(csv.header) == 0.0)
      throw InputError(key, csv.path + ":" + std::to_string(csv.header_line) +
                                ": expected the header t_s,a_m_s2 (or t,a or t_s,a_g), got '" + csv.header_text + "'");
  };
  const auto csv = rheology::read_numeric_csv(key, path, csv_options);
  const double scale = header_scale(csv.header);
  AccelerationRecord record;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const double t = csv.rows[r][0], a = csv.rows[r][1];
    if (!record.t.empty() && !(t > record.t.back()))
      throw InputError(key, csv.where(r) + ": time " + rheology::format_number(t) + " s is not after the previous row's " +
                                rheology::format_number(record.t.back()) + " s (times must increase strictly)");
    if (!std::isfinite(a * scale))
      throw InputError(key, csv.where(r) + ": acceleration " + rheology::format_number(a) + " in g is " +
                                rheology::format_number(a * scale) + " m/s^2; allowed: finite in m/s^2");
    record.t.push_back(t);
    record.a.push_back(a * scale);
  }
  const auto& line_of = csv.lines;  // the file line of each sample, for messages after the reading
  auto where = [&](std::size_t n) { return path + ":" + std::to_string(n) + ": "; };
  if (record.size() < minimum_record_samples) throw InputError(key, path + ": " + too_few_samples(record.size()));
  const std::size_t k = first_off_grid_step(record.t, options.sampling_tolerance);
  if (k < record.size()) {
    if (!options.resample_non_uniform)
      throw InputError(key, where(line_of[k]) + "the step from the previous row is " +
                                rheology::format_short(record.t[k] - record.t[k - 1]) + " s, the record's mean step " +
                                rheology::format_short(record.time_step()) + " s; allowed: uniform sampling within " +
                                rheology::format_short(100.0 * options.sampling_tolerance) +
                                " % (resample the record, or ask for resampling)");
    std::vector<double> steps(record.size() - 1);
    for (std::size_t i = 1; i < record.size(); ++i) steps[i - 1] = record.t[i] - record.t[i - 1];
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    record = resample_uniformly(record.t, record.a, steps[steps.size() / 2]);
    if (record.size() < minimum_record_samples) throw InputError(key, path + " (resampled): " + too_few_samples(record.size()));
  }
  return record;
}

void write_acceleration_record(const std::string& path, const AccelerationRecord& record,
                               const std::vector<std::string>& comment_lines) {
  std::ostringstream out;
  for (const auto& c : comment_lines) out << "# " << c << '\n';
  out << "t_s,a_m_s2\n";
  // (+ 0.0 turns a negative zero into 0, which reads back the same and looks it.)
  for (std::size_t k = 0; k < record.size(); ++k)
    out << rheology::format_number(record.t[k] + 0.0) << ',' << rheology::format_number(record.a[k] + 0.0) << '\n';
  rheology::write_file_atomically(path, out);
}

AccelerationRecord resample_uniformly(const std::vector<double>& t, const std::vector<double>& a, double dt) {
  rheology::require_positive("resampling step", dt, "s");
  AccelerationRecord out;
  if (t.empty()) return out;
  const double count = std::floor((t.back() - t.front()) / dt * (1.0 + 1e-12)) + 1.0;
  rheology::require_count_at_most("resampling step",
                                  "a step of " + rheology::format_short(dt) + " s over " +
                                      rheology::format_short(t.back() - t.front()) + " s",
                                  count, 1e7, "samples");
  const auto n = static_cast<std::size_t>(count);
  out.t.resize(n);
  out.a.resize(n);
  std::size_t j = 0;  // t[j] <= time < t[j + 1]
  for (std::size_t k = 0; k < n; ++k) {
    const double time = t.front() + static_cast<double>(k) * dt;
    while (j + 2 < t.size() && t[j + 1] <= time) ++j;
    const double w = t.size() < 2 ? 0.0 : std::clamp((time - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    out.t[k] = time;
    out.a[k] = t.size() < 2 ? a[0] : (1.0 - w) * a[j] + w * a[j + 1];
  }
  return out;
}

double peak_ground_acceleration(const AccelerationRecord& record) {
  double peak = 0.0;
  for (double a : record.a) peak = std::max(peak, std::abs(a));
  return peak;
}

GroundKinematics integrate_record(const AccelerationRecord& record) {
  GroundKinematics k;
  const std::size_t n = record.size();
  k.velocity.assign(n, 0.0);
  k.displacement.assign(n, 0.0);
  // With a(t) linear between samples, over a step h:
  //   v_{k+1} = v_k + h (a_k + a_{k+1}) / 2,   u_{k+1} = u_k + h v_k + h^2 (2 a_k + a_{k+1}) / 6,
  // both exact (the same interpolation as the Newmark block's, so the two agree on what the record means).
  for (std::size_t i = 1; i < n; ++i) {
    const double h = record.t[i] - record.t[i - 1];
    const double a0 = record.a[i - 1], a1 = record.a[i];
    k.velocity[i] = k.velocity[i - 1] + 0.5 * h * (a0 + a1);
    k.displacement[i] = k.displacement[i - 1] + h * k.velocity[i - 1] + h * h * (2.0 * a0 + a1) / 6.0;
    k.peak_velocity = std::max(k.peak_velocity, std::abs(k.velocity[i]));
    k.peak_displacement = std::max(k.peak_displacement, std::abs(k.displacement[i]));
  }
  return k;
}

BaselineCorrection parse_baseline_correction(const std::string& text, const std::string& key) {
  if (text == "none") return BaselineCorrection::none;
  if (text == "mean") return BaselineCorrection::mean;
  if (text == "velocity-linear") return BaselineCorrection::velocity_linear;
  if (text == "velocity-quadratic") return BaselineCorrection::velocity_quadratic;
  throw rheology::InputError(key, "got '" + text + "'; allowed: \"none\", \"mean\", \"velocity-linear\", "
                                  "\"velocity-quadratic\"");
}

std::string to_string(BaselineCorrection c) {
  switch (c) {
    case BaselineCorrection::none: return "none";
    case BaselineCorrection::mean: return "mean";
    case BaselineCorrection::velocity_linear: return "velocity-linear";
    case BaselineCorrection::velocity_quadratic: return "velocity-quadratic";
  }
  return "none";
}

AccelerationRecord correct_baseline(const AccelerationRecord& record, BaselineCorrection c) {
  AccelerationRecord out = record;
  const std::size_t n = record.size();
  if (c == BaselineCorrection::none || n < 2) return out;
  const double t0 = record.t.front(), T = record.duration();
  if (c == BaselineCorrection::mean) {
    // The trapezoidal integral of a over the record is v(end); removing it over T leaves v(end) = 0.
    const double v_end = integrate_record(record).velocity.back();
    for (double& a : out.a) a -= v_end / T;
    return out;
  }
  // Least squares of v on 1, s, s^2 (s = (t - t0)/T, scaled for conditioning): normal equations by Cholesky-free
  // Gaussian elimination on the (at most 3 x 3) symmetric system.
  const auto v = integrate_record(record).velocity;
  const int m = c == BaselineCorrection::velocity_linear ? 2 : 3;
  double N[3][3] = {}, b[3] = {};
  for (std::size_t k = 0; k < n; ++k) {
    const double s = (record.t[k] - t0) / T;
    const double phi[3] = {1.0, s, s * s};
    for (int i = 0; i < m; ++i) {
      b[i] += phi[i] * v[k];
      for (int j = 0; j < m; ++j) N[i][j] += phi[i] * phi[j];
    }
  }
  for (int i = 0; i < m; ++i)
    for (int r = i + 1; r < m; ++r) {
      const double f = N[r][i] / N[i][i];
      for (int j = i; j < m; ++j) N[r][j] -= f * N[i][j];
      b[r] -= f * b[i];
    }
  double coef[3] = {};
  for (int i = m - 1; i >= 0; --i) {
    double sum = b[i];
    for (int j = i + 1; j < m; ++j) sum -= N[i][j] * coef[j];
    coef[i] = sum / N[i][i];
  }
  // v_trend(t) = c0 + c1 s + c2 s^2 with s = (t - t0)/T: its derivative (c1 + 2 c2 s)/T leaves a.
  for (std::size_t k = 0; k < n; ++k) {
    const double s = (record.t[k] - t0) / T;
    out.a[k] -= (coef[1] + (m == 3 ? 2.0 * coef[2] * s : 0.0)) / T;
  }
  return out;
}

}  // namespace vibrheo::scenario

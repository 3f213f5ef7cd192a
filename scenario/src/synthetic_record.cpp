#include "vibrheo/scenario/synthetic_record.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fourier.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::scenario {

namespace {

std::string line(const std::string& name, double value, const std::string& unit) {
  return name + " = " + rheology::format_number(value) + (unit.empty() ? "" : " " + unit);
}

std::string pga_line(double pga) {
  return line("pga", pga, "m/s^2") + " (" + rheology::format_short(pga / standard_gravity) + " g)";
}

std::size_t sample_count(double duration, double dt) {
  return static_cast<std::size_t>(std::llround(duration / dt)) + 1;
}

// SplitMix64 (Steele, Lea & Flood 2014): a 64-bit state advanced by a constant and mixed; the same stream on
// every platform.
class SplitMix64 {
public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in (0, 1]: the top 53 bits, shifted by one so that log() never sees 0.
  double uniform() { return (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53; }
  /// Standard normal by Box-Muller: sqrt(-2 ln u1) cos(2 pi u2).
  double normal() {
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

private:
  std::uint64_t state_;
};

}  // namespace

void SineBurst::validate(const std::string& prefix) const {
  rheology::require_positive(prefix + "pga", pga, "m/s^2");
  rheology::require_positive(prefix + "frequency", frequency, "Hz");
  rheology::require_positive(prefix + "duration", duration, "s");
  rheology::require_in_interval(prefix + "taper", taper, 0.0, true, 0.5 * duration, true);
  rheology::require_non_negative(prefix + "lead", lead, "s");
  rheology::require_non_negative(prefix + "tail", tail, "s");
  rheology::require_positive(prefix + "time_step", time_step, "s");
  if (!(frequency * time_step < 0.5))
    throw rheology::InputError(prefix + "time_step", "got " + rheology::format_number(time_step) +
                                                         " s; allowed: below half a period, " +
                                                         rheology::format_number(0.5 / frequency) + " s");
}

std::vector<std::string> SineBurst::describe() const {
  return {"tapered sine burst a(t) = pga w(tau) sin(2 pi f tau), tau = t - lead, w: cosine ramps of `taper` s "
          "at both ends of the burst",
          pga_line(pga), line("frequency", frequency, "Hz"), line("duration", duration, "s"),
          line("taper", taper, "s"), line("lead", lead, "s"), line("tail", tail, "s"),
          line("time_step", time_step, "s")};
}

AccelerationRecord make_sine_burst(const SineBurst& b) {
  b.validate();
  const std::size_t n = sample_count(b.lead + b.duration + b.tail, b.time_step);
  AccelerationRecord r;
  r.t.resize(n);
  r.a.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * b.time_step;
    r.t[k] = t;
    const double tau = t - b.lead;
    if (tau <= 0.0 || tau >= b.duration) continue;
    // Tukey window: 0.5 (1 - cos(pi s / taper)) over the ramps (s the time from the nearer end), 1 between.
    const double from_end = std::min(tau, b.duration - tau);
    const double w = from_end < b.taper ? 0.5 * (1.0 - std::cos(std::numbers::pi * from_end / b.taper)) : 1.0;
    r.a[k] = b.pga * w * std::sin(2.0 * std::numbers::pi * b.frequency * tau);
  }
  return r;
}

void KanaiTajimiMotion::validate(const std::string& prefix) const {
  rheology::require_positive(prefix + "pga", pga, "m/s^2");
  rheology::require_positive(prefix + "site_frequency", site_frequency, "Hz");
  rheology::require_positive(prefix + "site_damping", site_damping);
  rheology::require_positive(prefix + "high_pass_frequency", high_pass_frequency, "Hz");
  rheology::require_positive(prefix + "high_pass_damping", high_pass_damping);
  rheology::require_positive(prefix + "duration", duration, "s");
  rheology::require_positive(prefix + "time_step", time_step, "s");
  rheology::require_positive(prefix + "rise_time", rise_time, "s");
  rheology::require_in_interval(prefix + "strong_end", strong_end, rise_time, true, duration, true);
  rheology::require_non_negative(prefix + "decay_rate", decay_rate, "1/s");
  if (!(site_frequency * time_step < 0.25))
    throw rheology::InputError(prefix + "time_step", "got " + rheology::format_number(time_step) +
                                                         " s; allowed: below a quarter of the site period, " +
                                                         rheology::format_number(0.25 / site_frequency) + " s");
  if (sample_count(duration, time_step) < minimum_record_samples)
    throw rheology::InputError(prefix + "duration", "gives fewer than " + std::to_string(minimum_record_samples) + " samples");
}

std::vector<std::string> KanaiTajimiMotion::describe() const {
  return {"Kanai-Tajimi filtered Gaussian white noise with a Clough-Penzien high-pass, modulated by the envelope "
          "(t/t_rise)^2, 1, exp(-decay (t - t_strong)), scaled to max |a| = pga",
          pga_line(pga), line("site_frequency f_g", site_frequency, "Hz"),
          line("site_damping zeta_g", site_damping, ""), line("high_pass_frequency f_f", high_pass_frequency, "Hz"),
          line("high_pass_damping zeta_f", high_pass_damping, ""), line("duration", duration, "s"),
          line("time_step", time_step, "s"), line("rise_time", rise_time, "s"), line("strong_end", strong_end, "s"),
          line("decay_rate", decay_rate, "1/s"), "seed = " + std::to_string(seed) + " (SplitMix64, Box-Muller)"};
}

AccelerationRecord make_kanai_tajimi_record(const KanaiTajimiMotion& m) {
  m.validate();
  const std::size_t n = sample_count(m.duration, m.time_step);
  SplitMix64 random(m.seed);
  std::vector<double> noise(n);
  for (auto& x : noise) x = random.normal();
  // The stationary part: white noise through the Kanai-Tajimi soil filter (a damped oscillator at f_g whose
  // absolute acceleration is the ground's) and the Clough-Penzien high-pass at f_f, applied as a zero-phase gain
  // (the phases of white noise are random anyway, so only |H| matters for the process).
  const double fg2 = m.site_frequency * m.site_frequency, ff2 = m.high_pass_frequency * m.high_pass_frequency;
  const double zg2 = m.site_damping * m.site_damping, zf2 = m.high_pass_damping * m.high_pass_damping;
  std::vector<double> a = detail::filter_zero_phase(noise, m.time_step, [&](double f) {
    const double f2 = f * f;
    const double kanai_tajimi = (fg2 * fg2 + 4.0 * zg2 * fg2 * f2) / ((fg2 - f2) * (fg2 - f2) + 4.0 * zg2 * fg2 * f2);
    const double clough_penzien = f2 * f2 / ((ff2 - f2) * (ff2 - f2) + 4.0 * zf2 * ff2 * f2);
    return std::sqrt(kanai_tajimi * clough_penzien);
  });
  // The non-stationary envelope (a rise, a strong phase and an exponential coda), then the scaling to the PGA.
  AccelerationRecord r;
  r.t.resize(n);
  double peak = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * m.time_step;
    r.t[k] = t;
    const double e = t < m.rise_time    ? (t / m.rise_time) * (t / m.rise_time)
                     : t <= m.strong_end ? 1.0
                                         : std::exp(-m.decay_rate * (t - m.strong_end));
    a[k] *= e;
    peak = std::max(peak, std::abs(a[k]));
  }
  for (auto& x : a) x *= m.pga / peak;
  r.a = std::move(a);
  return r;
}

}  // namespace vibrheo::scenario

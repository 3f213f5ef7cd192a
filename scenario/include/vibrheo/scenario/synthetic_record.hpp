#pragma once
/// \file synthetic_record.hpp
/// Synthetic acceleration records for the example scenes and the tests, reproducible on every platform (a
/// fixed-seed SplitMix64 generator with Box-Muller normals, no implementation-defined std:: distributions).
/// The defaults are the parameters of the records shipped in examples/records/ (docs/scenarios.md).

#include <cstdint>
#include <string>
#include <vector>

#include "vibrheo/scenario/acceleration_record.hpp"

namespace vibrheo::scenario {

/// A tapered sine burst: quiet for `lead`, then a(t) = pga w(tau) sin(2 pi f tau), tau = t - lead, for
/// `duration` seconds with cosine (Tukey) ramps w of `taper` seconds at both ends, then quiet for `tail`.
struct SineBurst {
  double pga = 0.3 * standard_gravity;  ///< peak acceleration [m/s^2]
  double frequency = 10.0;              ///< [Hz]
  double duration = 4.0;                ///< the burst, ramps included [s]
  double taper = 0.5;                   ///< each ramp [s], <= duration / 2
  double lead = 0.5, tail = 0.5;        ///< quiet before and after [s]
  double time_step = 0.005;             ///< [s]
  void validate(const std::string& prefix = "burst.") const;
  /// One line per parameter, for a record's comment header.
  std::vector<std::string> describe() const;
};
AccelerationRecord make_sine_burst(const SineBurst& burst);

/// An envelope-modulated Kanai-Tajimi accelerogram (Kanai 1957, Tajimi 1960) with the Clough-Penzien high-pass
/// (Clough & Penzien 1975) that keeps its velocity and displacement from drifting: Gaussian white noise shaped
/// (zero phase) by
///   |H(f)|^2 = [f_g^4 + 4 zeta_g^2 f_g^2 f^2] / [(f_g^2 - f^2)^2 + 4 zeta_g^2 f_g^2 f^2]
///            x f^4 / [(f_f^2 - f^2)^2 + 4 zeta_f^2 f_f^2 f^2],
/// multiplied by the envelope e(t) = (t / t_rise)^2 before t_rise, 1 until t_strong, exp(-decay (t - t_strong))
/// after (Jennings, Housner & Tsai 1968), and scaled so that max |a| = pga.
struct KanaiTajimiMotion {
  double pga = 0.35 * standard_gravity;  ///< [m/s^2]
  double site_frequency = 2.5;           ///< f_g [Hz]
  double site_damping = 0.6;             ///< zeta_g
  double high_pass_frequency = 0.25;     ///< f_f [Hz]
  double high_pass_damping = 0.6;        ///< zeta_f
  double duration = 20.0;                ///< [s]
  double time_step = 0.01;               ///< [s]
  double rise_time = 2.0;                ///< t_rise [s]
  double strong_end = 8.0;               ///< t_strong [s]
  double decay_rate = 0.5;               ///< [1/s]
  std::uint64_t seed = 2007;
  void validate(const std::string& prefix = "kanai_tajimi.") const;
  std::vector<std::string> describe() const;
};
AccelerationRecord make_kanai_tajimi_record(const KanaiTajimiMotion& motion);

}  // namespace vibrheo::scenario

#pragma once
/// \file record_analysis.hpp
/// The vibration amplitude A and frequency f that the weakening law needs, taken from an acceleration record
/// per time window or per octave band (docs/scenarios.md), and their (t, A, f) series in the form of
/// fem::GroundMotion's record, so that the FEM solvers can be driven by a measured ground motion.
///
/// Per window: the record is cut into equal windows of about `length` seconds; in each,
///   a_peak = max |a|,   f = the peak of the Hann-windowed Fourier amplitude spectrum,   A = a_peak / (2 pi f)^2,
/// the displacement amplitude of the harmonic motion with that peak acceleration and frequency (so that
/// Gamma = A (2 pi f)^2 rho d / p sees the record's peak acceleration).
/// Per band: the record is split by zero-phase octave filters of gain cos^2(pi/2 log2(f/f_c)) (1 at the centre
/// f_c, 1/2 at the octave edges f_c 2^(+-1/2), 0 one octave away; adjacent bands sum to 1); each band gives its
/// peak acceleration, A = a_peak / (2 pi f_c)^2, and its own windowed series at f = f_c.

#include <string>
#include <vector>

#include "vibrheo/fem/granular_rheology.hpp"
#include "vibrheo/scenario/acceleration_record.hpp"

namespace vibrheo::scenario {

/// The displacement amplitude of a harmonic motion of peak acceleration a_peak [m/s^2] at f [Hz]:
/// A = a_peak / (2 pi f)^2 [m] (0 for f = 0).
double displacement_amplitude(double a_peak, double f);
/// Its inverse: the peak acceleration a_peak = A (2 pi f)^2 [m/s^2] of a harmonic motion of amplitude A [m].
double peak_acceleration(double A, double f);

/// The dominant frequency of the samples `a` (step dt) between f_min and f_max [Hz]: the frequency that
/// maximises the Fourier amplitude |sum_n w_n (a_n - mean a) exp(-2 pi i f n dt)| with a Hann window w_n,
/// located on a 4x zero-padded FFT and refined by golden-section search on the Fourier sum itself. 0 when the
/// samples are constant.
double dominant_frequency(const std::vector<double>& a, double dt, double f_min, double f_max);

/// How a record is cut into windows.
struct WindowOptions {
  double length = 1.0;           ///< target window length [s]; round(duration / length) equal windows (>= 1)
  double f_min = 0.0;            ///< lowest frequency searched [Hz]; 0: two cycles per window
  double f_max = 0.0;            ///< highest frequency searched [Hz]; 0: the Nyquist frequency 1 / (2 dt)
  double fixed_frequency = 0.0;  ///< > 0: every window's f is this (a band's centre) instead of the spectral peak
  /// Throws rheology::InputError naming prefix + "window", "f_min", "f_max" or "fixed_frequency".
  void validate(const std::string& prefix = "record.") const;
};

/// A and f of one window [t_start, t_end].
struct WindowEstimate {
  double t_start = 0.0, t_end = 0.0;  ///< [s]
  double a_peak = 0.0;                ///< max |a| in the window [m/s^2]
  double f = 0.0;                     ///< dominant frequency [Hz]; 0 for a silent window (a = 0 throughout)
  double A = 0.0;                     ///< displacement_amplitude(a_peak, f) [m]
  /// The spectral peak lies at the search's lower or upper end: the window cannot resolve the motion's
  /// frequency (a broadband record with much content below two cycles a window): lengthen the window or use
  /// the octave bands.
  bool frequency_at_limit = false;
  double t_centre() const { return 0.5 * (t_start + t_end); }
};

/// The record's windows (validates the record and the options; InputError naming `key`).
std::vector<WindowEstimate> estimate_per_window(const AccelerationRecord& record, const WindowOptions& options = {},
                                                const std::string& key = "record");

/// How a record is split into octave bands: centres f_reference 2^k in [f_centre_min, f_centre_max], keeping
/// only those whose band fits the record: f_c <= f_Nyquist / 2 (the gain reaches 0 at 2 f_c) and
/// f_c >= 2 / duration (its lowest frequency f_c / 2 lasts at least one cycle).
struct BandOptions {
  double f_reference = 1.0;   ///< [Hz]
  double f_centre_min = 0.5;  ///< [Hz]
  double f_centre_max = 32.0; ///< [Hz]
  void validate(const std::string& prefix = "record.bands.") const;
};

/// One octave band of a record.
struct OctaveBand {
  double f_centre = 0.0;           ///< [Hz]
  double f_lower = 0.0, f_upper = 0.0;  ///< the half-gain edges f_c 2^(-1/2), f_c 2^(1/2) [Hz]
  AccelerationRecord signal;       ///< the band-passed record
  double a_peak = 0.0;             ///< max |a| of the band [m/s^2]
  double t_peak = 0.0;             ///< when it occurs [s]
  double A = 0.0;                  ///< displacement_amplitude(a_peak, f_centre) [m]
};

/// The record's octave bands, lowest first (validates the record and the options; InputError naming `key`).
std::vector<OctaveBand> split_into_octave_bands(const AccelerationRecord& record, const BandOptions& options = {},
                                                const std::string& key = "record");

/// A (t, A, f) series: rows as in fem::GroundMotion's record (linear between rows, no shaking outside them).
struct ShakingSeries {
  std::vector<double> t;  ///< [s], strictly increasing
  std::vector<double> A;  ///< [m]
  std::vector<double> f;  ///< [Hz]
};

/// Windows to rows: one at each window's centre, plus the first window's values at the record's start and the
/// last window's at its end, so that the shaking covers the whole record.
ShakingSeries shaking_series(const std::vector<WindowEstimate>& windows);
/// A band's series: its signal's windows at the band's centre frequency.
ShakingSeries band_shaking_series(const OctaveBand& band, double window_length = 1.0);

/// Sets `motion`'s record (record_t, record_A, record_f) to `series` and validates it (InputError naming
/// prefix + "file"); the sinusoid fields stay as they are and are unused while the record is present.
void fill_ground_motion(const ShakingSeries& series, fem::GroundMotion& motion, const std::string& prefix = "shaking.");

/// Writes `series` as the CSV that fem::read_ground_motion_record reads (header t_s,A_m,f_Hz) after
/// `comment_lines` ("# line"), atomically.
void write_shaking_series(const std::string& path, const ShakingSeries& series,
                          const std::vector<std::string>& comment_lines = {});

}  // namespace vibrheo::scenario

#pragma once
/// \file jibson2007.hpp
/// Jibson's (2007) regression of Newmark displacements on the critical acceleration ratio (2270 strong-motion
/// records; Jibson, R. W., 2007, "Regression models for estimating coseismic landslide displacement",
/// Engineering Geology 91, 209-218, its Eq. 6):
///
///   log10 D_n = 0.215 + log10[ (1 - a_c/a_max)^2.341 (a_c/a_max)^-1.438 ]  +- 0.510,
///
/// D_n in cm, a_c and a_max (the peak ground acceleration) in the same unit, 0.510 the standard deviation of
/// the model in log10 units. It is the sanity band the Newmark integration of a record and the FEM slope are
/// set against; it says nothing where a_c >= a_max (no sliding) and is refused outside 0 < a_c/a_max < 1.

#include <string>

namespace vibrheo::scenario {

/// The regression's standard deviation in log10 units.
inline constexpr double jibson2007_sigma_log10 = 0.510;

/// log10 of the regression's median D_n [cm] at critical acceleration ratio a_c/a_max; throws
/// rheology::InputError ("a_c/a_max") unless the ratio lies in (0, 1).
double jibson2007_log10_displacement_cm(double critical_ratio);

/// The regression's median and its band of +-n_sigma standard deviations, SI.
struct JibsonEstimate {
  double critical_ratio = 0.0;  ///< a_c / a_max
  double n_sigma = 1.0;         ///< the band's half-width in standard deviations
  double median = 0.0;          ///< D_n [m]
  double lower = 0.0;           ///< D_n 10^(-n_sigma 0.510) [m]
  double upper = 0.0;           ///< D_n 10^(+n_sigma 0.510) [m]
};

/// The estimate for critical acceleration a_c and peak ground acceleration a_max (both [m/s^2], or both in g);
/// throws rheology::InputError ("a_c", "a_max", "a_c/a_max", "n_sigma") outside 0 < a_c < a_max, n_sigma >= 0.
JibsonEstimate jibson2007_displacement(double a_c, double a_max, double n_sigma = 1.0);

}  // namespace vibrheo::scenario

#include "vibrheo/scenario/jibson2007.hpp"

#include <cmath>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::scenario {

double jibson2007_log10_displacement_cm(double critical_ratio) {
  if (std::isfinite(critical_ratio) && critical_ratio >= 1.0)
    throw rheology::InputError("a_c/a_max", "got " + rheology::format_number(critical_ratio) +
                                                "; allowed: (0, 1) (with a_c >= a_max the block does not slide, D_n = 0, "
                                                "and the regression does not apply)");
  rheology::require_in_interval("a_c/a_max", critical_ratio, 0.0, false, 1.0, false);
  // log10[(1 - r)^2.341 r^-1.438] written as a sum of logarithms: the same value, without forming a power
  // that under- or overflows near r = 1 or r = 0.
  return 0.215 + 2.341 * std::log10(1.0 - critical_ratio) - 1.438 * std::log10(critical_ratio);
}

JibsonEstimate jibson2007_displacement(double a_c, double a_max, double n_sigma) {
  rheology::require_positive("a_c", a_c);
  rheology::require_positive("a_max", a_max);
  rheology::require_non_negative("n_sigma", n_sigma);
  JibsonEstimate e;
  e.critical_ratio = a_c / a_max;
  e.n_sigma = n_sigma;
  const double log10_cm = jibson2007_log10_displacement_cm(e.critical_ratio);
  e.median = 1e-2 * std::pow(10.0, log10_cm);
  e.lower = 1e-2 * std::pow(10.0, log10_cm - n_sigma * jibson2007_sigma_log10);
  e.upper = 1e-2 * std::pow(10.0, log10_cm + n_sigma * jibson2007_sigma_log10);
  return e;
}

}  // namespace vibrheo::scenario

#pragma once
// The keys that group runs (the fit's stages, cross-validation folds, adaptive sampling): runs belong to one group
// when their values agree to 1e-5, of a decade for the groups that span decades (p_tilde, A_tilde, I) and
// absolutely for e_n. One definition, so that every part of the calibration groups the same runs together.
#include <cmath>
#include <utility>

namespace vibrheo::calibration {

/// log10 v to 5 decimals (p_tilde, A_tilde, I).
inline long long decade_key(double v) { return std::llround(std::log10(v) * 1e5); }
/// v to 5 decimals (e_n).
inline long long restitution_key(double e_n) { return std::llround(e_n * 1e5); }
/// The (p_tilde, e_n) group of a run: its pressure and restitution.
inline std::pair<long long, long long> pressure_group_key(double p_tilde, double e_n) {
  return {decade_key(p_tilde), restitution_key(e_n)};
}

}  // namespace vibrheo::calibration

#pragma once
/// \file criteria.hpp
/// The classic single criteria for vibration-induced weakening that the
/// paper's law improves on, and the three verdicts side by side.

#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::rheology {

/// Dijksman et al. (2011): a sheared bed loses its yield stress when the peak
/// vibration acceleration exceeds the confining acceleration, Gamma > 1.
bool dijksman_weakens(double Gamma);

/// Melosh (1979) acoustic fluidisation: the peak acoustic pressure exceeds the
/// confining pressure, (A_tilde Gamma / p_tilde)^(1/2) > 1.
bool melosh_weakens(double melosh_ratio);

/// The three frameworks' answers for one state.
struct Verdicts {
  bool dijksman = false;
  bool melosh = false;
  bool vibrheo = false;  ///< the paper's law: mu_s/mu_s0 below the law's threshold
};

Verdicts evaluate_verdicts(const DimensionlessGroups& g, const VibrationLaw& law);
/// The same, with the law's mu_s/mu_s0 already evaluated for these groups.
Verdicts evaluate_verdicts(const DimensionlessGroups& g, double mu_s_ratio, const VibrationLaw& law);

}  // namespace vibrheo::rheology

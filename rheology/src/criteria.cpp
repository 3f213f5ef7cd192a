#include "vibrheo/rheology/criteria.hpp"

namespace vibrheo::rheology {

bool dijksman_weakens(double Gamma) { return Gamma > 1.0; }

bool melosh_weakens(double melosh_ratio) { return melosh_ratio > 1.0; }

Verdicts evaluate_verdicts(const DimensionlessGroups& g, const VibrationLaw& law) {
  return evaluate_verdicts(g, law.weakening(VibrationState::from(g)).value, law);
}

Verdicts evaluate_verdicts(const DimensionlessGroups& g, double mu_s_ratio, const VibrationLaw& law) {
  return {dijksman_weakens(g.Gamma), melosh_weakens(g.melosh_ratio), law.is_weakened(mu_s_ratio)};
}

}  // namespace vibrheo::rheology

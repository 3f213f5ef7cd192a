#pragma once
/// \file well_posedness.hpp
/// Well-posedness of incompressible mu(I) flow (Barker, Schaeffer, Bohorquez and Gray 2015) and the
/// Barker-Gray (2017) partial regularisation of its low-I branch.
///
/// With n = I mu'(I) / mu(I), two-dimensional incompressible mu(I) flow is well posed (short waves do not
/// grow without bound) only where
///
///   C(I) = 4 n^2 - 4 n + mu^2 (1 - n/2)^2 < 0.
///
/// As I -> 0 a law with a yield stress has n -> 0 and C -> mu_s^2 > 0: every mu(I) law with mu(0) = mu_s is
/// ill posed at low enough I. Barker and Gray replace the law below the lower root I_1N of C = 0 by
///
///   mu(I) = sqrt(alpha / ln(A_minus / I)),   A_minus = I_1N exp(alpha / mu(I_1N)^2)   (continuous at I_1N),
///
/// which keeps C < 0 for alpha < 2 and trades the yield stress for an extremely slow creep (mu -> 0 as
/// I -> 0, logarithmically). The local curve here is mu(I) = mu_s + r(I), where mu_s may be a weakened
/// static friction and r the unvibrated law's rate part: the pressure dependence of a vibration-weakened
/// mu_s is outside Barker's analysis, which holds at frozen mu_s.

#include <optional>

#include "vibrheo/rheology/mu_of_i.hpp"

namespace vibrheo::rheology {

/// C = 4 n^2 - 4 n + mu^2 (1 - n/2)^2 for friction mu and slope n = I mu'/mu; well posed where C < 0.
double well_posedness_indicator(double mu, double n);

/// C(I) of the curve mu(I) = mu_s + [rate_law.mu(I) - rate_law.mu_s()].
double well_posedness_indicator(double mu_s, const MuOfILaw& rate_law, double I);

/// The low-I branch of the Barker-Gray partial regularisation for the curve mu_s + r(I).
struct BarkerGrayBranch {
  double I_1N = 0.0;         ///< lower root of C(I) = 0: the law is replaced below it
  double mu_1N = 0.0;        ///< mu(I_1N)
  double log_A_minus = 0.0;  ///< ln of the continuity constant, ln I_1N + alpha / mu_1N^2 (A_minus itself
                             ///< overflows for a strongly weakened curve, mu_1N -> 0)
  double alpha = 1.9;
  /// The branch that joins the curve at (I_1N, mu_1N): the one place the continuity constant is computed.
  static BarkerGrayBranch joined_at(double I_1N, double mu_1N, double alpha);
  /// mu = sqrt(alpha / ln(A_minus / I)) for 0 < I < I_1N (0 at I = 0).
  double mu(double I) const;
  /// dmu/dI = mu / (2 I ln(A_minus / I)).
  double dmu_dI(double I) const;
};

/// The branch for static friction mu_s, or nullopt when the curve is nowhere well posed in
/// [1e-14, 10] (no lower root to join at). alpha must lie in (0, 2); throws InputError("alpha") otherwise.
std::optional<BarkerGrayBranch> barker_gray_branch(double mu_s, const MuOfILaw& rate_law, double alpha);

}  // namespace vibrheo::rheology

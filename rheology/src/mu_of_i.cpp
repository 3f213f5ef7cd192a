#include "vibrheo/rheology/mu_of_i.hpp"

#include <cmath>
#include <limits>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

namespace {
constexpr double infinity = std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------- power law
PowerLaw::PowerLaw(double mu_s, double b, double a) : mu_s_(mu_s), b_(b), a_(a) {
  require_non_negative("mu_s", mu_s);
  require_non_negative("b", b);
  require_positive("a", a);
}

double PowerLaw::mu(double I) const { return mu_s_ + b_ * std::pow(I, a_); }

// dmu/dI = a b I^(a-1): infinite at I = 0 when a < 1, zero there when a > 1.
double PowerLaw::dmu_dI(double I) const {
  if (b_ == 0.0) return 0.0;
  if (I == 0.0) return a_ < 1.0 ? infinity : (a_ == 1.0 ? b_ : 0.0);
  return a_ * b_ * std::pow(I, a_ - 1.0);
}

// I = ((mu - mu_s) / b)^(1/a) above yield.
double PowerLaw::I_of_mu(double mu) const {
  if (mu <= mu_s_) return 0.0;
  if (b_ == 0.0) return infinity;
  return std::pow((mu - mu_s_) / b_, 1.0 / a_);
}

std::unique_ptr<MuOfILaw> PowerLaw::with_mu_s(double mu_s) const {
  return std::make_unique<PowerLaw>(mu_s, b_, a_);
}

// ------------------------------------------------ Jop, Forterre, Pouliquen
JopForterrePouliquenLaw::JopForterrePouliquenLaw(double mu_s, double mu_2, double I_0)
    : mu_s_(mu_s), mu_2_(mu_2), I_0_(I_0) {
  require_non_negative("mu_s", mu_s);
  require_in_interval("mu_2", mu_2, mu_s, true, infinity, false);
  require_positive("I_0", I_0);
}

double JopForterrePouliquenLaw::mu(double I) const {
  if (std::isinf(I)) return mu_2_;
  return mu_s_ + (mu_2_ - mu_s_) * I / (I_0_ + I);
}

// dmu/dI = (mu_2 - mu_s) I_0 / (I_0 + I)^2.
double JopForterrePouliquenLaw::dmu_dI(double I) const {
  const double s = I_0_ + I;
  return (mu_2_ - mu_s_) * I_0_ / (s * s);
}

// I = I_0 (mu - mu_s) / (mu_2 - mu), for mu_s < mu < mu_2.
double JopForterrePouliquenLaw::I_of_mu(double mu) const {
  if (mu <= mu_s_) return 0.0;
  if (mu >= mu_2_) return infinity;
  return I_0_ * (mu - mu_s_) / (mu_2_ - mu);
}

std::unique_ptr<MuOfILaw> JopForterrePouliquenLaw::with_mu_s(double mu_s) const {
  // Keep the rate part (mu_2 - mu_s) when the static friction is weakened.
  return std::make_unique<JopForterrePouliquenLaw>(mu_s, mu_s + (mu_2_ - mu_s_), I_0_);
}

}  // namespace vibrheo::rheology

#pragma once
/// \file mu_of_i.hpp
/// Rate dependence of the friction coefficient, mu(I), for unvibrated dense flow.
///
/// Two laws, each with its value, its derivative dmu/dI and its inverse I(mu):
///  - the power law mu = mu_s + b I^a (the paper's form, after da Cruz et al. 2005);
///  - the Jop-Forterre-Pouliquen law mu = mu_s + (mu_2 - mu_s) I / (I_0 + I) (Jop et al. 2006).
/// The inverse returns 0 for mu <= mu_s (no flow below yield) and, for the JFP
/// law, +infinity for mu >= mu_2 (no steady flow: the friction cannot reach it).

#include <memory>
#include <string>

namespace vibrheo::rheology {

/// A mu(I) law: friction coefficient as a function of the inertial number I >= 0.
class MuOfILaw {
public:
  virtual ~MuOfILaw() = default;
  /// mu(I).
  virtual double mu(double I) const = 0;
  /// dmu/dI at I (may be +infinity at I = 0 for a power law with a < 1).
  virtual double dmu_dI(double I) const = 0;
  /// The I >= 0 at which mu(I) = mu (0 below yield, +infinity above the law's range).
  virtual double I_of_mu(double mu) const = 0;
  /// The static (I -> 0) friction coefficient.
  virtual double mu_s() const = 0;
  /// "power" or "jfp", as in the law file.
  virtual std::string form() const = 0;
  /// The same law with its static friction replaced (the rate part is kept).
  virtual std::unique_ptr<MuOfILaw> with_mu_s(double mu_s) const = 0;
};

/// mu = mu_s + b I^a, with mu_s >= 0, b >= 0, a > 0.
class PowerLaw final : public MuOfILaw {
public:
  /// Throws InputError (fields "mu_s", "b", "a") for parameters out of range.
  PowerLaw(double mu_s, double b, double a);
  double mu(double I) const override;
  double dmu_dI(double I) const override;
  double I_of_mu(double mu) const override;
  double mu_s() const override { return mu_s_; }
  std::string form() const override { return "power"; }
  std::unique_ptr<MuOfILaw> with_mu_s(double mu_s) const override;
  double b() const { return b_; }
  double a() const { return a_; }

private:
  double mu_s_, b_, a_;
};

/// mu = mu_s + (mu_2 - mu_s) I / (I_0 + I), with 0 <= mu_s <= mu_2 and I_0 > 0.
class JopForterrePouliquenLaw final : public MuOfILaw {
public:
  /// Throws InputError (fields "mu_s", "mu_2", "I_0") for parameters out of range.
  JopForterrePouliquenLaw(double mu_s, double mu_2, double I_0);
  double mu(double I) const override;
  double dmu_dI(double I) const override;
  double I_of_mu(double mu) const override;
  double mu_s() const override { return mu_s_; }
  std::string form() const override { return "jfp"; }
  std::unique_ptr<MuOfILaw> with_mu_s(double mu_s) const override;
  double mu_2() const { return mu_2_; }
  double I_0() const { return I_0_; }

private:
  double mu_s_, mu_2_, I_0_;
};

}  // namespace vibrheo::rheology

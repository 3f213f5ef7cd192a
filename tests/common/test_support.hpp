// Helpers shared by the test programs: a scratch folder, and the laws several solver tests are run with.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "vibrheo/rheology/temperature_law.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::test {

/// A scratch folder under the system's temporary directory, `<prefix>-<pid>-<n>`, made empty on construction
/// and removed with its contents on destruction (errors on removal are ignored: a test's result never
/// depends on its clean-up).
class TempDir {
public:
  explicit TempDir(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// path() / name, as text (for APIs that take a file name).
  std::string file(const std::string& name) const;
  /// Writes `content` to path() / name and returns that path.
  std::filesystem::path write(const std::string& name, const std::string& content) const;

private:
  std::filesystem::path path_;
};

/// A calibrated law's static and rate parts (mu_s0 0.108, JFP mu_2 0.238, I_0 0.043) on the paper-figures
/// law's vibration terms: a law whose near-yield flows stall a plain Newton solve, used by the 1D and 2D
/// solvers' near-yield tests.
rheology::VibrationLawParameters near_yield_jfp_parameters();

/// A temperature law with the reference calibration's values (data/reference-temperature-law.json, rounded), used by
/// the solvers' temperature-field tests.
rheology::TemperatureLawParameters reference_like_temperature_parameters();

/// The exact steady solution of a plane-shear layer of thickness h [m] under a uniform pressure p and shear stress tau
/// [Pa], its base (y = 0) shaken at A [m], f [Hz], heated by the base alone (the law's c_s must be 0):
/// Theta(y) = Theta_v + Theta_w cosh((h - y)/ell)/cosh(h/ell) and u(y) = int_0^y I(tau/p, Theta) sqrt(p/rho_s)/d
/// (the law's own inversion, five-point Gauss-Legendre on 200 panels). Grains d, rho_s, E, e_n.
struct BaseHeatedShear {
  double Theta_w = 0.0, Theta_v = 0.0;
  std::function<double(double)> Theta, u;
};
BaseHeatedShear base_heated_shear(const rheology::TemperatureLaw& law, double h, double p, double tau, double A, double f,
                                  double d, double rho_s, double E, double e_n);

}  // namespace vibrheo::test

#include "test_support.hpp"

#include <cmath>
#include <stdexcept>

#include "vibrheo/rheology/dimensionless_groups.hpp"

#include <atomic>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace vibrheo::test {

TempDir::TempDir(const std::string& prefix) {
  static std::atomic<int> count{0};
  path_ = std::filesystem::temp_directory_path() /
          (prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(count++));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::file(const std::string& name) const { return (path_ / name).string(); }

std::filesystem::path TempDir::write(const std::string& name, const std::string& content) const {
  const auto p = path_ / name;
  std::ofstream(p) << content;
  return p;
}

rheology::VibrationLawParameters near_yield_jfp_parameters() {
  auto P = rheology::VibrationLawParameters::paper_figures();
  P.mu_s0 = 0.108;
  P.rate.form = "jfp";
  P.rate.mu_2 = 0.238;
  P.rate.I_0 = 0.043;
  return P;
}

rheology::TemperatureLawParameters reference_like_temperature_parameters() {
  rheology::TemperatureLawParameters P;
  P.label = "test: reference-like temperature law";
  P.mu_s0 = 0.112;
  P.mu_s0_p_tilde_c = 0.057;
  P.mu_s0_exponent = 0.67;
  P.rate.form = "power";
  P.rate.b = 0.33;
  P.rate.a = 0.5;
  P.Theta_scale = 5.9;
  P.I_c = 7.4e-4;
  P.weakening_exponent = 1.0;
  P.diffusion_length = 1.78;
  P.shear_temperature = 0.143;
  P.wall_c0 = 3.5e-3;
  P.wall_en_slope = 5.27;
  P.wall_V2_exponent = 0.62;
  P.wall_A2p_exponent = -0.04;
  P.wall_f_tilde = 0.83;
  P.wall_f_exponent = 4.5;
  P.bulk_c = 0.29;
  P.bulk_f_tilde = 0.065;
  return P;
}

BaseHeatedShear base_heated_shear(const rheology::TemperatureLaw& law, double h, double p, double tau, double A, double f,
                                  double d, double rho_s, double E, double e_n) {
  if (law.parameters().shear_temperature != 0.0)
    throw std::invalid_argument("base_heated_shear: the law's shear_temperature must be 0 (the base alone heats)");
  rheology::VibrationState g;
  g.Gamma = rheology::Gamma(A, f, rho_s, d, p);
  g.f_tilde = rheology::f_tilde(f, d, rho_s, E);
  g.A_tilde = rheology::A_tilde(A, d);
  g.p_tilde = rheology::p_tilde(p, E);
  g.e_n = e_n;
  BaseHeatedShear out;
  out.Theta_w = law.wall_temperature(g).value;
  out.Theta_v = law.bulk_temperature(g).value;
  const double ell = law.parameters().diffusion_length * d, mu = tau / p, Tw = out.Theta_w, Tv = out.Theta_v;
  const double p_tilde = g.p_tilde;
  out.Theta = [=](double y) { return Tv + Tw * std::cosh((h - y) / ell) / std::cosh(h / ell); };
  auto Theta = out.Theta;
  auto rate = [=, &law](double y) { return law.I_of_mu(mu, Theta(y), p_tilde) * std::sqrt(p / rho_s) / d; };
  out.u = [=](double y) {
    static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
    static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                0.2369268850561891};
    const int panels = 200;
    double u = 0.0;
    for (int k = 0; k < panels; ++k) {
      const double a = y * k / panels, b = y * (k + 1) / panels;
      for (int q = 0; q < 5; ++q) u += 0.5 * (b - a) * w[q] * rate(0.5 * (a + b) + 0.5 * (b - a) * x[q]);
    }
    return u;
  };
  return out;
}

}  // namespace vibrheo::test

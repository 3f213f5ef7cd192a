#include "test_support.hpp"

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

}  // namespace vibrheo::test

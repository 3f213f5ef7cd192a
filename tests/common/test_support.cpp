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

}  // namespace vibrheo::test

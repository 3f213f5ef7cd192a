#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "vibrheo/rheology/input_error.hpp"
#include "vibrheo/rheology/law_file.hpp"
#include "vibrheo/rheology/temperature_law.hpp"

using namespace vibrheo::rheology;

namespace {

TemperatureLawParameters sample_parameters() {
  TemperatureLawParameters P;
  P.label = "test";
  P.source = "test values";
  P.mu_s0 = 0.112;
  P.mu_s0_p_tilde_c = 0.057;
  P.mu_s0_exponent = 0.68;
  P.rate = {"power", 0.33, 0.5};
  P.Theta_scale = 5.9;
  P.I_c = 7e-4;
  P.weakening_exponent = 1.3;
  P.diffusion_length = 1.2;
  P.shear_temperature = 0.12;
  P.wall_c0 = 0.004;
  P.wall_en_slope = 4.0;
  P.wall_V2_exponent = 0.7;
  P.wall_A2p_exponent = 0.1;
  P.wall_f_tilde = 0.9;
  P.wall_f_exponent = 4.0;
  P.bulk_c = 0.25;
  P.bulk_f_tilde = 0.05;
  P.envelope = {{0, 1e4}, {0, 10}, {0, 0.3}, {1e-5, 1e-2}, {0.2, 0.8}, {0, 1e4}, {1e-5, 0.1}};
  return P;
}

// Central difference of f at x with a relative step.
template <class F>
double central(F f, double x, double h_rel = 1e-4) {
  const double h = h_rel * std::max(std::abs(x), 1e-8);
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_temperature_law_json(text, "t.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE(pos != std::string::npos);
  return text.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("temperature law: the local friction's derivatives equal its differences", "[temperature_law]") {
  const TemperatureLaw law(sample_parameters());
  for (double I : {1e-4, 1e-3, 3e-2}) {
    for (double Theta : {1e-5, 1e-3, 0.05, 0.7}) {
      for (double p : {1e-5, 1e-3, 1e-2}) {
        const auto m = law.mu(I, Theta, p);
        CHECK(m.d_I == Approx(central([&](double x) { return law.mu(x, Theta, p).value; }, I)).epsilon(1e-5));
        CHECK(m.d_Theta == Approx(central([&](double x) { return law.mu(I, x, p).value; }, Theta)).epsilon(1e-5));
        CHECK(m.d_p_tilde == Approx(central([&](double x) { return law.mu(I, Theta, x).value; }, p)).epsilon(1e-5));
      }
    }
  }
}

TEST_CASE("temperature law: no weakening without temperature, less friction with more, one rate per friction",
          "[temperature_law]") {
  const TemperatureLaw law(sample_parameters());
  const double p = 1e-4;
  for (double I : {1e-4, 1e-3, 1e-2}) {
    CHECK(law.mu(I, 0.0, p).value == Approx(law.unvibrated(I, p)).epsilon(1e-14));
    // Monotone: hotter is weaker, faster is stronger.
    double previous = law.mu(I, 0.0, p).value;
    for (double Theta : {1e-4, 1e-3, 1e-2, 0.1, 1.0}) {
      const double m = law.mu(I, Theta, p).value;
      CHECK(m < previous);
      previous = m;
      CHECK(law.mu(2.0 * I, Theta, p).value > m);
      // I(mu) inverts mu(I).
      CHECK(law.I_of_mu(m, Theta, p) == Approx(I).epsilon(1e-9));
    }
  }
  // Below the hot layer's yield there is no flow.
  CHECK(law.I_of_mu(0.5 * law.mu(0.0, 0.01, p).value, 0.01, p) == 0.0);
}

TEST_CASE("temperature law: the profile solves the heat equation and its boundary conditions", "[temperature_law]") {
  const TemperatureLaw law(sample_parameters());
  const VibrationState s{64.6, 0.45, 0.1, 1e-4, 0.5};
  for (double H : {18.0, 142.0, 2000.0}) {
    const TemperatureProfile T = law.profile(s, 1e-3, H);
    CHECK(T.Theta_w == Approx(law.wall_temperature(s).value));
    CHECK(T.at(0.0) == Approx(T.Theta_b + T.Theta_w).epsilon(1e-12));
    // ell^2 T'' = T - Theta_b inside, by second differences; T'(H) = 0.
    const double h = 1e-3;
    for (double z : {0.3, 1.0, 2.5, 0.5 * H}) {
      const double second = (T.at(z + h) - 2.0 * T.at(z) + T.at(z - h)) / (h * h);
      CHECK(T.ell * T.ell * second == Approx(T.at(z) - T.Theta_b).margin(1e-6 * T.Theta_w));
    }
    CHECK((T.at(H) - T.at(H - h)) / h == Approx(0.0).margin(1e-3 * T.Theta_w + 1e-12));
    // A bin's mean is the integral's: compare with a fine midpoint sum.
    double sum = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) sum += T.at(0.25 + 0.75 * (i + 0.5) / n);
    CHECK(T.mean(0.25, 1.0) == Approx(sum / n).epsilon(1e-8));
  }
}

TEST_CASE("temperature law: the wall's temperature vanishes without shaking and above the elastic frequency",
          "[temperature_law]") {
  const TemperatureLaw law(sample_parameters());
  CHECK(law.wall_temperature({0.0, 0.0, 0.0, 1e-4, 0.5}).value == 0.0);
  // At a fixed amplitude (A_tilde 0.1, p_tilde 1e-4) Gamma grows as f_tilde^2: the heating peaks and then vanishes.
  auto at_f = [&](double f) {
    const double A = 0.1, p = 1e-4;
    return VibrationState{A * f * f / p, f, A, p, 0.5};
  };
  CHECK(law.wall_temperature(at_f(1e-3)).value < law.wall_temperature(at_f(0.3)).value);
  CHECK(law.wall_temperature(at_f(100.0)).value < 1e-3 * law.wall_temperature(at_f(0.5)).value);
  CHECK(law.bulk_temperature(at_f(100.0)).value < 1e-3 * law.bulk_temperature(at_f(0.02)).value);
  // Monotone in the amplitude at fixed f_tilde.
  double previous = 0.0;
  for (double A : {1e-3, 1e-2, 0.1, 0.3}) {
    const VibrationState s{A * 0.25 / 1e-4, 0.5, A, 1e-4, 0.5};
    const double v = law.wall_temperature(s).value;
    CHECK(v > previous);
    previous = v;
  }
  // Derivatives against differences.
  const VibrationState s{30.0, 0.55, 0.1, 1e-3, 0.5};
  const auto w = law.wall_temperature(s);
  auto with = [&](double VibrationState::*field, double x) {
    VibrationState t = s;
    t.*field = x;
    return law.wall_temperature(t).value;
  };
  CHECK(w.d_Gamma == Approx(central([&](double x) { return with(&VibrationState::Gamma, x); }, s.Gamma)).epsilon(1e-6));
  CHECK(w.d_f_tilde == Approx(central([&](double x) { return with(&VibrationState::f_tilde, x); }, s.f_tilde)).epsilon(1e-6));
  CHECK(w.d_A_tilde == Approx(central([&](double x) { return with(&VibrationState::A_tilde, x); }, s.A_tilde)).epsilon(1e-6));
  CHECK(w.d_p_tilde == Approx(central([&](double x) { return with(&VibrationState::p_tilde, x); }, s.p_tilde)).epsilon(1e-6));
  CHECK(w.d_e_n == Approx(central([&](double x) { return with(&VibrationState::e_n, x); }, s.e_n)).epsilon(1e-6));
}

TEST_CASE("temperature law: a cell's wall friction makes its local rates add up to the walls' velocity",
          "[temperature_law]") {
  const TemperatureLaw law(sample_parameters());
  const double p = 1e-4, I_mean = 1e-3;
  // An unshaken cell shears uniformly at its mean rate, at the shear's own temperature.
  CHECK(law.cell_friction({0, 0, 0, p, 0.5}, I_mean, 18.0) ==
        Approx(law.mu(I_mean, law.shear_temperature(I_mean), p).value).epsilon(1e-8));
  // A shaken one: the local rates at the returned mu integrate to v = I_mean H.
  const VibrationState s{64.6, 0.45, 0.1, p, 0.5};
  for (double H : {18.0, 71.0}) {
    const double mu = law.cell_friction(s, I_mean, H);
    const TemperatureProfile T = law.profile(s, I_mean, H);
    double v = 0.0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) v += law.I_of_mu(mu, T.at(H * (i + 0.5) / n), p) * H / n;
    CHECK(v == Approx(I_mean * H).epsilon(2e-3));
    CHECK(mu < law.unvibrated(I_mean, p));
  }
  // A taller cell at the same mean rate sends more velocity through the same hot layer: more friction.
  CHECK(law.cell_friction(s, I_mean, 71.0) > law.cell_friction(s, I_mean, 18.0));
}

TEST_CASE("temperature law file: round trip, version, refusals by key", "[temperature_law][law_file]") {
  const auto P = sample_parameters();
  const std::string text = to_temperature_law_json(P);
  const auto Q = parse_temperature_law_json(text);
  for (const char* key : {"mu_s0", "mu_s0_pressure.p_tilde_c", "rate.b", "rate.a", "weakening.Theta_scale",
                          "weakening.I_c", "weakening.exponent", "heat.diffusion_length", "heat.shear_temperature",
                          "wall.c0", "wall.en_slope", "wall.V2_exponent", "wall.A2p_exponent", "wall.f_tilde",
                          "wall.f_exponent", "bulk.c", "bulk.f_tilde"})
    CHECK(temperature_law_parameter(Q, key) == temperature_law_parameter(P, key));
  CHECK(law_file_kind(text) == "temperature");
  CHECK(law_file_kind(to_law_json(VibrationLawParameters::paper_figures())) == "gated");
  // The gated reader refuses it by name, and the temperature reader refuses a gated file.
  try {
    (void)parse_law_json(text, "t.json");
    FAIL("a temperature law read as a gated one");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("temperature law") != std::string::npos);
  }
  CHECK(error_of(to_law_json(VibrationLawParameters::paper_figures())).find("version") != std::string::npos);
  // Out of range, unknown and missing keys are named.
  CHECK(error_of(replaced(text, "\"exponent\": 1.3", "\"exponent\": 0.5")).find("weakening.exponent") != std::string::npos);
  CHECK(error_of(replaced(text, "\"f_exponent\": 4.0", "\"f_exponent\": 1.0")).find("wall.f_exponent") != std::string::npos);
  CHECK(error_of(replaced(text, "\"c\": 0.25", "\"c\": 0.25, \"extra\": 1")).find("bulk.extra") != std::string::npos);
  CHECK(error_of(replaced(text, "\"diffusion_length\": 1.2,", "")).find("heat.diffusion_length") != std::string::npos);
  // Written atomically and read back.
  const auto path = std::filesystem::temp_directory_path() / ("vibrheo-tlaw-" + std::to_string(::getpid()) + ".json");
  write_temperature_law_file(path.string(), P);
  CHECK(temperature_law_parameter(read_temperature_law_file(path.string()), "wall.c0") == P.wall_c0);
  std::filesystem::remove(path);
}

// SyntheticSource: adaptive sampling's runs drawn from a known law with noise, for tests and the sampling study.
#include <random>
#include <string>

#include "vibrheo/calibration/adaptive.hpp"
#include "vibrheo/rheology/fnv1a.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::calibration {

using rheology::InputError;

SyntheticSource::SyntheticSource(const SweepDesign& design, rheology::VibrationLawParameters law, std::uint64_t seed,
                                 double stderr_lo, double stderr_hi)
    : design_(design), law_(std::move(law)), seed_(seed), stderr_lo_(stderr_lo), stderr_hi_(stderr_hi),
      done_(design.runs.size(), false) {
  if (!(stderr_lo > 0.0 && stderr_hi >= stderr_lo))
    throw InputError("stderr", "got [" + rheology::format_number(stderr_lo) + ", " + rheology::format_number(stderr_hi) +
                                   "]; allowed: 0 < low <= high");
}

DatasetRow SyntheticSource::row(std::size_t i) const {
  const auto& spec = design_.runs.at(i);
  const auto& c = spec.config;
  std::mt19937_64 rng(rheology::Fnv1a(rheology::Fnv1a().add(std::to_string(seed_)).value()).add(spec.name).value());
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double stderr_ = stderr_lo_ + (stderr_hi_ - stderr_lo_) * uniform(rng);
  std::normal_distribution<double> noise(0.0, stderr_);
  DatasetRow r;
  r.name = spec.name;
  r.record = spec.name + ".h5";
  r.code_version = "synthetic";
  const bool vibrated = c.A_tilde > 0.0;
  r.vibration_input = !vibrated ? "none" : c.Gamma ? "Gamma" : "f_tilde";
  r.I_target = r.I = c.I;
  r.p_tilde = c.p_tilde;
  r.e_n = c.e_n;
  r.A_tilde = c.A_tilde;
  r.Gamma = spec.Gamma;
  r.f_tilde = spec.f_tilde;
  r.A2_over_p = spec.A2_over_p;
  r.mu_g = c.mu_g;
  r.L = c.L;
  r.strain = c.strain;
  r.steps_per_collision = c.steps_per_collision;
  r.n_particles = static_cast<std::int64_t>(c.n_particles);
  r.seed = static_cast<std::int64_t>(c.seed);
  const rheology::VibrationState st{spec.Gamma, spec.f_tilde, c.A_tilde, c.p_tilde, c.e_n};
  r.mu = law_.mu(c.I, st).value + noise(rng);
  r.mu_stderr = stderr_;
  r.steady_state_reached = true;
  return r;
}

std::vector<RunOutcome> SyntheticSource::outcomes() {
  std::vector<RunOutcome> out(design_.runs.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    if (done_[i]) {
      out[i].state = RunState::done;
      out[i].row = row(i);
    }
  return out;
}

void SyntheticSource::run(const std::vector<std::size_t>& runs) {
  for (auto i : runs) done_.at(i) = true;
}

void SyntheticSource::reset() { std::fill(done_.begin(), done_.end(), false); }

}  // namespace vibrheo::calibration

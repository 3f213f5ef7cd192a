#include "vibrheo/rheology/scenario.hpp"

#include <cmath>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::rheology {

ScenarioPoint evaluate_scenario(const PhysicalInputs& inputs, const VibrationLaw& law) {
  ScenarioPoint pt;
  pt.inputs = inputs;
  pt.groups = DimensionlessGroups::from(inputs);  // validates
  const VibrationState state = VibrationState::from(pt.groups);
  pt.vibration_active = inputs.A > 0.0 && inputs.f > 0.0;
  if (pt.vibration_active) {
    pt.weakening = law.weakening(state);
    pt.active.push_back("vibration: on (A > 0 and f > 0): weakening law evaluated");
  } else {
    pt.weakening = LawValue{1.0};
    pt.active.push_back(std::string("vibration: off (") + (inputs.A > 0.0 ? "f = 0" : "A = 0") +
                        "): mu_s = mu_s0, weakening terms skipped");
  }
  pt.mu_s = law.parameters().mu_s0 * pt.weakening.value;
  if (pt.groups.I) {
    pt.mu = pt.mu_s + law.rate_part(*pt.groups.I);
    pt.active.push_back("rate part: on (I given): " + law.rate_law().form() + " law");
  } else {
    pt.active.push_back("rate part: off (no shear rate given): quasi-static limit, mu = mu_s");
  }
  pt.verdicts = evaluate_verdicts(pt.groups, pt.weakening.value, law);
  pt.envelope_notes = law.outside_envelope(state, pt.groups.I);
  return pt;
}

void DepthGrid::validate() const {
  require_non_negative("depth", from, "m (FROM)");
  require_in_interval("depth", to, from, true, INFINITY, false);
  require_positive("depth", step, "m (STEP)");
  if ((to - from) / step > 1e6) throw InputError("depth", "more than 10^6 depths requested; use a larger STEP");
  require_positive("rho-bulk", rho_bulk, "kg/m^3");
  require_positive("g", g, "m/s^2");
}

std::size_t DepthGrid::size() const {
  return static_cast<std::size_t>(std::floor((to - from) / step * (1.0 + 1e-12) + 1e-9)) + 1;
}

double DepthGrid::depth(std::size_t i) const { return from + static_cast<double>(i) * step; }

namespace {
void extend(DepthIntervals& intervals, bool holds, bool held_before, double z) {
  if (!holds) return;
  if (held_before && !intervals.empty())
    intervals.back().second = z;
  else
    intervals.emplace_back(z, z);
}
}  // namespace

DepthProfile evaluate_depth_profile(const PhysicalInputs& at_top, const DepthGrid& grid, const VibrationLaw& law) {
  at_top.validate();
  grid.validate();
  DepthProfile profile;
  const std::size_t n = grid.size();
  profile.rows.reserve(n);
  Verdicts previous;
  for (std::size_t i = 0; i < n; ++i) {
    PhysicalInputs in = at_top;
    const double z = grid.depth(i);
    // Overburden: p(z) = p_top + rho_bulk g z.
    in.p = at_top.p + grid.rho_bulk * grid.g * z;
    DepthRow row{z, evaluate_scenario(in, law)};
    const Verdicts& v = row.point.verdicts;
    extend(profile.dijksman, v.dijksman, i > 0 && previous.dijksman, z);
    extend(profile.melosh, v.melosh, i > 0 && previous.melosh, z);
    extend(profile.vibrheo, v.vibrheo, i > 0 && previous.vibrheo, z);
    previous = v;
    profile.rows.push_back(std::move(row));
  }
  return profile;
}

}  // namespace vibrheo::rheology

namespace vibrheo::rheology {
PhysicalInputs paper_example_inputs() {
  PhysicalInputs in;
  in.A = 1e-3;
  in.f = 10.0;
  in.d = 1e-4;
  in.rho = 2650.0;
  in.E = 70e9;
  in.p = 0.25e6;
  in.e_n = 0.5;
  return in;
}
std::string depth_intervals_text(const DepthIntervals& intervals, const std::string& none) {
  if (intervals.empty()) return none;
  std::string s;
  for (const auto& [top, bottom] : intervals)
    s += (s.empty() ? "" : ", ") +
         (top == bottom ? format_short(top) + " m" : format_short(top) + " - " + format_short(bottom) + " m");
  return s;
}

}  // namespace vibrheo::rheology

#pragma once
/// \file scenario.hpp
/// A field scenario evaluated with the law: the groups, the three verdicts and
/// the weakened friction for one state, or for the same shaking down a column.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vibrheo/rheology/criteria.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/vibration_law.hpp"

namespace vibrheo::rheology {

/// The scenario at one state.
struct ScenarioPoint {
  PhysicalInputs inputs;
  DimensionlessGroups groups;
  bool vibration_active = false;  ///< A > 0 and f > 0; otherwise the weakening law is not evaluated
  LawValue weakening;             ///< w = mu_s/mu_s0 with its partial derivatives
  double mu_s = 0.0;              ///< mu_s0 w
  std::optional<double> mu;       ///< the full law at I, when a shear rate or I was given
  Verdicts verdicts;
  std::vector<std::string> active;          ///< which parts of the model were used, and why
  std::vector<std::string> envelope_notes;  ///< groups outside the law's validity envelope
};

/// Validates `inputs` (InputError naming the field) and evaluates the law.
ScenarioPoint evaluate_scenario(const PhysicalInputs& inputs, const VibrationLaw& law);

/// Depths z = from, from + step, ..., <= to [m] below the point where the pressure is p,
/// with p(z) = p + rho_bulk g z.
struct DepthGrid {
  double from = 0.0, to = 0.0, step = 1.0;  ///< [m]
  double rho_bulk = 0.0;                    ///< bulk density of the overburden [kg/m^3]
  double g = 9.80665;                       ///< gravity [m/s^2]
  /// Throws InputError (fields "depth", "rho-bulk") when out of range.
  void validate() const;
  std::size_t size() const;
  double depth(std::size_t i) const;
};

struct DepthRow {
  double z = 0.0;
  ScenarioPoint point;
};

/// Depth intervals [top, bottom] over which a verdict holds (grid resolution).
using DepthIntervals = std::vector<std::pair<double, double>>;

/// "0.001 - 50 m, 70 m" (a one-point interval as one depth), or `none` when there is none: the one
/// wording of weakened depths that every report and command prints.
std::string depth_intervals_text(const DepthIntervals& intervals, const std::string& none = "nowhere in the column");

struct DepthProfile {
  std::vector<DepthRow> rows;
  DepthIntervals dijksman, melosh, vibrheo;
};

DepthProfile evaluate_depth_profile(const PhysicalInputs& at_top, const DepthGrid& grid, const VibrationLaw& law);

}  // namespace vibrheo::rheology

namespace vibrheo::rheology {
/// The paper's field example (shallow fault or impact near field at ~10 m depth):
/// f = 10 Hz, A = 1 mm, d = 0.1 mm, E = 70 GPa, p = 0.25 MPa, with rho = 2650 kg/m^3
/// (quartz) and e_n = 0.5 (the paper gives none; the verdicts do not depend on it here).
PhysicalInputs paper_example_inputs();
}  // namespace vibrheo::rheology

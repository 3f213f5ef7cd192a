#pragma once
/// \file field_scenario.hpp
/// A field scenario from a site and a ground motion to a prediction (docs/scenarios.md): the scene file, the
/// depth column of the groups and the three verdicts (Dijksman, Melosh, this law), the law's parameter
/// uncertainty carried to the weakened depth range, and the 1D FEM response of either a pre-stressed fault
/// gouge layer (kind "shallow_fault") or an infinite slope beside Newmark's sliding block and Jibson's
/// regression (kind "seismic_slope").
///
/// The ground motion enters as a list of shaking states (A, f over a time window): one for a sinusoid, one per
/// window or per octave band of an acceleration record (record_analysis.hpp). A depth weakens under a
/// framework when it weakens in at least one state.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vibrheo/fem/layer_1d.hpp"
#include "vibrheo/rheology/scenario.hpp"
#include "vibrheo/rheology/vibration_law.hpp"
#include "vibrheo/scenario/acceleration_record.hpp"
#include "vibrheo/scenario/jibson2007.hpp"
#include "vibrheo/scenario/newmark.hpp"
#include "vibrheo/scenario/record_analysis.hpp"
#include "vibrheo/scenario/temperature_verdict.hpp"

namespace vibrheo::scenario {

enum class FieldKind { shallow_fault, seismic_slope };

/// The scene file (TOML, docs/scenarios.md "Scene file"), SI units throughout.
struct FieldScene {
  std::string path;        ///< the file it came from ("(embedded default)" for the built-in one)
  std::string name;
  FieldKind kind = FieldKind::shallow_fault;
  // [material] the grains and the packing
  double d = 1e-4, E = 70e9, rho_s = 2650.0, porosity = 0.4, e_n = 0.5;
  // [site] the column and its pore pressure
  double depth_min = 1e-3, depth_max = 50.0;  ///< [m]
  unsigned int depth_points = 61;             ///< log-spaced from depth_min to depth_max
  std::string pore_pressure = "dry";          ///< dry | hydrostatic (below water_table) | ratio (u = r_u sigma_v)
  double water_table = 0.0, pore_pressure_ratio = 0.0, rho_w = 1000.0;
  double g = standard_gravity;
  // [motion] a sinusoid (A or a_peak, f, start, duration) or a record file (t, a), analysed per window or band
  double A = 0.0, a_peak = 0.0, f = 0.0, start = 0.5, duration = 5.0;
  std::string record;                 ///< path as written in the scene
  std::string record_resolved;        ///< relative to the scene file
  std::string method = "window";      ///< window | band
  double window = 1.0;                ///< [s]
  std::string baseline = "none";      ///< none | mean | velocity-linear | velocity-quadratic (records only)
  // [gouge] (shallow_fault): a gouge layer at `gouge_depth`, pre-stressed at tau = prestress mu_s0 sigma'
  double gouge_depth = 10.0, gouge_thickness = 0.01, prestress = 0.9;
  // [slope] (seismic_slope): an infinite dry slope of angle theta whose sliding layer is `slope_depth` deep
  double slope_angle_deg = 6.0, slope_depth = 2.0;
  // [fem] the 1D layer's numerics
  unsigned int fem_cells = 16, fem_degree = 2;
  double fem_grading = 1.0;  ///< cells graded toward the surface (fem::Layer1DScene::grading), 1 - 4
  double fem_lambda = 1e-2, fem_after = 2.0, fem_output_every = 0.01;
  // [law]
  std::string law_file;               ///< a path, "builtin:NAME", or empty: the library's default law
  std::optional<double> law_mu_s0;    ///< replaces the law's mu_s0 (its weakening ratios kept)
  /// [law] temperature: the temperature law to report beside the gated one ("builtin:temperature" or a path), or
  /// empty: the gated law alone.
  std::string temperature_law;
  // [uncertainty]
  unsigned int samples = 200;         ///< draws of the law's parameters from their calibrated intervals
  unsigned long long seed = 1;
  /// Throws rheology::InputError naming TABLE.KEY and its allowed range.
  void validate() const;
  bool has_record() const { return !record.empty(); }
};

/// Parses a scene file's text (strict: unknown tables and keys are refused, with file and line).
FieldScene parse_field_scene(const std::string& text, const std::string& origin);
/// Reads a scene file.
FieldScene read_field_scene(const std::string& path);
/// The built-in default: the shallow-fault scene shipped as examples/scenarios/shallow-fault.toml.
FieldScene default_field_scene();
/// Its text.
const std::string& default_field_scene_text();

/// One shaking state: A and f over [t_start, t_end].
struct ShakingState {
  std::string label;        ///< "sinusoid", "window 3 (2-3 s)", "band 8 Hz"
  double t_start = 0.0, t_end = 0.0;
  double a_peak = 0.0, A = 0.0, f = 0.0;
};

/// The ground motion the scenario works with.
struct GroundMotionInput {
  std::string description;
  AccelerationRecord acceleration;   ///< the record (a sinusoid is sampled at 40 points per cycle)
  double pga = 0.0;
  std::vector<ShakingState> states;
  ShakingSeries series;              ///< (t, A, f) that drives the FEM's weakening
  std::string baseline = "none";     ///< the baseline correction applied to the record
  double end_velocity_raw = 0.0;     ///< ground velocity at the record's end before the correction [m/s]
  double end_velocity = 0.0;         ///< ... and after it (the record used) [m/s]
  double peak_velocity = 0.0;        ///< max |v| of the record used [m/s]
  std::vector<std::string> notes;    ///< e.g. a record that ends moving (a baseline offset left uncorrected)
};

/// Reads or synthesises the motion and analyses it (InputError naming motion.KEY or the record's line).
GroundMotionInput prepare_ground_motion(const FieldScene& scene);

/// The physical inputs of one depth under effective stress sigma' [Pa] in one shaking state (the scene's grains).
rheology::PhysicalInputs inputs_at(const FieldScene& scene, const ShakingState& state, double sigma);

/// The effective vertical stress sigma'(z) = sigma_v(z) - u(z) [Pa] of the column.
double effective_stress(const FieldScene& scene, double z);

/// One depth of the column.
struct ColumnRow {
  double z = 0.0, sigma_eff = 0.0;
  std::size_t controlling_state = 0;          ///< the state with the lowest mu_s/mu_s0
  rheology::ScenarioPoint point;              ///< at the controlling state
  bool dijksman = false, melosh = false, vibrheo = false;  ///< in at least one state
  double weakened_probability = 0.0;          ///< fraction of the law's parameter draws that weaken here
};

/// Depth intervals [top, bottom] (grid resolution).
using DepthIntervals = rheology::DepthIntervals;

/// Intervals [top, bottom] of consecutive depths z[i] where `flag(i)` holds; each bounded by the grid points.
template <typename F>
DepthIntervals intervals_of(const std::vector<double>& z, F&& flag) {
  DepthIntervals out;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!flag(i)) continue;
    if (i > 0 && flag(i - 1)) out.back().second = z[i];
    else out.emplace_back(z[i], z[i]);
  }
  return out;
}

/// The weakened depth range under the law's uncertainty.
struct DepthUncertainty {
  unsigned int samples = 0;                   ///< 0: the law has no calibrated intervals to draw from
  std::vector<std::string> parameters;        ///< the parameters drawn
  std::optional<double> top_lo, top_hi, bottom_lo, bottom_hi;  ///< 95 % ranges of the range's ends [m]
  double weakened_fraction = 0.0;             ///< draws that weaken somewhere in the column
  std::string note;
};

/// The 1D FEM response (the gouge layer or the slope).
struct FemResponse {
  bool ran = false;
  bool converged = false;
  std::string diagnosis;
  std::vector<std::string> active;
  std::vector<double> t, slip, slip_rate, friction, mu_s_ratio_min;
  double final_slip = 0.0, slip_during = 0.0, slip_after = 0.0;  ///< the top relative to the base [m]
  /// The bulk's displacement relative to the base (fem::LayerHistoryRow::bulk_displacement, the median of u
  /// over the layer's mass): what a slope's FEM sets beside Newmark's block. A weakened near-surface skin
  /// moves the top (slip) but not the bulk.
  std::vector<double> bulk_displacement, bulk_velocity;
  double final_bulk_displacement = 0.0;       ///< [m]
  std::optional<std::pair<double, double>> bulk_displacement_95;  ///< its 95 % range, as slip_95 [m]
  /// A slope only: the thickest near-surface skin (over the output times) whose grains the shaking weakened so
  /// far that no shear rate can hold them, mu_s0 w + (the rate part's supremum) < tan(theta) [m]; 0 if none.
  /// The law lets such a skin accelerate without bound, so the top's slip there is not the layer's.
  double unbounded_skin = 0.0;
  double unbounded_skin_w = 1.0;              ///< the lowest mu_s/mu_s0 in that skin
  double creep_floor = 0.0;                   ///< the regularisation's creep over the run under the static load alone [m]
  double base_mu_s_ratio_min = 1.0;           ///< lowest mu_s/mu_s0 at the layer's base over the run
  double weakened_fraction_max = 0.0;         ///< largest fraction of the layer weakened at one time
  /// The final slip's 95 % range under the law's uncertainty (absent for a law without intervals) [m].
  std::optional<std::pair<double, double>> slip_95;
  std::string slip_95_note;
  double wall_s = 0.0;
  std::string setup;                          ///< what was solved, in words
  /// SUNDIALS' warnings (IDA's step and convergence troubles), one line each, prefixed with the run they came
  /// from ("nominal", "2.5 % draw", ...): caught from stderr so that the report, not the terminal, keeps them.
  std::vector<std::string> solver_messages;
  bool draws_finished = true;                 ///< every FEM run with a drawn law reached its end time
};

struct SlopeComparison {
  double factor_of_safety = 0.0, critical_acceleration = 0.0, a_max = 0.0;
  NewmarkResult newmark;                      ///< the record as given (positive drives downslope)
  NewmarkResult newmark_reversed;             ///< the record reversed
  std::optional<JibsonEstimate> jibson;       ///< absent where a_c >= a_max (no sliding)
  std::string departure;                      ///< where and why the FEM departs from Newmark
};

struct FieldResult {
  FieldScene scene;
  rheology::VibrationLawParameters law;
  std::string law_origin;
  GroundMotionInput motion;
  std::vector<ColumnRow> column;
  DepthIntervals dijksman, melosh, vibrheo;
  DepthUncertainty uncertainty;
  FemResponse fem;
  std::optional<SlopeComparison> slope;
  /// The temperature law's verdict (temperature_verdict.hpp), when the scene asks for it.
  std::optional<TemperatureVerdict> temperature;
  std::vector<std::string> active;            ///< which parts of the model ran, and why
  std::vector<std::string> envelope_notes;    ///< the column's groups outside the law's calibrated envelope
  std::vector<std::string> warnings;
  double wall_s = 0.0;
};

/// Progress and notes (stage names) while the scenario runs.
using FieldProgress = std::function<void(const std::string&)>;

/// Runs the scenario end to end.
FieldResult run_field_scenario(const FieldScene& scene, const FieldProgress& progress = {});

}  // namespace vibrheo::scenario

#pragma once
/// \file newmark.hpp
/// Newmark's (1965) rigid sliding block: the permanent downslope displacement of a slope under a ground
/// acceleration record, the classic estimate the FEM response of a seismic slope is compared with.
///
/// The block rests on the slope until the ground acceleration a(t) (slope-parallel, positive where it drives
/// the block downslope) exceeds the critical acceleration a_c; it then slides downslope only, its velocity
/// relative to the ground obeying dv/dt = a(t) - a_c, until v returns to 0 (Jibson 2007, Eng. Geol. 91, 209;
/// docs/scenarios.md). With a(t) linear between the record's samples the integration is exact: v is piecewise
/// quadratic and the displacement piecewise cubic, and the start and stop times are roots found in closed form.

#include <cstddef>
#include <string>
#include <vector>

#include "vibrheo/scenario/acceleration_record.hpp"

namespace vibrheo::scenario {

/// Newmark's critical acceleration a_c = (FS - 1) g sin(theta) [m/s^2] (theta [rad]; Newmark 1965, Jibson
/// 2007, with the thrust angle of the sliding mass taken as the slope angle of the infinite slope).
/// Throws rheology::InputError ("FS", "theta") unless FS > 1 (a slope with FS <= 1 fails without shaking) and
/// 0 < theta < pi/2.
double critical_acceleration(double factor_of_safety, double slope_angle, double g = standard_gravity);

/// An infinite slope with a planar slip surface at vertical depth z, dry or with pore pressure u on it.
struct InfiniteSlope {
  double angle = 0.0;                 ///< theta [rad], in (0, pi/2)
  double depth = 1.0;                 ///< z, measured vertically [m], > 0
  double density = 2000.0;            ///< bulk density of the sliding layer [kg/m^3], > 0
  double friction_coefficient = 0.6;  ///< tan(phi') (or a granular mu_s), > 0
  double cohesion = 0.0;              ///< c' [Pa], >= 0
  double pore_pressure = 0.0;         ///< u on the slip surface [Pa], >= 0
  /// Throws rheology::InputError naming prefix + the field.
  void validate(const std::string& prefix = "slope.") const;
};

/// The static factor of safety of an infinite slope, resisting over driving shear stress on the slip surface:
///   FS = [c' + (rho g z cos^2 theta - u) tan phi'] / (rho g z sin theta cos theta).
double factor_of_safety(const InfiniteSlope& slope, double g = standard_gravity);

/// Which way of the record drives the block downslope.
enum class Polarity { as_recorded, reversed };

/// The sliding block's response.
struct NewmarkResult {
  double critical_acceleration = 0.0;  ///< a_c [m/s^2]
  /// Times [s]: the record's, plus, when the block still slides at the record's end, the time it stops
  /// (the ground at rest after the record: it decelerates at a_c).
  std::vector<double> t;
  std::vector<double> velocity;      ///< relative downslope velocity v >= 0 [m/s]
  std::vector<double> displacement;  ///< relative downslope displacement D [m], non-decreasing
  double final_displacement = 0.0;   ///< D at the end [m]
  double sliding_time = 0.0;         ///< total time with the block sliding [s]
  std::size_t sliding_episodes = 0;  ///< how many times it started to slide
};

/// Integrates the block for `record` (times strictly increasing, values finite; uniform steps not needed) and
/// a_c > 0; throws rheology::InputError naming `key` or "a_c".
NewmarkResult newmark_displacement(const AccelerationRecord& record, double critical_acceleration,
                                   Polarity polarity = Polarity::as_recorded, const std::string& key = "record");

}  // namespace vibrheo::scenario

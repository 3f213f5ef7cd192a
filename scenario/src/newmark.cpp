#include "vibrheo/scenario/newmark.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::scenario {

using rheology::InputError;

double critical_acceleration(double factor_of_safety, double slope_angle, double g) {
  if (!(std::isfinite(factor_of_safety) && factor_of_safety > 1.0))
    throw InputError("FS", "got " + rheology::format_number(factor_of_safety) +
                               "; allowed: > 1 (with FS <= 1 the slope fails without shaking, and Newmark's "
                               "sliding block does not apply)");
  rheology::require_in_interval("theta", slope_angle, 0.0, false, 0.5 * std::numbers::pi, false);
  rheology::require_positive("g", g, "m/s^2");
  // Newmark (1965): the block on a plane of angle theta starts to slide when the ground acceleration along the
  // plane overcomes the strength left over by gravity, a_c = (FS - 1) g sin(theta).
  return (factor_of_safety - 1.0) * g * std::sin(slope_angle);
}

void InfiniteSlope::validate(const std::string& prefix) const {
  rheology::require_in_interval(prefix + "angle", angle, 0.0, false, 0.5 * std::numbers::pi, false);
  rheology::require_positive(prefix + "depth", depth, "m");
  rheology::require_positive(prefix + "density", density, "kg/m^3");
  rheology::require_positive(prefix + "friction_coefficient", friction_coefficient);
  rheology::require_non_negative(prefix + "cohesion", cohesion, "Pa");
  rheology::require_non_negative(prefix + "pore_pressure", pore_pressure, "Pa");
}

double factor_of_safety(const InfiniteSlope& slope, double g) {
  slope.validate();
  rheology::require_positive("g", g, "m/s^2");
  // The weight of a column of vertical height z over a unit length of slip surface, rho g z cos(theta),
  // resolved normal and parallel to the surface: sigma_n = rho g z cos^2(theta), tau = rho g z sin cos.
  const double c = std::cos(slope.angle), s = std::sin(slope.angle);
  const double sigma_n = slope.density * g * slope.depth * c * c;
  const double tau = slope.density * g * slope.depth * s * c;
  if (slope.pore_pressure > sigma_n)
    throw InputError("slope.pore_pressure", "got " + rheology::format_number(slope.pore_pressure) +
                                                " Pa; allowed: at most the normal stress on the slip surface, " +
                                                rheology::format_short(sigma_n) + " Pa");
  // Mohr-Coulomb strength with the effective normal stress over the driving shear stress.
  return (slope.cohesion + (sigma_n - slope.pore_pressure) * slope.friction_coefficient) / tau;
}

namespace {

// The first tau in (0, L] at which v + r tau + (c/2) tau^2 falls to 0, for v >= 0; +infinity if none. (The block
// slides with relative velocity v, relative acceleration r, and r changing at the rate c within the step.)
double stop_time(double v, double r, double c, double L) {
  constexpr double none = std::numeric_limits<double>::infinity();
  if (v <= 0.0) return (r > 0.0 || (r == 0.0 && c > 0.0)) ? none : 0.0;
  double tau = none;
  if (c == 0.0) {
    if (r < 0.0) tau = -v / r;
  } else {
    const double discriminant = r * r - 2.0 * c * v;
    if (discriminant < 0.0) return none;  // c > 0: the parabola stays above 0
    // The two roots without cancellation: q = -(r + sign(r) sqrt(disc)) / 2, roots q / (c/2) and v / q.
    const double q = -0.5 * (r + std::copysign(std::sqrt(discriminant), r));
    for (double root : {2.0 * q / c, v / q})
      if (root > 0.0 && root < tau) tau = root;
  }
  return tau <= L ? tau : none;
}

}  // namespace

NewmarkResult newmark_displacement(const AccelerationRecord& record, double a_c, Polarity polarity,
                                   const std::string& key) {
  record.validate(key, /*require_uniform=*/false);
  rheology::require_positive("a_c", a_c, "m/s^2");
  const double sign = polarity == Polarity::reversed ? -1.0 : 1.0;
  const std::size_t n = record.size();
  NewmarkResult result;
  result.critical_acceleration = a_c;
  result.t = record.t;
  result.velocity.assign(n, 0.0);
  result.displacement.assign(n, 0.0);
  bool sliding = false;
  double v = 0.0, D = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    // Over the step of length h the relative acceleration r(s) = a(s) - a_c is linear, r' = c. While sliding:
    //   v(s + tau) = v + r tau + c tau^2 / 2,   D(s + tau) = D + v tau + r tau^2 / 2 + c tau^3 / 6.
    // The step is walked in pieces cut where the block starts (r rises through 0) or stops (v falls to 0).
    const double h = record.t[k] - record.t[k - 1];
    const double r_end = sign * record.a[k] - a_c;
    double r = sign * record.a[k - 1] - a_c;
    const double c = (r_end - r) / h;
    double s = 0.0;
    while (s < h) {
      if (!sliding) {
        if (r > 0.0) {
          sliding = true;
        } else if (r_end > 0.0) {
          s += -r / c;  // r rises through 0 (c > 0): the block starts there
          r = 0.0;
          sliding = true;
        } else {
          break;  // at rest for the rest of the step
        }
        v = 0.0;
        ++result.sliding_episodes;
        if (s >= h) break;
      }
      const double L = h - s;
      const double tau = stop_time(v, r, c, L);
      if (tau <= L) {
        D += tau * (v + tau * (r / 2.0 + tau * c / 6.0));
        result.sliding_time += tau;
        s += tau;
        r += c * tau;
        v = 0.0;
        sliding = false;
      } else {
        D += L * (v + L * (r / 2.0 + L * c / 6.0));
        v = std::max(0.0, v + L * (r + L * c / 2.0));
        result.sliding_time += L;
        s = h;
      }
    }
    result.velocity[k] = sliding ? v : 0.0;
    result.displacement[k] = D;
  }
  if (sliding && v > 0.0) {
    // After the record the ground is at rest: r = -a_c, and the block stops after v / a_c, sliding v^2 / (2 a_c).
    const double tau = v / a_c;
    D += 0.5 * v * tau;
    result.sliding_time += tau;
    result.t.push_back(record.t.back() + tau);
    result.velocity.push_back(0.0);
    result.displacement.push_back(D);
  }
  result.final_displacement = D;
  return result;
}

}  // namespace vibrheo::scenario

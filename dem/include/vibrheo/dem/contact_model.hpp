#pragma once
/// \file contact_model.hpp
/// Grain-grain contact models, composed from a normal, a damping and a tangential
/// part chosen by name (LAMMPS GRANULAR style: each part lives in its own file
/// under dem/src/contact/, which declares its name, checks and derived quantities,
/// and is listed once in dem/src/contact/registry.hpp).  The composition is resolved
/// once, here, into a compiled kernel: no per-contact dispatch.
///
///   normal:     "linear" (k_n = E d_mean)  | "hertz" (Y* = E / (2 (1 - nu^2)))
///   damping:    "mean_pair" (gamma_n fixed for the mean pair, as LAMMPS gran/hooke)
///             | "per_pair"  (exact e_n for every pair)
///   tangential: "none" | "cundall_strack" (spring-slider with history, Coulomb limit mu_g)

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vibrheo/dem/neighbor_list.hpp"
#include "vibrheo/dem/particles.hpp"

namespace vibrheo::dem {

struct ContactModelSpec {
  std::string normal = "linear";
  std::string damping = "mean_pair";
  std::string tangential = "none";
  double E = 0.0;            ///< grain modulus (linear: k_n = E d_mean)
  double e_n = 0.5;          ///< normal restitution coefficient, (0, 1]
  double d_mean = 1.0;       ///< mean grain diameter
  double m_mean = 0.0;       ///< mass of a grain of diameter d_mean (mean pair: m_eff = m_mean / 2)
  double poisson = 0.0;      ///< Hertz only
  double mu_g = 0.0;         ///< Coulomb friction coefficient (cundall_strack)
  double kt_over_kn = 2.0 / 7.0;      ///< tangential / normal stiffness (cundall_strack)
  double eta_t_over_eta_n = 0.5;      ///< tangential / normal damping (cundall_strack)
  bool limit_damping = false;         ///< clip the normal force at 0 (no attraction before separation)

  /// Throws std::invalid_argument naming the field ("contact.normal", "contact.e_n", ...).
  void validate() const;
};

/// Per-call counts from the force computation.
struct ContactStats {
  std::size_t contacts = 0;             ///< pairs in contact
  std::size_t free_free_contacts = 0;   ///< of which both grains are free
  double max_overlap = 0.0;             ///< largest delta
  std::size_t max_overlap_particle = 0; ///< i of that pair
};

/// Scratch space of a force pass (contact compaction buffers), kept between calls so that the
/// force loop never allocates.
struct ContactWorkspace {
  std::vector<std::uint64_t> ij;                 ///< i | j << 32 of each contact
  std::vector<std::uint32_t> entry;              ///< its index in the neighbour list (for its history)
  std::vector<double> dx, dy, dz, r2, rs;        ///< its geometry
  std::vector<double> gx, gy, gz, delta;         ///< its force on i and overlap
  std::vector<double> friction;                  ///< per contact: n x F_t, r_i, r_j and the new spring
  void reserve(std::size_t n);
};

/// What one force pass reads and writes: the rows [row_begin, row_end) of the half list.
struct ForcePass {
  const ParticleSystem* particles = nullptr;
  const double* pos4 = nullptr;  ///< packed (x, y, z, radius) per particle
  const double* vel4 = nullptr;  ///< packed (vx, vy, vz, contact 1/m): the velocities the dashpots see
  const double* spin4 = nullptr; ///< packed (wx, wy, wz, radius) (rotation only)
  double Lx = 0.0, Ly = 0.0;     ///< periodic box
  NeighborList* list = nullptr;
  double dt = 0.0;
  std::size_t row_begin = 0, row_end = 0;
  double* fx = nullptr;  ///< force accumulators indexed by particle, zeroed by the caller
  double* fy = nullptr;
  double* fz = nullptr;
  double* tx = nullptr;  ///< torque accumulators (rotation only)
  double* ty = nullptr;
  double* tz = nullptr;
  ContactWorkspace* workspace = nullptr;
};

/// Collision time and stable step for the stiffest and lightest pair.
struct TimeScales {
  double collision_time = 0.0;
  double stability_limit = 0.0;
};

class ContactModel {
public:
  virtual ~ContactModel() = default;
  /// e.g. "linear + mean_pair + none".
  virtual std::string description() const = 0;
  virtual bool needs_rotation() const = 0;
  /// Doubles of per-pair history (0 or 3).
  virtual int history_width() const = 0;
  /// Adds the contact forces (and torques) of the pass's rows to its accumulators; `stats` covers those rows.
  virtual void compute(const ForcePass& pass, ContactStats& stats) const = 0;
  /// Collision time of the lightest pair (m_eff_min, R_star_min) at impact speed v_ref (Hertz only).
  virtual TimeScales time_scales(double m_eff_min, double R_star_min, double v_ref) const = 0;
  /// The per-mass gamma_n of the mean pair (mean_pair damping), 0 otherwise.
  virtual double mean_pair_gamma_n() const = 0;
  /// k_n (linear) or Y* (Hertz).
  virtual double stiffness_parameter() const = 0;
};

/// Builds the compiled kernel for the named parts; throws std::invalid_argument for unknown names
/// or an impossible composition (e.g. mean_pair damping with Hertz).
std::unique_ptr<ContactModel> make_contact_model(const ContactModelSpec& spec);

/// The SIMD instruction set the force kernel runs with on this CPU (chosen at run time: "AVX3" is
/// AVX-512, then "AVX2", "SSE4", and portable code for any other CPU).
std::string simd_instruction_set();
/// The instruction sets compiled in that this CPU can run, best first.
std::vector<std::string> simd_instruction_sets();
/// Runs the kernels with the named one ("" = the best): for tests of the portable paths.
void use_simd_instruction_set(const std::string& name);

/// The names accepted for each part.
std::vector<std::string> normal_model_names();
std::vector<std::string> damping_model_names();
std::vector<std::string> tangential_model_names();
/// The damping model a normal model takes when none is named ("" for an unknown normal model).
std::string default_damping(const std::string& normal);
/// The damping model a configuration means: `damping`, or the normal model's default when it is empty.
std::string damping_or_default(const std::string& normal, const std::string& damping);
/// Throws std::invalid_argument "FIELD: got "VALUE"; allowed: "a", "b"" unless `value` is one of `allowed`.
void require_contact_part(const std::string& field, const std::string& value, const std::vector<std::string>& allowed);

}  // namespace vibrheo::dem

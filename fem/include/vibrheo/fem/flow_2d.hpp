#pragma once
/// \file flow_2d.hpp
/// Steady incompressible mu(I) flow in a plane cross-section: a periodic strip (a chute, or plane shear
/// under a wall traction) or a slope cross-section (generated, or read from a Gmsh file). One class in the
/// deal.II tutorial layout; Taylor-Hood elements Q_k^2 x Q_(k-1), Picard iterations then Newton with the
/// analytic Jacobian (which carries d eta/d p), a parallel::distributed::Triangulation with PETSc vectors
/// and the MUMPS direct solver, so the same code runs serially and under `mpirun` with the same answer,
/// and Kelly-indicator adaptive refinement toward shear bands and yield surfaces.
///
///   -div(2 eta(|gamma_dot|, p) D(u)) + grad p = phi rho_s g,   div u = 0,
///   eta = mu(I, Gamma, f_tilde, A_tilde, p_tilde, e_n) p / |gamma_dot|,   |gamma_dot| = sqrt(2 D:D),
///
/// With the temperature law (rheology/temperature_law.hpp) the granular temperature Theta is a third field, on the
/// velocity's elements, with mu = mu(I, Theta, p_tilde) and -ell^2 lap Theta + Theta = Theta_b(I, A, f), Theta = Theta_b
/// + Theta_w on the base (weakly, Nitsche), d Theta/dn = 0 elsewhere; solved with (u, p) in one Newton system.
///
/// x runs downslope along the strip (gravity tilted by the angle), y up from the base. Boundary ids (also
/// those a Gmsh file's physical lines must carry): 1 = no-slip base (the shaking source), 2 = traction
/// (free surface, or the top's normal and shear stress), 3 = free slip (u.n = 0), 4 and 5 = the strip's
/// periodic pair.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vibrheo/fem/granular_rheology.hpp"

namespace vibrheo::fem {

enum class Flow2DGeometry { strip, slope, mesh_file };

struct Flow2DScene {
  Flow2DGeometry geometry = Flow2DGeometry::strip;
  // strip
  double length = 0.05;     ///< period in x [m]
  double thickness = 0.05;  ///< h [m]
  double angle = 0.0;       ///< incline of the strip [rad] (gravity tilted in the strip's frame)
  double sigma_top = 0.0;   ///< normal stress on the traction boundary [Pa]
  double top_shear = 0.0;   ///< shear stress on the strip's top, along +x [Pa]
  // slope: base [0, base_width] at y = 0, crest [0, crest_width] at y = height, the face between them;
  // x = 0 is a symmetry line (free slip)
  double height = 0.1;
  double base_width = 0.4;
  double crest_width = 0.1;
  std::string mesh_file;    ///< Gmsh .msh (geometry mesh_file)
  double gravity = 9.81;
  GrainMaterial material;
  GroundMotion shaking;     ///< source at the base, distance = height above the lowest point; steady: shaken if on at t = 0
  // numerics
  unsigned int degree = 2;  ///< velocity degree (pressure degree - 1)
  unsigned int cells_x = 4, cells_y = 8;
  double grading = 1.0;     ///< strip: cells graded toward the top as y = h (1 - (1 - s)^grading)
  unsigned int refinement_cycles = 0;  ///< adaptive cycles after the first solve
  double refine_fraction = 0.3;        ///< of the cells, by the Kelly indicator of the velocity
  Regularisation regularisation;
  double newton_tolerance = 1e-9;      ///< on the residual, relative to the body-force load
  unsigned int max_newton_iterations = 50;
  unsigned int max_picard_iterations = 30;
  double picard_switch = 1e-2;         ///< relative update below which Picard hands over to Newton
  /// Solve once more on the last mesh refined everywhere: the change estimates the error (the finer
  /// solution is returned; over 10 % the run fails as "mesh far too coarse", over 1 % it warns).
  bool resolution_check = true;
  void validate() const;
  /// Density of the bulk, phi rho_s.
  double bulk_density() const { return material.phi * material.rho_s; }
  /// A pressure scale: the base lithostatic pressure (plus sigma_top).
  double pressure_scale() const;
};

/// One refinement cycle's numbers.
struct Flow2DCycle {
  unsigned int cells = 0;
  std::size_t dofs = 0;
  unsigned int picard_iterations = 0, newton_iterations = 0;
  double l2_error = -1.0;  ///< against the scene's reference when it has one (-1: none)
  bool check = false;      ///< the resolution check's cycle
  double wall_s = 0.0;
};

struct Flow2DResult {
  bool converged = false;
  std::string diagnosis;
  unsigned int newton_iterations = 0, picard_iterations = 0;  ///< totals over cycles and continuation
  double wall_s = 0.0;
  std::size_t n_dofs = 0;
  unsigned int n_cells = 0;
  unsigned int ranks = 1;
  double surface_velocity = 0.0;   ///< mean u_x on the traction boundary [m/s]
  double flux = 0.0;               ///< strip: int u_x dy averaged over x [m^2/s]
  double max_speed = 0.0;          ///< [m/s]
  double effective_friction = 0.0; ///< |tangential| / normal force on the base
  double ill_posed_fraction = 0.0; ///< area fraction where Barker's indicator C >= 0
  double ill_posed_flowing_fraction = 0.0;  ///< the same, counting only flowing points (I > 1e-6)
  /// ||u_h - u_(h/2)|| / ||u_(h/2)|| of the resolution check (0 without it).
  double resolution_estimate = 0.0;
  std::vector<Flow2DCycle> cycles;
  std::vector<std::string> active;  ///< what was switched on, why, and warnings
};

class Flow2D {
public:
  /// The solver on MPI_COMM_WORLD (MPI must be initialised: see MpiSession).
  Flow2D(const Flow2DScene& scene, const rheology::VibrationLaw& law);
  /// The flow with the temperature law (numerics.regularisation barker_gray refused).
  Flow2D(const Flow2DScene& scene, const rheology::TemperatureLaw& law);
  ~Flow2D();
  /// A reference velocity u_x(y) for the strip (e.g. Bagnold's): each cycle then reports its L2 error.
  void set_reference(std::function<double(double)> u_x_of_y);
  Flow2DResult run();
  /// Relative L2 error of the velocity against (u_x(y), 0), over the whole domain (collective).
  double relative_l2_error(const std::function<double(double)>& u_x_of_y) const;
  /// Relative L2 error of Theta against Theta(y), over the whole domain (temperature law only; collective).
  double relative_temperature_l2_error(const std::function<double(double)>& Theta_of_y) const;
  /// Writes DIR/solution_NN.pvtu (+ one VTU per rank) of the last solution and, for the strip, rank 0 writes
  /// DIR/profile.csv (u_x averaged over x in bins of y); collective; returns the files written (rank 0).
  std::vector<std::string> write_outputs(const std::string& dir) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// MPI (and PETSc) for the process's lifetime: construct once in main-like code before any Flow2D.
class MpiSession {
public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  static unsigned int rank();
  static unsigned int size();

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vibrheo::fem

#include "vibrheo/fem/flow_2d.hpp"

#include "newton_line_search.hpp"

#include <deal.II/base/function.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/grid_refinement.h>
#include <deal.II/distributed/solution_transfer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vibrheo/fem/solver_messages.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::fem {

using namespace dealii;
using rheology::InputError;

namespace boundary {
constexpr types::boundary_id base = 1, traction = 2, free_slip = 3, periodic_left = 4, periodic_right = 5;
}

void Flow2DScene::validate() const {
  if (geometry == Flow2DGeometry::strip) {
    rheology::require_positive("geometry.length", length, "m");
    rheology::require_positive("geometry.thickness", thickness, "m");
    rheology::require_in_interval("geometry.angle_deg", angle * 180.0 / M_PI, 0.0, true, 60.0, true);
    rheology::require_non_negative("loading.top_shear", top_shear, "Pa");
  } else if (geometry == Flow2DGeometry::slope) {
    rheology::require_positive("geometry.height", height, "m");
    rheology::require_positive("geometry.base_width", base_width, "m");
    rheology::require_in_interval("geometry.crest_width", crest_width, 0.0, false, base_width, false);
  } else if (mesh_file.empty() || !std::filesystem::exists(mesh_file)) {
    throw InputError("geometry.file", "cannot read the Gmsh file '" + mesh_file + "'");
  }
  rheology::require_non_negative("loading.sigma_top", sigma_top, "Pa");
  rheology::require_non_negative("loading.gravity", gravity, "m/s^2");
  if (sigma_top <= 0.0 && gravity <= 0.0)
    throw InputError("loading.sigma_top", "the flow has no pressure anywhere: give sigma_top > 0 or gravity");
  material.validate();
  shaking.validate();
  if (degree < 2 || degree > 4)
    throw InputError("numerics.degree", "got " + std::to_string(degree) +
                                            "; allowed: 2 - 4 (Taylor-Hood Q_k x Q_(k-1) needs k >= 2)");
  if (cells_x < 1 || cells_x > 4096) throw InputError("numerics.cells_x", "got " + std::to_string(cells_x) + "; allowed: 1 - 4096");
  if (cells_y < 1 || cells_y > 4096) throw InputError("numerics.cells_y", "got " + std::to_string(cells_y) + "; allowed: 1 - 4096");
  rheology::require_in_interval("numerics.grading", grading, 1.0, true, 4.0, true);
  if (refinement_cycles > 10)
    throw InputError("numerics.refinement_cycles", "got " + std::to_string(refinement_cycles) + "; allowed: 0 - 10");
  rheology::require_in_interval("numerics.refine_fraction", refine_fraction, 0.0, false, 1.0, true);
  regularisation.validate();
  rheology::require_in_interval("numerics.newton_tolerance", newton_tolerance, 0.0, false, 1e-2, true);
  rheology::require_in_interval("numerics.picard_switch", picard_switch, 0.0, false, 1.0, true);
}

double Flow2DScene::pressure_scale() const {
  const double depth = geometry == Flow2DGeometry::strip ? thickness * std::cos(angle) : height;
  return sigma_top + bulk_density() * gravity * depth;
}

// ------------------------------------------------------------------------------------------------ MPI
struct MpiSession::Impl {
  int argc = 1;
  char name[8] = "vibrheo";
  char* argv_storage[2] = {name, nullptr};
  char** argv = argv_storage;
  std::unique_ptr<Utilities::MPI::MPI_InitFinalize> init;
};

MpiSession::MpiSession() : impl_(std::make_unique<Impl>()) {
  impl_->init = std::make_unique<Utilities::MPI::MPI_InitFinalize>(impl_->argc, impl_->argv, 1);
}
MpiSession::~MpiSession() = default;
unsigned int MpiSession::rank() { return Utilities::MPI::this_mpi_process(MPI_COMM_WORLD); }
unsigned int MpiSession::size() { return Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD); }

// ------------------------------------------------------------------------------------------------ solver
namespace {

// The law's fields at every output point (DataOut evaluates it on each patch, as in deal.II's step-29 and
// step-32): I, mu, |gamma_dot| = sqrt(2 D:D), Barker's C(I) and mu_s/mu_s0, from the velocity gradient and the
// pressure there, the law evaluated as the assembly evaluates it.
template <int dim>
class LawFields : public DataPostprocessor<dim> {
public:
  LawFields(const GranularRheology& rheology, std::function<double(const Point<dim>&)> amplitude, double frequency)
      : rheology_(rheology), amplitude_(std::move(amplitude)), frequency_(frequency) {}
  // With the temperature law the solution's last component is Theta.

  void evaluate_vector_field(const DataPostprocessorInputs::Vector<dim>& in,
                             std::vector<Vector<double>>& out) const override {
    for (unsigned int q = 0; q < in.solution_values.size(); ++q) {
      SymmetricTensor<2, dim> D;  // the velocity's symmetric gradient
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = i; j < dim; ++j) D[i][j] = 0.5 * (in.solution_gradients[q][i][j] + in.solution_gradients[q][j][i]);
      const double g = std::sqrt(2.0 * (D * D));
      const double Theta = rheology_.has_temperature() ? in.solution_values[q][dim + 1] : 0.0;
      const auto v = rheology_.viscosity(g, in.solution_values[q][dim], amplitude_(in.evaluation_points[q]), frequency_, Theta);
      out[q](0) = v.I;
      out[q](1) = v.mu;
      out[q](2) = g;
      out[q](3) = v.well_posedness;
      out[q](4) = v.mu_s_ratio;
    }
  }
  std::vector<std::string> get_names() const override {
    return {"I", "mu", "gamma_dot", "well_posedness_C", "mu_s_over_mu_s0"};
  }
  UpdateFlags get_needed_update_flags() const override {
    return update_values | update_gradients | update_quadrature_points;
  }

private:
  const GranularRheology& rheology_;
  std::function<double(const Point<dim>&)> amplitude_;
  double frequency_;
};

// The steady solver, in the layout of deal.II's tutorial programs (step-22 for Taylor-Hood Stokes, step-57
// for Newton on a nonlinear flow, step-40 for the distributed mesh).
//
// With the temperature law the granular temperature Theta is a third field on the velocity's elements (Q_k), solved
// with (u, p) in one Newton system (docs/theory.md, "The temperature field in the FEM"):
//   -ell^2 lap Theta + Theta = Theta_b(|gamma_dot|, p, A, f)  in the domain,   Theta = Theta_b + Theta_w on the base,
//   d Theta/dn = 0 elsewhere (an insulating free surface, wall or symmetry line).
// The base value moves with the solution (|gamma_dot| and p there), so it is imposed weakly, by Nitsche's method
// (symmetric, penalty 10 k^2 ell^2 / h), whose face integrals see the flow at their own quadrature points.
template <int dim>
class SteadyGranularFlow {
public:
  template <class Law>
  SteadyGranularFlow(const Flow2DScene& s, const Law& l)
      : scene(s),
        mu_s0(l.parameters().mu_s0),
        rheology(l, s.material, s.regularisation),
        mpi_communicator(MPI_COMM_WORLD),
        triangulation(mpi_communicator, typename Triangulation<dim>::MeshSmoothing(
                                            Triangulation<dim>::smoothing_on_refinement |
                                            Triangulation<dim>::smoothing_on_coarsening)),
        fe_velocity(s.degree),
        fe_pressure(s.degree - 1),
        fe(base_elements(rheology.has_temperature()), multiplicities(rheology.has_temperature())),
        dof_handler(triangulation),
        thermal(rheology.has_temperature()),
        velocities(0),
        pressure(dim),
        temperature(dim + 1) {
    rheology.set_pressure_floor(1e-9 * scene.pressure_scale());
    // Gravity: in the strip's frame x is downslope; a slope cross-section has gravity straight down.
    const double theta = scene.geometry == Flow2DGeometry::strip ? scene.angle : 0.0;
    gravity[0] = scene.gravity * std::sin(theta);
    gravity[1] = -scene.gravity * std::cos(theta);
    const double depth = scene.geometry == Flow2DGeometry::strip ? scene.thickness : scene.height;
    temperature_row_scale = scene.pressure_scale() / (depth > 0.0 ? depth : 1.0);
  }

  Flow2DResult run();
  double relative_l2_error(const std::function<double(double)>& u_x_of_y) const;
  /// Relative L2 error of Theta against Theta(y) (thermal flows).
  double relative_temperature_l2_error(const std::function<double(double)>& Theta_of_y) const;
  double velocity_difference(const PETScWrappers::MPI::Vector& other) const;
  double velocity_l2_norm(const PETScWrappers::MPI::Vector& u, const Function<dim>& exact,
                          unsigned int quadrature_degree) const;
  std::vector<std::string> write_outputs(const std::string& dir) const;
  std::function<double(double)> reference;

private:
  void make_grid();
  void setup_system();
  // Assembles the residual R(u, p) (returned in system_rhs as -R, constrained rows zeroed) and, when
  // `matrix`, the matrix: the Picard (frozen-viscosity) operator or Newton's Jacobian. Returns false if
  // the law gave a non-finite value anywhere (on any rank).
  // `load`: the residual at rest without the temperature's rows (the load the tolerance is relative to: at rest p = 0,
  // where the vibration's groups, ~1/p, and so the temperature's sources diverge).
  enum class Operator { none, load, stokes, picard, newton };
  bool assemble(const PETScWrappers::MPI::Vector& ghosted, Operator op);
  double residual_norm(const PETScWrappers::MPI::Vector& owned);
  void solve_linear();
  // The nonlinear solve, step-57's newton_iteration with Picard iterations before it and as its fallback:
  // continuation in the regularisation (solve_nonlinear), each stage solved to the tolerance (solve_stage) by
  // Picard steps (picard_iteration) and then Newton steps along newton_update (line_search).
  bool solve_nonlinear(Flow2DCycle& cycle, Flow2DResult& result);
  bool solve_stages(const std::vector<Regularisation>& stages, Flow2DCycle& cycle, Flow2DResult& result);
  bool solve_stage(const Regularisation& stage, Flow2DCycle& cycle, Flow2DResult& result);
  void picard_iteration();
  double line_search(double norm);
  void refine_mesh(bool globally = false);
  void evaluate(Flow2DResult& result) const;

  double local_amplitude(const Point<dim>& x) const {
    return scene.shaking.amplitude_at(0.0, std::max(0.0, x[1] - y_min));
  }
  std::vector<const FiniteElement<dim>*> base_elements(bool with_temperature) const {
    if (with_temperature) return {&fe_velocity, &fe_pressure, &fe_velocity};
    return {&fe_velocity, &fe_pressure};
  }
  static std::vector<unsigned int> multiplicities(bool with_temperature) {
    if (with_temperature) return {static_cast<unsigned int>(dim), 1u, 1u};
    return {static_cast<unsigned int>(dim), 1u};
  }
  // The temperature terms of one base face (Nitsche), added to the cell's -R and matrix.
  void assemble_temperature_base(const typename DoFHandler<dim>::active_cell_iterator& cell, unsigned int face_no,
                                 const PETScWrappers::MPI::Vector& ghosted, Operator op, FEFaceValues<dim>& face_values,
                                 Vector<double>& cell_rhs, FullMatrix<double>& cell_matrix) const;

  const Flow2DScene& scene;
  double mu_s0;  // the law's static friction (the initial Stokes solve's viscosity scale)
  GranularRheology rheology;
  MPI_Comm mpi_communicator;
  parallel::distributed::Triangulation<dim> triangulation;
  FE_Q<dim> fe_velocity, fe_pressure;
  FESystem<dim> fe;
  DoFHandler<dim> dof_handler;
  bool thermal = false;
  const FEValuesExtractors::Vector velocities;
  const FEValuesExtractors::Scalar pressure;
  const FEValuesExtractors::Scalar temperature;  // thermal only
  // The temperature rows are multiplied by this (pressure_scale / depth), so that one tolerance on the residual
  // weighs both equations alike.
  double temperature_row_scale = 1.0;
  Tensor<1, dim> gravity;
  double y_min = 0.0;

  IndexSet locally_owned_dofs, locally_relevant_dofs;
  AffineConstraints<double> constraints;
  PETScWrappers::MPI::SparseMatrix system_matrix;
  PETScWrappers::MPI::Vector system_rhs, solution, newton_update;  // owned
  PETScWrappers::MPI::Vector trial;                                 // owned: a line-search trial
  PETScWrappers::MPI::Vector ghosted_solution;                      // owned + relevant
  double load_norm = 1.0;
  double tolerance = 0.0;  // on the residual norm: newton_tolerance of the load
  bool first_cycle = true;
  bool non_finite = false;
};

template <int dim>
void SteadyGranularFlow<dim>::make_grid() {
  const auto& s = scene;
  if (s.geometry == Flow2DGeometry::strip) {
    // The strip [0, L] x [0, h], cells graded toward the free surface, x periodic.
    GridGenerator::subdivided_hyper_rectangle(triangulation, {s.cells_x, s.cells_y}, Point<dim>(0.0, 0.0),
                                              Point<dim>(s.length, s.thickness), true);
    const double h = s.thickness, q = s.grading;
    GridTools::transform(
        [h, q](const Point<dim>& p) {
          const double eta = std::clamp(p[1] / h, 0.0, 1.0);
          return Point<dim>(p[0], h * (1.0 - std::pow(1.0 - eta, q)));
        },
        triangulation);
    // colorize: 0 = x min, 1 = x max, 2 = y min, 3 = y max.
    for (const auto& cell : triangulation.active_cell_iterators())
      for (const auto& face : cell->face_iterators())
        if (face->at_boundary()) {
          const auto id = face->boundary_id();
          face->set_boundary_id(id == 0   ? boundary::periodic_left
                                : id == 1 ? boundary::periodic_right
                                : id == 2 ? boundary::base
                                          : boundary::traction);
        }
    std::vector<GridTools::PeriodicFacePair<typename parallel::distributed::Triangulation<dim>::cell_iterator>> pairs;
    GridTools::collect_periodic_faces(triangulation, boundary::periodic_left, boundary::periodic_right, 0, pairs);
    triangulation.add_periodicity(pairs);
  } else if (s.geometry == Flow2DGeometry::slope) {
    // The unit square mapped onto the cross-section: y = H eta, x = xi (W_base + (W_crest - W_base) eta).
    GridGenerator::subdivided_hyper_rectangle(triangulation, {s.cells_x, s.cells_y}, Point<dim>(0.0, 0.0),
                                              Point<dim>(1.0, 1.0), true);
    const double H = s.height, Wb = s.base_width, Wc = s.crest_width;
    GridTools::transform(
        [H, Wb, Wc](const Point<dim>& p) { return Point<dim>(p[0] * (Wb + (Wc - Wb) * p[1]), H * p[1]); },
        triangulation);
    for (const auto& cell : triangulation.active_cell_iterators())
      for (const auto& face : cell->face_iterators())
        if (face->at_boundary()) {
          const auto id = face->boundary_id();
          face->set_boundary_id(id == 0 ? boundary::free_slip : id == 2 ? boundary::base : boundary::traction);
        }
  } else {
    GridIn<dim> grid_in;
    grid_in.attach_triangulation(triangulation);
    rheology::require_readable_file("geometry.file", s.mesh_file, "Gmsh mesh file (.msh)");
    std::ifstream in(s.mesh_file);
    try {
      grid_in.read_msh(in);
    } catch (const std::exception& e) {
      throw InputError("geometry.file", "cannot read the Gmsh file '" + s.mesh_file + "': " + one_line_message(e));
    }
    bool has_base = false;
    for (const auto& cell : triangulation.active_cell_iterators())
      for (const auto& face : cell->face_iterators())
        if (face->at_boundary()) {
          const auto id = face->boundary_id();
          if (id != boundary::base && id != boundary::traction && id != boundary::free_slip)
            throw InputError("geometry.file", "'" + s.mesh_file + "' has boundary id " + std::to_string(id) +
                                                  "; allowed: 1 (no-slip base), 2 (traction), 3 (free slip)");
          has_base = has_base || id == boundary::base;
        }
    if (!has_base)
      throw InputError("geometry.file", "'" + s.mesh_file + "' has no no-slip base (boundary id 1): the flow would be "
                                        "free to translate");
  }
  y_min = std::numeric_limits<double>::infinity();
  for (const auto& v : triangulation.get_vertices()) y_min = std::min(y_min, v[1]);
}

template <int dim>
void SteadyGranularFlow<dim>::setup_system() {
  // (No component-wise renumbering: across ranks it would split each rank's dofs into two ranges, and
  // PETSc's vectors need one contiguous range per rank; MUMPS does its own ordering.)
  dof_handler.distribute_dofs(fe);
  locally_owned_dofs = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);

  // Constraints: hanging nodes, the strip's periodicity, no slip on the base, u.n = 0 on free-slip lines.
  // All Dirichlet values are zero, so the same constraints hold for the solution and for each update.
  constraints.clear();
  constraints.reinit(locally_relevant_dofs);
  DoFTools::make_hanging_node_constraints(dof_handler, constraints);
  if (scene.geometry == Flow2DGeometry::strip)
    DoFTools::make_periodicity_constraints(dof_handler, boundary::periodic_left, boundary::periodic_right, 0,
                                           constraints);
  VectorTools::interpolate_boundary_values(dof_handler, boundary::base, Functions::ZeroFunction<dim>(fe.n_components()),
                                           constraints, fe.component_mask(velocities));
  VectorTools::compute_no_normal_flux_constraints(dof_handler, 0, {boundary::free_slip}, constraints);
  constraints.close();

  DynamicSparsityPattern dsp(locally_relevant_dofs);
  DoFTools::make_sparsity_pattern(dof_handler, dsp, constraints, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_dofs, mpi_communicator, locally_relevant_dofs);
  system_matrix.reinit(locally_owned_dofs, locally_owned_dofs, dsp, mpi_communicator);
  system_rhs.reinit(locally_owned_dofs, mpi_communicator);
  newton_update.reinit(locally_owned_dofs, mpi_communicator);
  if (solution.size() != dof_handler.n_dofs()) solution.reinit(locally_owned_dofs, mpi_communicator);
  ghosted_solution.reinit(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
}

// The weak form, with test functions (v, q):
//   R_v = int 2 eta D(u):D(v) - p div v - phi rho_s g.v dx - int_traction t.v ds,   R_q = -int q div u dx.
// Newton's Jacobian in the direction (du, dp), with |gamma_dot| = sqrt(2 D:D), d|gamma_dot| = 2 D(u):D(du)/|gamma_dot|:
//   int 2 eta D(du):D(v) + 4 (eta_g / |gamma_dot|) (D(u):D(du)) (D(u):D(v)) + 2 eta_p dp D(u):D(v)
//       - dp div v - q div du dx.
// Picard keeps only the first term (eta frozen at the current state); the initial Stokes solve uses a
// constant viscosity eta_0 instead of eta. The matrix is unsymmetric (the eta_p column).
template <int dim>
bool SteadyGranularFlow<dim>::assemble(const PETScWrappers::MPI::Vector& ghosted, Operator op) {
  const bool with_matrix = op != Operator::none && op != Operator::load;
  // The temperature's rows; the initial Stokes solve (at p = 0) starts them cold, without sources.
  const bool temperature_rows = thermal && op != Operator::load, sources = op != Operator::stokes;
  if (with_matrix) system_matrix = 0.0;
  system_rhs = 0.0;
  const QGauss<dim> quadrature(scene.degree + 1);
  const QGauss<dim - 1> face_quadrature(scene.degree + 1);
  FEValues<dim> fe_values(fe, quadrature, update_values | update_gradients | update_quadrature_points | update_JxW_values);
  FEFaceValues<dim> fe_face_values(fe, face_quadrature, update_values | update_normal_vectors | update_JxW_values);
  FEFaceValues<dim> base_face_values(fe, face_quadrature,
                                     update_values | update_gradients | update_normal_vectors | update_quadrature_points |
                                         update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell(), nq = quadrature.size();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double> cell_rhs(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<SymmetricTensor<2, dim>> D(nq);
  std::vector<double> p(nq);
  std::vector<SymmetricTensor<2, dim>> Dphi(n);
  std::vector<double> div_phi(n), psi(n);
  std::vector<Tensor<1, dim>> phi(n);
  std::vector<double> Theta(nq, 0.0), chi(n);
  std::vector<Tensor<1, dim>> grad_Theta(nq), grad_chi(n);
  const double rho_b = scene.bulk_density();
  const double eta_0 = mu_s0 * scene.pressure_scale() / continuation_start_rate(scene.material, scene.pressure_scale());
  const double ell2 = thermal ? std::pow(rheology.diffusion_length(), 2) : 0.0, st = temperature_row_scale;
  Tensor<1, dim> top_traction;
  top_traction[0] = scene.geometry == Flow2DGeometry::strip ? scene.top_shear : 0.0;
  bool finite = true;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0.0;
    cell_rhs = 0.0;
    fe_values[velocities].get_function_symmetric_gradients(ghosted, D);
    fe_values[pressure].get_function_values(ghosted, p);
    if (temperature_rows) {
      fe_values[temperature].get_function_values(ghosted, Theta);
      fe_values[temperature].get_function_gradients(ghosted, grad_Theta);
    }
    for (unsigned int q = 0; q < nq; ++q) {
      const double g = std::sqrt(2.0 * (D[q] * D[q]));
      const double A = local_amplitude(fe_values.quadrature_point(q)), f = scene.shaking.frequency_at(0.0);
      Viscosity v;
      if (op == Operator::stokes) {
        v.eta = eta_0;
      } else {
        v = rheology.viscosity(g, p[q], A, f, Theta[q]);
        if (!std::isfinite(v.eta) || !std::isfinite(v.d_eta_d_gamma_dot) || !std::isfinite(v.d_eta_d_p)) finite = false;
      }
      const double JxW = fe_values.JxW(q);
      for (unsigned int k = 0; k < n; ++k) {
        Dphi[k] = fe_values[velocities].symmetric_gradient(k, q);
        div_phi[k] = fe_values[velocities].divergence(k, q);
        phi[k] = fe_values[velocities].value(k, q);
        psi[k] = fe_values[pressure].value(k, q);
        if (temperature_rows) {
          chi[k] = fe_values[temperature].value(k, q);
          grad_chi[k] = fe_values[temperature].gradient(k, q);
        }
      }
      // The temperature's rows: st [ell^2 grad Theta . grad chi + (Theta - Theta_b) chi]; Newton's couplings:
      // 2 eta_Theta chi_j (D:Dphi_i) in the momentum rows, -st chi_i (b_g dg_j + b_p psi_j) in the temperature rows.
      TemperatureCoefficient b;
      if (temperature_rows && sources) b = rheology.bulk_temperature(g, p[q], A, f);
      const double c_T = op == Operator::newton ? 2.0 * v.d_eta_d_Theta : 0.0;
      const double div_u = trace(D[q]);
      // Newton's extra terms: 4 (eta_g/g) (D:Dphi_j)(D:Dphi_i) and 2 eta_p psi_j (D:Dphi_i).
      const bool newton = op == Operator::newton;
      const double c_g = newton && g > 1e-300 ? 4.0 * v.d_eta_d_gamma_dot / g : 0.0;
      const double c_p = newton ? 2.0 * v.d_eta_d_p : 0.0;
      for (unsigned int i = 0; i < n; ++i) {
        const double D_Dphi_i = D[q] * Dphi[i];
        // -R
        cell_rhs(i) -= (2.0 * v.eta * D_Dphi_i - p[q] * div_phi[i] - psi[i] * div_u - rho_b * (gravity * phi[i])) * JxW;
        if (temperature_rows) cell_rhs(i) -= st * (ell2 * (grad_Theta[q] * grad_chi[i]) + (Theta[q] - b.value) * chi[i]) * JxW;
        if (!with_matrix) continue;
        for (unsigned int j = 0; j < n; ++j) {
          double a = 2.0 * v.eta * (Dphi[i] * Dphi[j]) - psi[j] * div_phi[i] - psi[i] * div_phi[j];
          if (newton) a += c_g * (D[q] * Dphi[j]) * D_Dphi_i + c_p * psi[j] * D_Dphi_i;
          if (temperature_rows) {
            a += st * (ell2 * (grad_chi[j] * grad_chi[i]) + chi[j] * chi[i]);
            if (newton) {
              const double dg_j = g > 1e-300 ? 2.0 * (D[q] * Dphi[j]) / g : 0.0;
              a += c_T * chi[j] * D_Dphi_i - st * chi[i] * (b.d_gamma_dot * dg_j + b.d_p * psi[j]);
            }
          }
          cell_matrix(i, j) += a * JxW;
        }
      }
    }
    if (temperature_rows)
      for (const unsigned int face_no : cell->face_indices())
        if (cell->face(face_no)->at_boundary() && cell->face(face_no)->boundary_id() == boundary::base)
          assemble_temperature_base(cell, face_no, ghosted, op, base_face_values, cell_rhs, cell_matrix);
    // Traction boundary: t = -sigma_top n + top_shear e_x (the strip's top; elsewhere a free surface when
    // sigma_top = 0).
    for (const auto& face : cell->face_iterators())
      if (face->at_boundary() && face->boundary_id() == boundary::traction &&
          (scene.sigma_top != 0.0 || top_traction[0] != 0.0)) {
        fe_face_values.reinit(cell, face);
        for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
          const Tensor<1, dim> t = -scene.sigma_top * fe_face_values.normal_vector(q) + top_traction;
          for (unsigned int i = 0; i < n; ++i)
            cell_rhs(i) += (t * fe_face_values[velocities].value(i, q)) * fe_face_values.JxW(q);
        }
      }
    cell->get_dof_indices(dofs);
    if (with_matrix)
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, system_matrix, system_rhs);
    else
      constraints.distribute_local_to_global(cell_rhs, dofs, system_rhs);
  }
  if (with_matrix) system_matrix.compress(VectorOperation::add);
  system_rhs.compress(VectorOperation::add);
  return Utilities::MPI::min(finite ? 1 : 0, mpi_communicator) == 1 && std::isfinite(system_rhs.l2_norm());
}

// Nitsche's weak Dirichlet condition Theta = Theta_B := Theta_b + Theta_w on a base face, with the temperature rows'
// scale st, penalty sigma = 10 k^2 ell^2 / h (h the cell's size normal to the face):
//   st int_F [-ell^2 (dTheta/dn chi + dchi/dn (Theta - Theta_B)) + sigma (Theta - Theta_B) chi] ds,
// symmetric in Theta and chi, consistent (the exact solution satisfies it), and coercive for sigma large enough.
// Theta_B moves with |gamma_dot| and p on the face: Newton's Jacobian carries that through dTheta_B.
template <int dim>
void SteadyGranularFlow<dim>::assemble_temperature_base(const typename DoFHandler<dim>::active_cell_iterator& cell,
                                                        unsigned int face_no, const PETScWrappers::MPI::Vector& ghosted,
                                                        Operator op, FEFaceValues<dim>& face_values,
                                                        Vector<double>& cell_rhs, FullMatrix<double>& cell_matrix) const {
  face_values.reinit(cell, face_no);
  const unsigned int n = fe.n_dofs_per_cell(), nq = face_values.n_quadrature_points;
  std::vector<SymmetricTensor<2, dim>> D(nq);
  std::vector<double> p(nq), Theta(nq);
  std::vector<Tensor<1, dim>> grad_Theta(nq);
  face_values[velocities].get_function_symmetric_gradients(ghosted, D);
  face_values[pressure].get_function_values(ghosted, p);
  face_values[temperature].get_function_values(ghosted, Theta);
  face_values[temperature].get_function_gradients(ghosted, grad_Theta);
  const double ell2 = std::pow(rheology.diffusion_length(), 2), st = temperature_row_scale;
  const double h = cell->measure() / cell->face(face_no)->measure();
  const double sigma = 10.0 * scene.degree * scene.degree * ell2 / h;
  const bool with_matrix = op != Operator::none && op != Operator::load, newton = op == Operator::newton;
  const double f = scene.shaking.frequency_at(0.0);
  for (unsigned int q = 0; q < nq; ++q) {
    const Tensor<1, dim>& normal = face_values.normal_vector(q);
    const double g = std::sqrt(2.0 * (D[q] * D[q])), A = local_amplitude(face_values.quadrature_point(q));
    // The initial Stokes solve starts the temperature cold: no base value either.
    const bool sources = op != Operator::stokes;
    const auto b = sources ? rheology.bulk_temperature(g, p[q], A, f) : TemperatureCoefficient{};
    const auto w = sources ? rheology.wall_temperature(p[q], A, f) : TemperatureCoefficient{};
    const double jump = Theta[q] - b.value - w.value, dTheta_dn = grad_Theta[q] * normal, JxW = face_values.JxW(q);
    for (unsigned int i = 0; i < n; ++i) {
      const double chi_i = face_values[temperature].value(i, q);
      const double dchi_i = face_values[temperature].gradient(i, q) * normal;
      cell_rhs(i) -= st * (-ell2 * (dTheta_dn * chi_i + dchi_i * jump) + sigma * jump * chi_i) * JxW;
      if (!with_matrix) continue;
      for (unsigned int j = 0; j < n; ++j) {
        const double chi_j = face_values[temperature].value(j, q);
        const double dchi_j = face_values[temperature].gradient(j, q) * normal;
        double a = -ell2 * (dchi_j * chi_i + dchi_i * chi_j) + sigma * chi_j * chi_i;
        if (newton) {
          const double dg_j = g > 1e-300 ? 2.0 * (D[q] * face_values[velocities].symmetric_gradient(j, q)) / g : 0.0;
          const double dB_j = b.d_gamma_dot * dg_j + (b.d_p + w.d_p) * face_values[pressure].value(j, q);
          a += (ell2 * dchi_i - sigma * chi_i) * dB_j;
        }
        cell_matrix(i, j) += st * a * JxW;
      }
    }
  }
}

template <int dim>
double SteadyGranularFlow<dim>::residual_norm(const PETScWrappers::MPI::Vector& owned) {
  ghosted_solution = owned;
  if (!assemble(ghosted_solution, Operator::none)) return std::numeric_limits<double>::infinity();
  return system_rhs.l2_norm();
}

template <int dim>
void SteadyGranularFlow<dim>::solve_linear() {
  // A direct solve (MUMPS, distributed over the ranks): the saddle-point Jacobian is unsymmetric and
  // indefinite, and the meshes of these scenes are small enough for a factorisation.
  SolverControl control(1, 0.0);
  PETScWrappers::SparseDirectMUMPS direct(control, mpi_communicator);
  direct.set_symmetric_mode(false);
  direct.solve(system_matrix, newton_update, system_rhs);
  constraints.set_zero(newton_update);
}

// Continuation in the regularisation (as the 1D layer: lambda from a fraction of the rate scale down to
// the target, tenfold per stage); within each stage Picard iterations until the relative update falls
// below picard_switch, then Newton with a backtracking line search on the residual norm.
template <int dim>
bool SteadyGranularFlow<dim>::solve_nonlinear(Flow2DCycle& cycle, Flow2DResult& result) {
  // Later cycles start from the transferred solution at the target regularisation (and fall back to the full
  // continuation, below).
  const auto continuation =
      scene.regularisation.continuation(continuation_start_rate(scene.material, scene.pressure_scale()));
  const auto stages = first_cycle ? continuation : std::vector<Regularisation>{scene.regularisation};

  // The load: -R at rest (u = 0, p = 0) is the body force and the tractions.
  {
    PETScWrappers::MPI::Vector zero(locally_owned_dofs, mpi_communicator);
    ghosted_solution = zero;
    assemble(ghosted_solution, Operator::load);
    load_norm = std::max(system_rhs.l2_norm(), 1e-300);
  }
  if (first_cycle) {
    // A constant-viscosity Stokes solve gives the lithostatic pressure the law needs to start from.
    solution = 0.0;
    ghosted_solution = solution;
    assemble(ghosted_solution, Operator::stokes);
    solve_linear();
    solution.add(1.0, newton_update);
    constraints.distribute(solution);
  }
  tolerance = scene.newton_tolerance * load_norm;
  trial.reinit(locally_owned_dofs, mpi_communicator);
  const PETScWrappers::MPI::Vector transferred = solution;
  if (!solve_stages(stages, cycle, result)) {
    if (first_cycle) return false;
    // A later cycle (an adaptive step or the resolution check's finer mesh) starts at the target
    // regularisation from the transferred solution; where that is far from the new mesh's solution in a
    // stiff plug (eta ~ mu p / lambda), Newton can stall or crawl there. Retry from the transferred solution
    // with the full continuation in the regularisation, as the first cycle does.
    const std::string first_try = result.diagnosis;
    result.diagnosis.clear();
    solution = transferred;
    if (!solve_stages(continuation, cycle, result)) {
      result.diagnosis += " (retried with continuation in the regularisation after: " + first_try + ")";
      return false;
    }
  }
  ghosted_solution = solution;
  first_cycle = false;
  return true;
}

// The stages from the current solution; false, with result.diagnosis set, when one fails.
template <int dim>
bool SteadyGranularFlow<dim>::solve_stages(const std::vector<Regularisation>& stages, Flow2DCycle& cycle,
                                           Flow2DResult& result) {
  for (const auto& stage : stages)
    if (!solve_stage(stage, cycle, result)) return false;
  return true;
}

// One regularisation stage: Picard iterations until the relative update falls below picard_switch (or the
// Picard budget is spent), then Newton iterations until the residual norm is below the tolerance. A Newton
// direction that no step length accepts sends the solve back to Picard iterations (three times at most).
template <int dim>
bool SteadyGranularFlow<dim>::solve_stage(const Regularisation& stage, Flow2DCycle& cycle, Flow2DResult& result) {
  rheology.set_regularisation(stage);
  bool newton = false;
  unsigned int picard = 0, newton_its = 0, picard_fallbacks = 0, picard_budget = scene.max_picard_iterations;
  while (true) {
    ghosted_solution = solution;
    if (!assemble(ghosted_solution, newton ? Operator::newton : Operator::picard)) {
      result.diagnosis = "non-finite viscosity at " + std::string(newton ? "Newton" : "Picard") +
                         " iteration (the law returned NaN or infinity: check the pressure and shaking inputs)";
      return false;
    }
    const double norm = system_rhs.l2_norm();
    if (norm <= tolerance) break;
    solve_linear();
    const double update = newton_update.l2_norm() / std::max(solution.l2_norm(), 1e-300);
    if (!newton) {
      picard_iteration();
      ++picard;
      if (update < scene.picard_switch || picard >= picard_budget) newton = true;
      continue;
    }
    const double alpha = line_search(norm);
    const bool accepted = alpha > 0.0;
    ++newton_its;
    if (!accepted && update <= newton::stalled_update) break;  // at the residual's round-off floor
    if (!accepted && picard_fallbacks < 3) {
      // Newton's direction does not lower the residual here (far from the solution, where the viscosity's
      // tangent changes fast): fall back to Picard iterations, globally more robust, then try Newton again.
      ++picard_fallbacks;
      newton = false;
      picard_budget = picard + scene.max_picard_iterations;
      continue;
    }
    if (!accepted) {
      result.diagnosis = "Newton stalled at regularisation " + stage.describe() +
                         ": no step along the Newton direction lowers the residual (" +
                         rheology::format_short(norm / load_norm) + " of the load); refine the mesh or raise the regularisation";
      return false;
    }
    solution = trial;
    if (newton_its >= scene.max_newton_iterations) {
      result.diagnosis = "Newton did not converge in " + std::to_string(scene.max_newton_iterations) +
                         " iterations at regularisation " + stage.describe() + " (residual " +
                         rheology::format_short(norm / load_norm) + " of the load)";
      return false;
    }
  }
  cycle.picard_iterations += picard;
  cycle.newton_iterations += newton_its;
  return true;
}

// Picard: the full step of the frozen-viscosity system just solved (a fixed-point iteration on eta).
template <int dim>
void SteadyGranularFlow<dim>::picard_iteration() {
  solution.add(1.0, newton_update);
  constraints.distribute(solution);
}

// Newton's step length along newton_update by backtracking on the residual norm (newton_line_search.hpp),
// leaving the accepted trial solution in `trial`; 0 when no halving is accepted.
template <int dim>
double SteadyGranularFlow<dim>::line_search(double norm) {
  return newton::backtrack(
      [&](double a) {
        trial = solution;
        trial.add(a, newton_update);
        constraints.distribute(trial);
        return residual_norm(trial);
      },
      norm, newton::halvings_before_picard);
}

// Kelly's indicator on the velocity: jumps of the velocity gradient across faces mark shear bands and the
// edges of plugs (yield surfaces), where the viscosity changes by orders of magnitude.
template <int dim>
void SteadyGranularFlow<dim>::refine_mesh(bool globally) {
  if (globally) {
    for (const auto& cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned()) cell->set_refine_flag();
  } else {
    Vector<float> indicator(triangulation.n_active_cells());
    KellyErrorEstimator<dim>::estimate(dof_handler, QGauss<dim - 1>(scene.degree + 1), {}, ghosted_solution,
                                       indicator, fe.component_mask(velocities));
    parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(triangulation, indicator,
                                                                           scene.refine_fraction, 0.0);
  }
  parallel::distributed::SolutionTransfer<dim, PETScWrappers::MPI::Vector> transfer(dof_handler);
  triangulation.prepare_coarsening_and_refinement();
  transfer.prepare_for_coarsening_and_refinement(ghosted_solution);
  triangulation.execute_coarsening_and_refinement();
  setup_system();
  PETScWrappers::MPI::Vector interpolated(locally_owned_dofs, mpi_communicator);
  transfer.interpolate(interpolated);
  constraints.distribute(interpolated);
  solution = interpolated;
  ghosted_solution = solution;
}

// The L2 norm of the velocity part of a finite-element field `u` minus `exact` (deal.II's integrate_difference,
// summed over the ranks by compute_global_error).
template <int dim>
double SteadyGranularFlow<dim>::velocity_l2_norm(const PETScWrappers::MPI::Vector& u, const Function<dim>& exact,
                                                 unsigned int quadrature_degree) const {
  const ComponentSelectFunction<dim> velocity_only(std::make_pair(0u, static_cast<unsigned int>(dim)), fe.n_components());
  Vector<double> per_cell(triangulation.n_active_cells());
  VectorTools::integrate_difference(dof_handler, u, exact, per_cell, QGauss<dim>(quadrature_degree),
                                    VectorTools::L2_norm, &velocity_only);
  return VectorTools::compute_global_error(triangulation, per_cell, VectorTools::L2_norm);
}

template <int dim>
double SteadyGranularFlow<dim>::velocity_difference(const PETScWrappers::MPI::Vector& other) const {
  // ||u - w|| / ||u|| over the domain, for w on the same mesh (an owned vector): the difference as a field,
  // against zero.
  PETScWrappers::MPI::Vector difference = solution;
  difference.add(-1.0, other);
  PETScWrappers::MPI::Vector ghosted(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
  ghosted = difference;
  const Functions::ZeroFunction<dim> zero(fe.n_components());
  const double e = velocity_l2_norm(ghosted, zero, scene.degree + 2), n = velocity_l2_norm(ghosted_solution, zero, scene.degree + 2);
  return n > 0.0 ? e / n : 0.0;
}

// A closed form f(y) as one component of a deal.II function of the solution's components (u_x for a shear profile,
// Theta for a temperature profile), the others 0.
template <int dim>
class ProfileFunction : public Function<dim> {
public:
  ProfileFunction(std::function<double(double)> f_of_y, unsigned int components, unsigned int component)
      : Function<dim>(components), f_(std::move(f_of_y)), component_(component) {}
  double value(const Point<dim>& x, const unsigned int component) const override {
    return component == component_ ? f_(x[1]) : 0.0;
  }

private:
  std::function<double(double)> f_;
  unsigned int component_;
};

template <int dim>
double SteadyGranularFlow<dim>::relative_l2_error(const std::function<double(double)>& u_x_of_y) const {
  const ProfileFunction<dim> exact(u_x_of_y, fe.n_components(), 0);
  PETScWrappers::MPI::Vector zero(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
  const double e = velocity_l2_norm(ghosted_solution, exact, scene.degree + 3);
  const double n = velocity_l2_norm(zero, exact, scene.degree + 3);
  return n > 0.0 ? e / n : e;
}

template <int dim>
double SteadyGranularFlow<dim>::relative_temperature_l2_error(const std::function<double(double)>& Theta_of_y) const {
  if (!thermal) throw std::logic_error("relative_temperature_l2_error: the flow has no temperature (a gated law)");
  const ProfileFunction<dim> exact(Theta_of_y, fe.n_components(), dim + 1);
  const ComponentSelectFunction<dim> temperature_only(dim + 1, fe.n_components());
  auto norm = [&](const PETScWrappers::MPI::Vector& u) {
    Vector<double> per_cell(triangulation.n_active_cells());
    VectorTools::integrate_difference(dof_handler, u, exact, per_cell, QGauss<dim>(scene.degree + 3),
                                      VectorTools::L2_norm, &temperature_only);
    return VectorTools::compute_global_error(triangulation, per_cell, VectorTools::L2_norm);
  };
  PETScWrappers::MPI::Vector zero(locally_owned_dofs, locally_relevant_dofs, mpi_communicator);
  const double e = norm(ghosted_solution), n = norm(zero);
  return n > 0.0 ? e / n : e;
}

// The numbers of the summary: surface velocity, flux, base friction, and Barker's well-posedness over the
// domain.
template <int dim>
void SteadyGranularFlow<dim>::evaluate(Flow2DResult& result) const {
  const QGauss<dim> quadrature(scene.degree + 1);
  const QGauss<dim - 1> face_quadrature(scene.degree + 1);
  FEValues<dim> fe_values(fe, quadrature, update_values | update_gradients | update_quadrature_points | update_JxW_values);
  FEFaceValues<dim> face_values(fe, face_quadrature,
                                update_values | update_gradients | update_normal_vectors | update_quadrature_points |
                                    update_JxW_values);
  std::vector<Tensor<1, dim>> u(quadrature.size());
  std::vector<SymmetricTensor<2, dim>> D(quadrature.size());
  std::vector<double> p(quadrature.size());
  std::vector<Tensor<1, dim>> uf(face_quadrature.size());
  std::vector<SymmetricTensor<2, dim>> Df(face_quadrature.size());
  std::vector<double> pf(face_quadrature.size());
  std::vector<double> Theta(quadrature.size(), 0.0), Thetaf(face_quadrature.size(), 0.0);
  double area = 0.0, ill = 0.0, ill_flowing = 0.0, flux = 0.0, max_speed = 0.0;
  double surface_u = 0.0, surface_len = 0.0;
  Tensor<1, dim> base_force;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    fe_values[velocities].get_function_values(ghosted_solution, u);
    fe_values[velocities].get_function_symmetric_gradients(ghosted_solution, D);
    fe_values[pressure].get_function_values(ghosted_solution, p);
    if (thermal) fe_values[temperature].get_function_values(ghosted_solution, Theta);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const double JxW = fe_values.JxW(q);
      const double g = std::sqrt(2.0 * (D[q] * D[q]));
      const auto v = rheology.viscosity(g, p[q], local_amplitude(fe_values.quadrature_point(q)),
                                        scene.shaking.frequency_at(0.0), Theta[q]);
      area += JxW;
      if (v.well_posedness >= 0.0) {
        ill += JxW;
        if (v.I > 1e-6) ill_flowing += JxW;
      }
      flux += u[q][0] * JxW;
      max_speed = std::max(max_speed, u[q].norm());
    }
    for (const auto& face : cell->face_iterators()) {
      if (!face->at_boundary()) continue;
      const auto id = face->boundary_id();
      if (id != boundary::base && id != boundary::traction) continue;
      face_values.reinit(cell, face);
      face_values[velocities].get_function_values(ghosted_solution, uf);
      face_values[velocities].get_function_symmetric_gradients(ghosted_solution, Df);
      face_values[pressure].get_function_values(ghosted_solution, pf);
      if (thermal) face_values[temperature].get_function_values(ghosted_solution, Thetaf);
      for (unsigned int q = 0; q < face_quadrature.size(); ++q) {
        const double JxW = face_values.JxW(q);
        max_speed = std::max(max_speed, uf[q].norm());
        if (id == boundary::traction) {
          surface_u += uf[q][0] * JxW;
          surface_len += JxW;
          continue;
        }
        // The force the flow exerts on the base: -sigma n with sigma = -p 1 + 2 eta D (n the outward normal).
        const double g = std::sqrt(2.0 * (Df[q] * Df[q]));
        const auto v = rheology.viscosity(g, pf[q], local_amplitude(face_values.quadrature_point(q)),
                                          scene.shaking.frequency_at(0.0), Thetaf[q]);
        const SymmetricTensor<2, dim> sigma = -pf[q] * unit_symmetric_tensor<dim>() + 2.0 * v.eta * Df[q];
        base_force -= sigma * face_values.normal_vector(q) * JxW;
      }
    }
  }
  const auto& comm = mpi_communicator;
  area = Utilities::MPI::sum(area, comm);
  result.ill_posed_fraction = Utilities::MPI::sum(ill, comm) / area;
  result.ill_posed_flowing_fraction = Utilities::MPI::sum(ill_flowing, comm) / area;
  result.max_speed = Utilities::MPI::max(max_speed, comm);
  result.flux = scene.geometry == Flow2DGeometry::strip ? Utilities::MPI::sum(flux, comm) / scene.length : 0.0;
  surface_len = Utilities::MPI::sum(surface_len, comm);
  result.surface_velocity = surface_len > 0.0 ? Utilities::MPI::sum(surface_u, comm) / surface_len : 0.0;
  const double fx = Utilities::MPI::sum(base_force[0], comm), fy = Utilities::MPI::sum(base_force[1], comm);
  result.effective_friction = std::abs(fy) > 0.0 ? std::abs(fx / fy) : 0.0;
}

template <int dim>
Flow2DResult SteadyGranularFlow<dim>::run() {
  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&start] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  Flow2DResult result;
  result.ranks = Utilities::MPI::n_mpi_processes(mpi_communicator);
  const auto& s = scene;
  // What the scene switches on, from its own numbers.
  result.active.push_back(
      std::string("solver: 2D steady mu(I) flow, Taylor-Hood Q") + std::to_string(s.degree) + "-Q" +
      std::to_string(s.degree - 1) + ", " +
      (s.geometry == Flow2DGeometry::strip   ? "periodic strip"
       : s.geometry == Flow2DGeometry::slope ? "slope cross-section"
                                             : "Gmsh mesh " + s.mesh_file) +
      ", MUMPS direct solves on " + std::to_string(result.ranks) + " MPI rank(s)");
  result.active.push_back(s.shaking.active(0.0)
                              ? "shaking: on (A = " + rheology::format_short(s.shaking.amplitude_at(0.0, 0.0)) +
                                    " m, f = " + rheology::format_short(s.shaking.frequency_at(0.0)) + " Hz from the base" +
                                    (s.shaking.attenuation_length > 0.0 ? ", attenuated" : "") +
                                    (thermal ? "): it heats the flow at the base (Theta_w) and in the bulk (Theta_v)"
                                             : "): the vibration-weakened law, d mu/d p in the Jacobian")
                              : std::string("shaking: off (no A and f, or not on at t = 0): ") +
                                    (thermal ? "the temperature is the shear's own" : "the unvibrated mu(I) law only"));
  result.active.push_back(
      thermal ? "law: the temperature law, mu(I, Theta, p_tilde), Theta a third field on Q" + std::to_string(s.degree) +
                    " (-ell^2 lap Theta + Theta = Theta_b, ell = " + rheology::format_short(rheology.diffusion_length()) +
                    " m; Theta = Theta_b + Theta_w on the base by Nitsche's method, insulating elsewhere), solved with "
                    "(u, p) in one Newton system"
              : "law: the gated vibration-weakening law (mu(I) weakened by the local shaking's groups)");
  result.active.push_back("regularisation: " + s.regularisation.describe());
  if (s.refinement_cycles > 0)
    result.active.push_back("adaptive refinement: " + std::to_string(s.refinement_cycles) +
                            " cycles, Kelly indicator of the velocity, " +
                            rheology::format_short(100.0 * s.refine_fraction) + " % of the cells per cycle");
  make_grid();
  setup_system();
  for (unsigned int c = 0; c <= s.refinement_cycles; ++c) {
    if (c > 0) refine_mesh();
    const double t0 = seconds();
    Flow2DCycle cycle;
    cycle.cells = triangulation.n_global_active_cells();
    cycle.dofs = dof_handler.n_dofs();
    const bool ok = solve_nonlinear(cycle, result);
    result.picard_iterations += cycle.picard_iterations;
    result.newton_iterations += cycle.newton_iterations;
    if (!ok) {
      result.diagnosis += " (cycle " + std::to_string(c) + ", " + std::to_string(cycle.dofs) + " dofs)";
      result.wall_s = seconds();
      return result;
    }
    if (reference) cycle.l2_error = relative_l2_error(reference);
    cycle.wall_s = seconds() - t0;
    result.cycles.push_back(cycle);
  }
  if (s.resolution_check) {
    // The check: the last mesh refined once everywhere, solved from the interpolated solution; the change
    // of the velocity estimates the error of the last cycle (about 3/4 of it at second order). The finer
    // solution is the one returned.
    refine_mesh(true);
    const PETScWrappers::MPI::Vector coarse = solution;  // the last cycle's solution, exactly, on the fine mesh
    const double t0 = seconds();
    Flow2DCycle check;
    check.cells = triangulation.n_global_active_cells();
    check.dofs = dof_handler.n_dofs();
    check.check = true;
    const bool ok = solve_nonlinear(check, result);
    result.picard_iterations += check.picard_iterations;
    result.newton_iterations += check.newton_iterations;
    if (!ok) {
      result.diagnosis += " (resolution check on a mesh twice as fine, " + std::to_string(check.dofs) + " dofs)";
      result.wall_s = seconds();
      return result;
    }
    if (reference) check.l2_error = relative_l2_error(reference);
    check.wall_s = seconds() - t0;
    result.cycles.push_back(check);
    result.resolution_estimate = velocity_difference(coarse);
    const std::string change = rheology::format_short(100.0 * result.resolution_estimate) + " %";
    if (result.resolution_estimate > 0.1) {
      result.diagnosis = "mesh far too coarse: the velocity changes by " + change +
                         " on a mesh twice as fine; refine it (numerics.cells_x, cells_y or refinement_cycles)";
      result.wall_s = seconds();
      return result;
    }
    result.active.push_back("resolution check: the velocity changes by " + change +
                            " on a mesh twice as fine (the finer solution is the one reported)");
    if (result.resolution_estimate > 0.01)
      result.active.push_back("warning: the mesh resolves the velocity only to ~" + change + "; refine it");
  }
  result.converged = true;
  result.n_dofs = dof_handler.n_dofs();
  result.n_cells = triangulation.n_global_active_cells();
  evaluate(result);
  if (result.ill_posed_flowing_fraction > 0.0)
    result.active.push_back("warning: the flowing solution lies in Barker et al.'s ill-posed range over " +
                            rheology::format_short(100.0 * result.ill_posed_flowing_fraction) +
                            " % of the domain (C(I) >= 0): it may not converge under refinement; consider "
                            "regularisation = \"barker_gray\"");
  result.wall_s = seconds();
  return result;
}

template <int dim>
std::vector<std::string> SteadyGranularFlow<dim>::write_outputs(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  // The law's fields at the output points, and each cell's rank.
  const LawFields<dim> law_fields(rheology, [this](const Point<dim>& x) { return local_amplitude(x); },
                                  scene.shaking.frequency_at(0.0));
  Vector<float> rank(triangulation.n_active_cells());
  for (const auto& cell : triangulation.active_cell_iterators())
    if (cell->is_locally_owned()) rank(cell->active_cell_index()) = static_cast<float>(triangulation.locally_owned_subdomain());
  std::vector<std::string> names(dim, "velocity");
  names.emplace_back("pressure");
  if (thermal) names.emplace_back("Theta");
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kinds(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  kinds.push_back(DataComponentInterpretation::component_is_scalar);
  if (thermal) kinds.push_back(DataComponentInterpretation::component_is_scalar);
  DataOut<dim> out;
  out.attach_dof_handler(dof_handler);
  out.add_data_vector(ghosted_solution, names, DataOut<dim>::type_dof_data, kinds);
  out.add_data_vector(ghosted_solution, law_fields);
  out.add_data_vector(rank, "rank");
  out.build_patches(scene.degree);
  // Written into a scratch folder and moved into place once every rank has finished (the record last),
  // so a reader never sees a half-written set.
  const bool root = Utilities::MPI::this_mpi_process(mpi_communicator) == 0;
  const std::filesystem::path scratch = std::filesystem::path(dir) / ".partial-solution";
  if (root) std::filesystem::create_directories(scratch);
  MPI_Barrier(mpi_communicator);
  const std::string record = out.write_vtu_with_pvtu_record(scratch.string() + "/", "solution", 0, mpi_communicator, 2);
  MPI_Barrier(mpi_communicator);
  if (root) {
    for (const auto& entry : std::filesystem::directory_iterator(scratch))
      if (entry.path().filename() != record)
        std::filesystem::rename(entry.path(), std::filesystem::path(dir) / entry.path().filename());
    std::filesystem::rename(scratch / record, std::filesystem::path(dir) / record);
    std::filesystem::remove(scratch);
    files.push_back((std::filesystem::path(dir) / record).string());
  }

  if (scene.geometry == Flow2DGeometry::strip) {
    // u_x averaged over x in bins of y: the profile to lay beside the 1D solver's.
    const unsigned int bins = std::max(16u, 4 * scene.cells_y);
    std::vector<double> wu(bins, 0.0), wT(bins, 0.0), w(bins, 0.0);
    const QGauss<dim> quadrature(scene.degree + 1);
    FEValues<dim> fv(fe, quadrature, update_values | update_quadrature_points | update_JxW_values);
    std::vector<Tensor<1, dim>> u(quadrature.size());
    std::vector<double> Theta(quadrature.size(), 0.0);
    for (const auto& cell : dof_handler.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      fv.reinit(cell);
      fv[velocities].get_function_values(ghosted_solution, u);
      if (thermal) fv[temperature].get_function_values(ghosted_solution, Theta);
      for (unsigned int q = 0; q < quadrature.size(); ++q) {
        const auto b = std::min<unsigned int>(bins - 1, static_cast<unsigned int>(fv.quadrature_point(q)[1] /
                                                                                  scene.thickness * bins));
        wu[b] += u[q][0] * fv.JxW(q);
        wT[b] += Theta[q] * fv.JxW(q);
        w[b] += fv.JxW(q);
      }
    }
    Utilities::MPI::sum(wu, mpi_communicator, wu);
    Utilities::MPI::sum(wT, mpi_communicator, wT);
    Utilities::MPI::sum(w, mpi_communicator, w);
    if (Utilities::MPI::this_mpi_process(mpi_communicator) == 0) {
      std::ostringstream o;
      o.precision(10);
      o << (thermal ? "y_m,u_x_m_per_s,Theta\n" : "y_m,u_x_m_per_s\n");
      for (unsigned int b = 0; b < bins; ++b)
        if (w[b] > 0.0) {
          o << (b + 0.5) * scene.thickness / bins << ',' << wu[b] / w[b];
          if (thermal) o << ',' << wT[b] / w[b];
          o << '\n';
        }
      const std::string path = dir + "/profile.csv";
      rheology::write_file_atomically(path, o);
      files.push_back(path);
    }
  }
  return files;
}

}  // namespace

// ------------------------------------------------------------------------------------------------ Flow2D
struct Flow2D::Impl {
  template <class Law>
  Impl(const Flow2DScene& s, const Law& law) : scene(s), solver(scene, law) {}
  Flow2DScene scene;
  SteadyGranularFlow<2> solver;
};

Flow2D::Flow2D(const Flow2DScene& scene, const rheology::VibrationLaw& law) {
  scene.validate();
  impl_ = std::make_unique<Impl>(scene, law);
}
Flow2D::Flow2D(const Flow2DScene& scene, const rheology::TemperatureLaw& law) {
  scene.validate();
  impl_ = std::make_unique<Impl>(scene, law);
}
double Flow2D::relative_temperature_l2_error(const std::function<double(double)>& Theta_of_y) const {
  return impl_->solver.relative_temperature_l2_error(Theta_of_y);
}
Flow2D::~Flow2D() = default;
void Flow2D::set_reference(std::function<double(double)> u_x_of_y) { impl_->solver.reference = std::move(u_x_of_y); }
Flow2DResult Flow2D::run() { return impl_->solver.run(); }
double Flow2D::relative_l2_error(const std::function<double(double)>& u_x_of_y) const {
  return impl_->solver.relative_l2_error(u_x_of_y);
}
std::vector<std::string> Flow2D::write_outputs(const std::string& dir) const { return impl_->solver.write_outputs(dir); }

}  // namespace vibrheo::fem

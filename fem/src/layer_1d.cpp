#include "vibrheo/fem/layer_1d.hpp"

#include "newton_line_search.hpp"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/block_sparse_matrix.h>
#include <deal.II/lac/block_sparsity_pattern.h>
#include <deal.II/lac/block_vector.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_direct.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/fe_field_function.h>
#include <deal.II/numerics/vector_tools.h>
#include <deal.II/sundials/ida.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <map>
#include <stdexcept>

#include "vibrheo/fem/solver_messages.hpp"
#include "vibrheo/rheology/atomic_write.hpp"
#include "vibrheo/rheology/dimensionless_groups.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::fem {

using namespace dealii;

void Layer1DScene::validate() const {
  rheology::require_positive("geometry.thickness", thickness, "m");
  rheology::require_in_interval("geometry.angle_deg", angle * 180.0 / M_PI, 0.0, true, 60.0, true);
  rheology::require_non_negative("loading.sigma_top", sigma_top, "Pa");
  rheology::require_non_negative("loading.gravity", gravity, "m/s^2");
  if (drive == LayerDrive::top_velocity) rheology::require_non_negative("loading.top_velocity", top_value, "m/s");
  if (drive == LayerDrive::top_stress) rheology::require_non_negative("loading.top_stress", top_value, "Pa");
  if (sigma_top <= 0.0 && (gravity <= 0.0 || std::cos(angle) <= 0.0))
    throw rheology::InputError("loading.sigma_top", "the layer has no pressure anywhere: give sigma_top > 0 or gravity");
  material.validate();
  shaking.validate();
  if (degree < 1 || degree > 4) throw rheology::InputError("numerics.degree", "got " + std::to_string(degree) + "; allowed: 1 - 4");
  if (cells < 1 || cells > 100000)
    throw rheology::InputError("numerics.cells", "got " + std::to_string(cells) + "; allowed: 1 - 100000");
  rheology::require_in_interval("numerics.grading", grading, 1.0, true, 4.0, true);
  rheology::require_in_interval("bulk_temperature_share", bulk_temperature_share, 0.0, true, 1.0, true);
  if (!steady) {
    rheology::require_positive("numerics.t_end", t_end, "s");
    rheology::require_positive("numerics.output_every", output_every, "s");
    rheology::require_count_at_most("numerics.output_every",
                                    "got " + rheology::format_short(output_every) + " s over t_end = " +
                                        rheology::format_short(t_end) + " s",
                                    t_end / output_every, max_outputs, "outputs");
    // IDA chooses its own steps and, in a layer at rest, takes long ones: a shaking window shorter than two
    // output intervals could be stepped over entirely (the output times are where IDA must stop).
    if (shaking.present() && shaking.first_on() < t_end) {
      const double window = std::min(shaking.last_on(), t_end) - std::max(shaking.first_on(), 0.0);
      if (window > 0.0 && output_every > 0.5 * window)
        throw rheology::InputError("numerics.output_every",
                                   "got " + rheology::format_short(output_every) + " s, far too coarse for the " +
                                       rheology::format_short(window) + " s shaking window (the time integration could "
                                       "step over it); allowed: at most half the window, " +
                                       rheology::format_short(0.5 * window) + " s");
    }
  }
  regularisation.validate();
  rheology::require_in_interval("numerics.newton_tolerance", newton_tolerance, 0.0, false, 1e-2, true);
  if (base_acceleration_t.size() != base_acceleration.size())
    throw rheology::InputError("loading.base_acceleration", "got " + std::to_string(base_acceleration_t.size()) +
                                                                " times and " + std::to_string(base_acceleration.size()) +
                                                                " accelerations; they must pair up");
  if (!base_acceleration_t.empty()) {
    if (steady)
      throw rheology::InputError("loading.base_acceleration",
                                 "an accelerating base needs a transient run (numerics.steady = false)");
    for (std::size_t i = 0; i < base_acceleration_t.size(); ++i) {
      if (!std::isfinite(base_acceleration_t[i]) || !std::isfinite(base_acceleration[i]))
        throw rheology::InputError("loading.base_acceleration", "sample " + std::to_string(i + 1) + " is not finite");
      if (i > 0 && !(base_acceleration_t[i] > base_acceleration_t[i - 1]))
        throw rheology::InputError("loading.base_acceleration", "time of sample " + std::to_string(i + 1) +
                                                                    " does not increase; allowed: strictly increasing times");
    }
  }
}

double Layer1DScene::base_acceleration_at(double t) const {
  const auto& ts = base_acceleration_t;
  if (ts.empty() || t < ts.front() || t > ts.back()) return 0.0;
  const auto it = std::upper_bound(ts.begin(), ts.end(), t);
  if (it == ts.end()) return base_acceleration.back();
  const std::size_t i = static_cast<std::size_t>(it - ts.begin());  // ts[i-1] <= t < ts[i]
  const double w = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
  return (1.0 - w) * base_acceleration[i - 1] + w * base_acceleration[i];
}

double Layer1DScene::pressure(double z) const {
  return sigma_top + material.phi * material.rho_s * gravity * std::cos(angle) * (thickness - z);
}

namespace {

// The unshaken law's inertial number at friction mu and pressure p: mu = mu_s0(p_tilde) + [mu_0(I) - mu_s0]
// (a pressure-dependent mu_s0 shifts the whole mu(I) curve), so I = mu_0^-1(mu - mu_s0(p_tilde) + mu_s0); 0 at
// or below the static friction.
double unshaken_I(const rheology::VibrationLaw& law, double mu, double p, double E) {
  const auto& rate = law.rate_law();
  return rate.I_of_mu(mu - law.static_friction(p / E) + rate.mu_s());
}

// u(z) = int_z0^z gamma_dot by five-point Gauss-Legendre on 400 panels (deal.II's QIterated of QGauss on [0, 1]).
template <class Rate>
double integrate_shear_rate(Rate&& gamma_dot, double z0, double z) {
  static const QIterated<1> rule(QGauss<1>(5), 400);
  double u = 0.0;
  for (unsigned int q = 0; q < rule.size(); ++q) u += rule.weight(q) * gamma_dot(z0 + (z - z0) * rule.point(q)[0]);
  return (z - z0) * u;
}

}  // namespace

double plane_shear_velocity(const Layer1DScene& s, const rheology::VibrationLaw& law, double z) {
  const auto& m = s.material;
  const double tau = s.top_value, rho_b = m.phi * m.rho_s;
  auto pressure = [&](double zz) { return s.sigma_top + rho_b * s.gravity * (s.thickness - zz); };
  auto gamma_dot = [&](double zz) {
    const double p = pressure(zz);
    if (!(p > 0.0)) return 0.0;
    return unshaken_I(law, tau / p, p, m.E) * std::sqrt(p / m.rho_s) / m.d;
  };
  // The yield height z_c, where tau / p = mu_s0(p_tilde): a plug below, and gamma_dot rises from 0 above it.
  // tau / p rises with z (p falls) faster than mu_s0(p_tilde) can, so the excess is monotone: bisection.
  auto excess = [&](double zz) {
    const double p = pressure(zz);
    return p > 0.0 ? tau / p - law.static_friction(p / m.E) : 1.0;
  };
  double z_c = 0.0;
  if (excess(0.0) < 0.0) {
    if (excess(s.thickness) <= 0.0) {
      z_c = s.thickness;
    } else {
      double lo = 0.0, hi = s.thickness;
      for (int k = 0; k < 200 && hi - lo > 1e-15 * s.thickness; ++k) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) < 0.0 ? lo : hi) = mid;
      }
      z_c = 0.5 * (lo + hi);
    }
  }
  if (z <= z_c) return 0.0;
  return integrate_shear_rate(gamma_dot, z_c, z);
}

double bagnold_velocity(const Layer1DScene& s, const rheology::VibrationLaw& law, double z) {
  const auto& m = s.material;
  const double tan_theta = std::tan(s.angle);
  const double h = s.thickness;
  if (law.parameters().form.mu_s0 == rheology::LawForm::StaticFriction::constant) {
    // The closed form: I_theta is the same at every depth.
    const double I_theta = law.rate_law().I_of_mu(tan_theta);
    if (!(I_theta > 0.0) || !std::isfinite(I_theta)) return 0.0;
    return 2.0 / 3.0 * I_theta / m.d * std::sqrt(m.phi * s.gravity * std::cos(s.angle)) *
           (std::pow(h, 1.5) - std::pow(std::max(0.0, h - z), 1.5));
  }
  // mu_s0(p_tilde): I(z) solves mu(I, p(z)) = tan theta at each depth, gamma_dot = I sqrt(p / rho_s) / d.
  auto gamma_dot = [&](double zz) {
    const double p = m.phi * m.rho_s * s.gravity * std::cos(s.angle) * std::max(0.0, h - zz);
    if (!(p > 0.0)) return 0.0;
    const double I = unshaken_I(law, tan_theta, p, m.E);
    return std::isfinite(I) ? I * std::sqrt(p / m.rho_s) / m.d : 0.0;
  };
  return integrate_shear_rate(gamma_dot, 0.0, std::min(z, h));
}

// ---------------------------------------------------------------------------------------------------------

namespace {

// The depth-resolved layer, in the layout of deal.II's tutorial programs (as SteadyGranularFlow in flow_2d.cpp):
// setup_system, assemble, the solves (steady: Newton continued in the regularisation; transient: SUNDIALS IDA),
// the outputs (snapshot, history_row, write_vtu_series) and run.
//
// The unknowns are one block, the velocity u, with the gated law; with the temperature law a second block, the
// granular temperature Theta on the same Q_k elements (one dof numbering for both: dof i of block 1 sits where dof i
// of block 0 does), solved together with u (one Newton, one IDA). Its equation (docs/theory.md, "The temperature
// field in the FEM"):
//
//   ell^2 Theta'' = Theta - Theta_b(|gamma_dot|, p, A, f),   Theta(0) = Theta_b(0) + Theta_w(p(0), A(0), f),
//   Theta'(h) = 0,
//
// weakly: R_Theta,i = int [ell^2 Theta' N_i' + (Theta - Theta_b) N_i] dz (the natural condition is the insulating
// top), the base row replaced by its Dirichlet condition, which moves with the base's shear rate through Theta_b.
// The temperature relaxes in a few grain times d sqrt(rho_s / p), far shorter than any flow time the layer resolves:
// in the transient it is quasi-steady (an algebraic block of IDA's DAE, consistent at every step).
class DepthResolvedLayer {
public:
  DepthResolvedLayer(const Layer1DScene& s, const rheology::VibrationLaw& law)
      : scene(s), rheology(law, s.material, s.regularisation), fe(s.degree), dof_handler(triangulation) {}
  DepthResolvedLayer(const Layer1DScene& s, const rheology::TemperatureLaw& law)
      : scene(s), rheology(law, s.material, s.regularisation), fe(s.degree), dof_handler(triangulation),
        thermal(true) {}
  Layer1DResult run();
  /// The last solution at depth coordinate z (finite-element interpolation).
  double velocity(double z) const;
  /// The last solution's temperature at z (thermal layers only).
  double temperature(double z) const;
  void error_quadrature(std::vector<double>& z, std::vector<double>& w) const;
  std::vector<double> values_at(const std::vector<double>& z, unsigned int block = 0) const;
  std::vector<std::string> write_vtu_series(const std::string& dir) const;

private:
  void setup_system();
  double local_amplitude(double t, double z) const;
  bool assemble(double t, const BlockVector<double>& y, BlockVector<double>& residual, bool tangent);
  void apply_dirichlet(const BlockVector<double>& y, BlockVector<double>& residual, BlockSparseMatrix<double>* matrix) const;
  void apply_temperature_base(double t, const BlockVector<double>& y, BlockVector<double>& residual,
                              BlockSparseMatrix<double>* matrix) const;
  bool factorize_jacobian(std::string& why);
  bool solve_steady(Layer1DResult& result);
  bool solve_stage(Layer1DResult& result);
  double line_search(double norm);
  bool solve_transient(Layer1DResult& result);
  LayerSnapshot snapshot(double t) const;
  LayerHistoryRow history_row(const LayerSnapshot& s) const;
  // The quadrature of the mass matrix, the residual and Jacobian, and the outputs (degree + 2 points): the outputs
  // show the law where the solver evaluates it.
  QGauss<1> quadrature() const { return QGauss<1>(scene.degree + 2); }

  unsigned int n_blocks() const { return thermal ? 2u : 1u; }
  std::vector<types::global_dof_index> block_sizes() const {
    return std::vector<types::global_dof_index>(n_blocks(), dof_handler.n_dofs());
  }

  Layer1DScene scene;
  GranularRheology rheology;
  Triangulation<1> triangulation;
  FE_Q<1> fe;
  DoFHandler<1> dof_handler;
  bool thermal = false;  // Theta is the second block
  BlockSparsityPattern sparsity;
  BlockSparseMatrix<double> jacobian, mass;
  BlockVector<double> solution;
  BlockVector<double> newton_residual, newton_update, trial, trial_residual;  // the steady solve's Newton iterations
  std::map<types::global_dof_index, double> dirichlet;  // velocity dof -> value (u(0) = 0; u(h) = U)
  SparseDirectUMFPACK direct;
  double pressure_scale = 1.0;
  // The temperature rows are multiplied by this (pressure_scale / h), so that the Newton test's one tolerance on the
  // residual's max norm weighs both equations alike.
  double temperature_row_scale = 1.0;
  types::global_dof_index top_dof = 0;   // the dof at z = h
  types::global_dof_index base_dof = 0;  // the dof at z = 0
  std::vector<std::pair<double, BlockVector<double>>> stored;  // the solution at each output time
};

// Mesh, dofs, the Dirichlet values, the sparsity of the Jacobian, the mass matrix.
void DepthResolvedLayer::setup_system() {
  const double h = scene.thickness, q = scene.grading;
  dof_handler.clear();
  triangulation.clear();
  stored.clear();
  GridGenerator::subdivided_hyper_cube(triangulation, scene.cells, 0.0, 1.0, true);
  // Grading toward the top (the free surface, where p -> 0 and the Bagnold profile is singular):
  // z = h (1 - (1 - s)^q) puts cells of size ~ h (1/n)^q there.
  GridTools::transform([h, q](const Point<1>& p) { return Point<1>(h * (1.0 - std::pow(1.0 - p[0], q))); },
                       triangulation);
  dof_handler.distribute_dofs(fe);
  // Every block couples to every block through the cells' dofs: the one-field pattern in each.
  DynamicSparsityPattern dsp(dof_handler.n_dofs());
  DoFTools::make_sparsity_pattern(dof_handler, dsp);
  sparsity.reinit(n_blocks(), n_blocks());
  for (unsigned int a = 0; a < n_blocks(); ++a)
    for (unsigned int b = 0; b < n_blocks(); ++b) sparsity.block(a, b).copy_from(dsp);
  sparsity.collect_sizes();
  jacobian.reinit(sparsity);
  mass.reinit(sparsity);
  solution.reinit(block_sizes());
  // The dofs at z = h and z = 0: the vertex dofs of the top cell's right end and the base cell's left end.
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    if (cell->at_boundary(1)) top_dof = cell->vertex_dof_index(1, 0);
    if (cell->at_boundary(0)) base_dof = cell->vertex_dof_index(0, 0);
  }
  dirichlet.clear();
  VectorTools::interpolate_boundary_values(dof_handler, 0, Functions::ZeroFunction<1>(), dirichlet);
  if (scene.drive == LayerDrive::top_velocity)
    VectorTools::interpolate_boundary_values(dof_handler, 1, Functions::ConstantFunction<1>(scene.top_value),
                                             dirichlet);
  pressure_scale = std::max(scene.pressure(0.0), 1e-12);
  temperature_row_scale = pressure_scale / h;
  rheology.set_pressure_floor(1e-12 * pressure_scale);
  // M_ij = int phi rho_s N_i N_j dz.
  const QGauss<1> quadrature = this->quadrature();
  FEValues<1> fv(fe, quadrature, update_values | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_m(n, n);
  std::vector<types::global_dof_index> idx(n);
  const double rho_bulk = scene.material.phi * scene.material.rho_s;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    cell_m = 0.0;
    for (unsigned int qp = 0; qp < quadrature.size(); ++qp)
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < n; ++j)
          cell_m(i, j) += rho_bulk * fv.shape_value(i, qp) * fv.shape_value(j, qp) * fv.JxW(qp);
    cell->get_dof_indices(idx);
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int j = 0; j < n; ++j) mass.block(0, 0).add(idx[i], idx[j], cell_m(i, j));
  }
}

double DepthResolvedLayer::local_amplitude(double t, double z) const {
  return scene.shaking.amplitude_at(t, z);
}

// R(u) = int tau(u_z) N_i' dz - int phi rho_s [g sin(theta) + a_b(t)] N_i dz - tau_top N_i(h): the stationary part of
// the residual (the inertia term M du/dt is added by the time integrator). With `tangent`, also
// K_ij = dR_i/du_j = int (d tau/d gamma_dot) N_j' N_i' dz (Newton's Jacobian; p is given, so no dp term
// in 1D). A thermal layer adds the temperature rows (scaled by temperature_row_scale) and the couplings:
// d tau/d Theta = gamma_dot d eta/d Theta in the velocity rows, -d Theta_b/d gamma_dot in the temperature rows.
// Returns false on a non-finite value.
bool DepthResolvedLayer::assemble(double t, const BlockVector<double>& y, BlockVector<double>& residual, bool tangent) {
  const QGauss<1> quadrature = this->quadrature();
  FEValues<1> fv(fe, quadrature, update_values | update_gradients | update_quadrature_points | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  Vector<double> cell_r(n), cell_rt(n);
  FullMatrix<double> cell_k(n, n), cell_kut(n, n), cell_ktu(n, n), cell_ktt(n, n);
  std::vector<types::global_dof_index> idx(n);
  std::vector<Tensor<1, 1>> grad(quadrature.size()), theta_grad(quadrature.size());
  std::vector<double> theta(quadrature.size(), 0.0);
  residual.reinit(block_sizes());
  if (tangent) jacobian = 0.0;
  // The body force per volume: gravity's downslope part and the base's inertial forcing (in the base's frame).
  const double body =
      scene.material.phi * scene.material.rho_s * (scene.gravity * std::sin(scene.angle) + scene.base_acceleration_at(t));
  const double f = scene.shaking.frequency_at(t);
  const double ell2 = thermal ? std::pow(rheology.diffusion_length(), 2) : 0.0;
  const double st = temperature_row_scale;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    fv.get_function_gradients(y.block(0), grad);
    if (thermal) {
      fv.get_function_values(y.block(1), theta);
      fv.get_function_gradients(y.block(1), theta_grad);
    }
    cell_r = 0.0;
    cell_k = 0.0;
    cell_rt = 0.0;
    cell_kut = 0.0;
    cell_ktu = 0.0;
    cell_ktt = 0.0;
    for (unsigned int qp = 0; qp < quadrature.size(); ++qp) {
      const double z = fv.quadrature_point(qp)[0], JxW = fv.JxW(qp);
      const double gdot = grad[qp][0], p = scene.pressure(z), A = local_amplitude(t, z);
      const auto v = rheology.viscosity(gdot, p, A, f, theta[qp]);
      const double tau = v.eta * gdot;
      const double body_q = body + (scene.extra_body_force ? scene.extra_body_force(z) : 0.0);
      for (unsigned int i = 0; i < n; ++i) {
        cell_r(i) += (tau * fv.shape_grad(i, qp)[0] - body_q * fv.shape_value(i, qp)) * JxW;
        if (tangent)
          for (unsigned int j = 0; j < n; ++j)
            cell_k(i, j) += v.tangent * fv.shape_grad(j, qp)[0] * fv.shape_grad(i, qp)[0] * JxW;
      }
      if (!thermal) continue;
      // Theta_b's derivative by the signed gamma_dot: d/d|gamma_dot| times its sign.
      auto b = rheology.bulk_temperature(gdot, p, A, f, scene.bulk_temperature_share);
      if (scene.extra_heat_source) b.value += scene.extra_heat_source(z);
      const double db = b.d_gamma_dot * (gdot > 0.0 ? 1.0 : gdot < 0.0 ? -1.0 : 0.0);
      const double dtau_dtheta = gdot * v.d_eta_d_Theta;
      for (unsigned int i = 0; i < n; ++i) {
        const double Ni = fv.shape_value(i, qp), dNi = fv.shape_grad(i, qp)[0];
        cell_rt(i) += st * (ell2 * theta_grad[qp][0] * dNi + (theta[qp] - b.value) * Ni) * JxW;
        if (tangent)
          for (unsigned int j = 0; j < n; ++j) {
            const double Nj = fv.shape_value(j, qp), dNj = fv.shape_grad(j, qp)[0];
            cell_kut(i, j) += dtau_dtheta * Nj * dNi * JxW;
            cell_ktu(i, j) -= st * db * dNj * Ni * JxW;
            cell_ktt(i, j) += st * (ell2 * dNj * dNi + Nj * Ni) * JxW;
          }
      }
    }
    cell->get_dof_indices(idx);
    for (unsigned int i = 0; i < n; ++i) {
      residual.block(0)(idx[i]) += cell_r(i);
      if (thermal) residual.block(1)(idx[i]) += cell_rt(i);
      if (tangent)
        for (unsigned int j = 0; j < n; ++j) {
          jacobian.block(0, 0).add(idx[i], idx[j], cell_k(i, j));
          if (thermal) {
            jacobian.block(0, 1).add(idx[i], idx[j], cell_kut(i, j));
            jacobian.block(1, 0).add(idx[i], idx[j], cell_ktu(i, j));
            jacobian.block(1, 1).add(idx[i], idx[j], cell_ktt(i, j));
          }
        }
    }
  }
  if (scene.drive == LayerDrive::top_stress) residual.block(0)(top_dof) -= scene.top_value;
  if (thermal) apply_temperature_base(t, y, residual, tangent ? &jacobian : nullptr);
  for (double r : residual)
    if (!std::isfinite(r)) return false;
  return true;
}

// The temperature's base row: s (Theta(0) - Theta_b(0) - Theta_w(p(0), A(t, 0), f)) = 0 with s = pressure_scale
// (Theta is dimensionless), Theta_b(0) = c_s I(0) + Theta_v. I(0) is not taken from u'(0), which converges one order
// slower than u, but from the wall stress: the base row's residual before its velocity condition replaces it is the
// reaction, R_0 = -tau(0) (to the inertia of the base cell's mass, O(dz), in a transient), which converges faster than
// u itself; I(0) is then the law's inversion mu(I, Theta(0), p_tilde(0)) = |tau(0)| / p(0) (0 for a base at rest
// below yield). In the Jacobian: s on the diagonal, less s c_s dI(0)/dy_j, whose dependence on y runs through R_0
// (the base velocity row's own Jacobian row) and through Theta(0). Without shaking Theta_w = Theta_v = 0.
void DepthResolvedLayer::apply_temperature_base(double t, const BlockVector<double>& y, BlockVector<double>& residual,
                                                BlockSparseMatrix<double>* matrix) const {
  const double p0 = std::max(scene.pressure(0.0), rheology.pressure_floor());
  const double A0 = local_amplitude(t, 0.0), f = scene.shaking.frequency_at(t);
  const auto& law = rheology.temperature_law();
  const double p_tilde0 = rheology::p_tilde(p0, scene.material.E);
  const double Theta0 = y.block(1)(base_dof);
  const double R0 = residual.block(0)(base_dof);
  const double I0 = law.I_of_mu(std::abs(R0) / p0, Theta0, p_tilde0);
  const double c_s = law.parameters().shear_temperature;
  const double target = c_s * (std::isfinite(I0) ? I0 : 0.0) +
                        scene.bulk_temperature_share * rheology.vibration_temperature(p0, A0, f).value +
                        rheology.wall_temperature(p0, A0, f).value + scene.extra_base_temperature;
  const double s = pressure_scale;
  residual.block(1)(base_dof) = s * (Theta0 - target);
  if (!matrix) return;
  // dI(0)/d mu_wall = 1 / mu_I and dI(0)/d Theta(0) = -mu_Theta / mu_I where the base flows; 0 at rest.
  double dI_dmu = 0.0, dI_dTheta = 0.0;
  if (I0 > 0.0 && std::isfinite(I0)) {
    const auto mu = law.mu(I0, Theta0, p_tilde0);
    if (mu.d_I > 0.0 && std::isfinite(mu.d_I)) {
      dI_dmu = 1.0 / mu.d_I;
      dI_dTheta = -mu.d_Theta / mu.d_I;
    }
  }
  // d mu_wall / d y_j = sign(R_0) (dR_0/dy_j) / p0, from the base velocity row (blocks (0,0) and (0,1)).
  const double k = -s * c_s * dI_dmu * (R0 >= 0.0 ? 1.0 : -1.0) / p0;
  std::vector<std::pair<types::global_dof_index, double>> row_u, row_T;
  for (auto it = matrix->block(0, 0).begin(base_dof); it != matrix->block(0, 0).end(base_dof); ++it)
    row_u.emplace_back(it->column(), k * it->value());
  for (auto it = matrix->block(0, 1).begin(base_dof); it != matrix->block(0, 1).end(base_dof); ++it)
    row_T.emplace_back(it->column(), k * it->value());
  for (unsigned int c = 0; c < 2; ++c) {
    auto& row_block = matrix->block(1, c);
    for (auto it = row_block.begin(base_dof); it != row_block.end(base_dof); ++it) it->value() = 0.0;
  }
  for (const auto& [j, v] : row_u) matrix->block(1, 0).add(base_dof, j, v);
  for (const auto& [j, v] : row_T) matrix->block(1, 1).add(base_dof, j, v);
  matrix->block(1, 1).add(base_dof, base_dof, s * (1.0 - c_s * dI_dTheta));
}

// Dirichlet rows of the velocity: residual u_i - g_i, Jacobian row e_i (column entries stay: the solve is
// unsymmetric).
void DepthResolvedLayer::apply_dirichlet(const BlockVector<double>& y, BlockVector<double>& residual,
                                         BlockSparseMatrix<double>* matrix) const {
  for (const auto& [i, g] : dirichlet) {
    residual.block(0)(i) = y.block(0)(i) - g;
    if (matrix) {
      for (unsigned int c = 0; c < n_blocks(); ++c) {
        auto& row_block = matrix->block(0, c);
        for (auto it = row_block.begin(i); it != row_block.end(i); ++it) it->value() = 0.0;
      }
      matrix->block(0, 0).set(i, i, 1.0);
    }
  }
}

// Factorises the Jacobian. UMFPACK refuses a singular one (a row whose tangent stiffness d tau/d gamma_dot
// vanished, to round-off, over the cells the row touches): instead of letting deal.II's exception escape, say
// where, with the weakest diagonal entry's depth and its size against the largest, and return false.
bool DepthResolvedLayer::factorize_jacobian(std::string& why) {
  try {
    direct.initialize(jacobian);
    return true;
  } catch (const std::exception&) {
    std::size_t non_finite = 0;
    for (unsigned int a = 0; a < n_blocks(); ++a)
      for (unsigned int b = 0; b < n_blocks(); ++b)
        for (auto it = jacobian.block(a, b).begin(); it != jacobian.block(a, b).end(); ++it)
          if (!std::isfinite(it->value())) ++non_finite;
    if (non_finite > 0) {
      why = "the Jacobian has " + std::to_string(non_finite) +
            " non-finite entries (the law's tangent stiffness overflowed): UMFPACK cannot factorise it";
      return false;
    }
    // The velocity rows' diagonal (the temperature rows' holds ell^2/dz + dz > 0 whatever the flow).
    double largest = 0.0, weakest = std::numeric_limits<double>::infinity();
    types::global_dof_index at = 0;
    const auto& velocity_rows = jacobian.block(0, 0);
    for (types::global_dof_index i = 0; i < velocity_rows.m(); ++i) {
      const double a = std::abs(velocity_rows.diag_element(i));
      largest = std::max(largest, a);
      if (a < weakest) {
        weakest = a;
        at = i;
      }
    }
    std::map<types::global_dof_index, Point<1>> support;
    DoFTools::map_dofs_to_support_points(MappingQ1<1>(), dof_handler, support);
    why = "the Jacobian is singular (UMFPACK cannot factorise it): its weakest diagonal entry, at z = " +
          rheology::format_short(support.count(at) ? support.at(at)[0] : 0.0) + " m of a " +
          rheology::format_short(scene.thickness) + " m layer, is " +
          rheology::format_short(largest > 0.0 ? weakest / largest : 0.0) +
          " of the largest: the law's tangent stiffness d tau/d gamma_dot vanishes there to round-off (a rate "
          "part that saturates at large I, near a free surface where p -> 0, does this; raise the regularisation "
          "lambda or the mesh grading)";
    return false;
  }
}

// Steady state by Newton's method with a backtracking line search, continued in the regularisation:
// lambda starts at a fraction of the flow's rate scale and falls tenfold per stage to its target, each
// stage starting from the last (the unregularised yield problem has no good start of its own).
bool DepthResolvedLayer::solve_steady(Layer1DResult& result) {
  const auto stages = scene.regularisation.continuation(continuation_start_rate(scene.material, pressure_scale));
  for (const auto& [i, g] : dirichlet) solution.block(0)(i) = g;
  newton_update.reinit(block_sizes());
  for (const auto& stage : stages) {
    rheology.set_regularisation(stage);
    if (!solve_stage(result)) return false;
  }
  return true;
}

// Newton iterations at the current regularisation until the residual's max norm is below newton_tolerance of
// the base pressure; false, with result.diagnosis set, when they fail (a non-finite residual, a singular
// Jacobian, a direction no step length accepts, or the iteration budget spent).
bool DepthResolvedLayer::solve_stage(Layer1DResult& result) {
  const double tolerance = scene.newton_tolerance * pressure_scale;
  for (unsigned int it = 0; it < scene.max_newton_iterations; ++it) {
    if (!assemble(0.0, solution, newton_residual, true)) {
      result.diagnosis = "non-finite residual at Newton iteration " + std::to_string(it) +
                         " (the law returned NaN or infinity: check the pressure and the shaking inputs)";
      return false;
    }
    apply_dirichlet(solution, newton_residual, &jacobian);
    const double norm = newton_residual.linfty_norm();
    if (norm <= tolerance) return true;
    std::string singular;
    if (!factorize_jacobian(singular)) {
      result.diagnosis = "Newton iteration " + std::to_string(it) + " at regularisation " +
                         rheology.regularisation().describe() + ": " + singular;
      return false;
    }
    direct.vmult(newton_update, newton_residual);
    newton_update *= -1.0;
    const double alpha = line_search(newton_residual.l2_norm());
    const bool accepted = alpha > 0.0;
    ++result.newton_iterations;
    if (!accepted &&
        newton_update.linfty_norm() <= newton::stalled_update * std::max(solution.linfty_norm(), 1e-300))
      return true;  // at the residual's round-off floor with a negligible update
    if (!accepted) {
      result.diagnosis = "Newton stalled at regularisation " + rheology.regularisation().describe() +
                         ": no step along the Newton direction lowers the residual (" +
                         rheology::format_short(norm / pressure_scale) +
                         " of the base pressure); refine the mesh or raise the regularisation";
      return false;
    }
    solution = trial;
  }
  result.diagnosis = "Newton did not converge in " + std::to_string(scene.max_newton_iterations) +
                     " iterations at regularisation " + rheology.regularisation().describe();
  return false;
}

// Newton's step length along newton_update by backtracking on the residual's 2-norm (newton_line_search.hpp;
// the max norm, the convergence test, is not one the Newton direction descends), leaving the accepted trial
// solution in `trial`; 0 when no halving is accepted.
double DepthResolvedLayer::line_search(double norm) {
  return newton::backtrack(
      [&](double a) {
        trial = solution;
        trial.add(a, newton_update);
        if (!assemble(0.0, trial, trial_residual, false)) return -1.0;
        apply_dirichlet(trial, trial_residual, nullptr);
        return trial_residual.l2_norm();
      },
      norm, newton::halvings_without_fallback);
}

bool DepthResolvedLayer::solve_transient(Layer1DResult& result) {
  using VectorType = BlockVector<double>;
  typename SUNDIALS::IDA<VectorType>::AdditionalData data(
      0.0, scene.t_end, scene.initial_step > 0.0 ? scene.initial_step : scene.t_end / 1000.0, scene.output_every,
      1e-14 * scene.t_end, 5, 10, 0.0,
      // Absolute velocity tolerance: a millionth of the layer's velocity scale (the top velocity, or
      // sqrt(g h) for gravity and stress drives); a flow that stops decays towards 0, where only this counts.
      1e-6 * std::max(scene.drive == LayerDrive::top_velocity ? scene.top_value : 0.0,
                      std::sqrt(std::max(scene.gravity, 1e-3) * scene.thickness)),
      1e-6);
  SUNDIALS::IDA<VectorType> ida(data);
  std::string failure;
  ida.reinit_vector = [this](VectorType& v) { v.reinit(block_sizes()); };
  // A budget of residual evaluations: IDA that creeps forward in ever smaller steps is stopped with a
  // diagnosis rather than left to run for hours.
  std::size_t evaluations = 0;
  const std::size_t max_evaluations = 100000;
  ida.residual = [&](const double t, const VectorType& y, const VectorType& y_dot, VectorType& res) -> int {
    if (++evaluations > max_evaluations) {
      if (failure.empty())
        failure = "more than " + std::to_string(max_evaluations) + " residual evaluations by t = " +
                  rheology::format_short(t) + " s";
      return -1;  // unrecoverable
    }
    if (!assemble(t, y, res, false)) {
      failure = "non-finite residual at t = " + std::to_string(t) + " s";
      return 1;  // recoverable: IDA retries with a smaller step
    }
    mass.vmult_add(res, y_dot);
    apply_dirichlet(y, res, nullptr);
    return 0;
  };
  ida.setup_jacobian = [&](const double t, const VectorType& y, const VectorType&, const double alpha) -> int {
    BlockVector<double> r;
    if (!assemble(t, y, r, true)) return 1;
    if (!std::isfinite(alpha)) {
      // IDA's step size has fallen to zero (alpha = 1/h times its BDF coefficient): the flow accelerates faster than
      // any step follows. Say so, and stop, rather than factorise an infinite matrix.
      failure = "at t = " + rheology::format_short(t) + " s IDA's step size fell to zero: the layer accelerates without "
                "bound there (a weakened skin that no shear rate the steps can follow holds; with the temperature law, "
                "a free surface where p -> 0 makes the bulk term ~1/p)";
      return -1;  // unrecoverable
    }
    jacobian.add(alpha, mass);  // J = alpha M + K
    apply_dirichlet(y, r, &jacobian);
    std::string singular;
    if (!factorize_jacobian(singular)) {
      failure = "at t = " + rheology::format_short(t) + " s, " + singular;
      return 1;  // recoverable: IDA retries with a smaller step (a larger alpha M)
    }
    return 0;
  };
  ida.solve_with_jacobian = [&](const VectorType& rhs, VectorType& dst, const double) -> int {
    direct.vmult(dst, rhs);
    ++result.newton_iterations;
    return 0;
  };
  ida.differential_components = [&]() {
    // The velocity's free dofs; its Dirichlet dofs and the whole temperature block (quasi-steady) are algebraic.
    const auto size = static_cast<types::global_dof_index>(solution.size());
    IndexSet differential(size);
    differential.add_range(0, dof_handler.n_dofs());
    for (const auto& [i, g] : dirichlet) differential.subtract_set([&] {
        IndexSet one(size);
        one.add_index(i);
        return one;
      }());
    return differential;
  };
  // Where the shaking switches on or off the residual jumps in time: IDA, whose step size and order were
  // chosen for the smooth flow before, is restarted at the first output time at or after each switch (from
  // order 1 and a small step, with consistent initial values), rather than left to cross the jump with its
  // history. (deal.II 9.4's wrapper stops only at output times, so a switch off the output grid is crossed by
  // IDA's own step control first.)
  const std::vector<double> switches = scene.shaking.switches();
  std::size_t next_switch = 0;
  ida.solver_should_restart = [&](const double t, VectorType&, VectorType&) {
    bool restart = false;
    while (next_switch < switches.size() && switches[next_switch] <= t + 1e-9 * scene.output_every) {
      restart = t > 0.0;
      ++next_switch;
    }
    if (restart) ++result.restarts;
    return restart;
  };
  double last_t = 0.0, slip = 0.0, last_rate = 0.0, bulk_displacement = 0.0, last_bulk_velocity = 0.0;
  std::string missed;
  ida.output_step = [&](const double t, const VectorType& y, const VectorType&, const unsigned int step) {
    // deal.II 9.4 calls IDASolve once per output period and, in a release build, ignores its error code:
    // an output time off the grid means IDA stopped short (step limit or repeated convergence failures).
    const double expected = std::min(scene.t_end, step * scene.output_every);
    if (missed.empty() && step > 0 && std::abs(t - expected) > 1e-6 * scene.output_every)
      missed = "IDA stopped at t = " + rheology::format_short(t) + " s, " + rheology::format_short(expected - t) +
               " s short of the output time " + rheology::format_short(expected) +
               " s (too many steps or repeated Newton failures: the flow's start or stop is too stiff for "
               "this regularisation; raise numerics.lambda or shorten numerics.output_every)";
    solution = y;
    result.snapshots.push_back(snapshot(t));
    auto row = history_row(result.snapshots.back());
    slip += 0.5 * (row.slip_rate + last_rate) * (t - last_t);
    row.slip = slip;
    last_rate = row.slip_rate;
    bulk_displacement += 0.5 * (row.bulk_velocity + last_bulk_velocity) * (t - last_t);
    row.bulk_displacement = bulk_displacement;
    last_bulk_velocity = row.bulk_velocity;
    last_t = t;
    result.history.push_back(row);
    stored.emplace_back(t, y);
  };
  // The initial state: the steady state of the scene at t = 0 (a layer pre-stressed by its load, resting or
  // creeping under it before anything changes), so that the initial condition is consistent (du/dt = 0)
  // and IDA does not have to resolve a nanosecond start-up transient of a suddenly applied load.
  VectorType y(block_sizes()), y_dot(block_sizes());
  {
    Layer1DResult initial;
    if (solve_steady(initial)) {
      y = solution;
      result.newton_iterations += initial.newton_iterations;
    } else {
      solution = 0.0;
      for (const auto& [i, g] : dirichlet) y.block(0)(i) = g;
    }
    rheology.set_regularisation(scene.regularisation);
  }
  StderrCapture sundials_output;  // IDA prints its warnings to stderr: keep them for the result
  try {
    result.time_steps = ida.solve_dae(y, y_dot);
    result.solver_messages = sundials_output.finish();
  } catch (const std::exception& e) {
    result.solver_messages = sundials_output.finish();
    // Our own reason, when there is one, is the cause; the solver's message (e.g. UMFPACK's on the matrix that
    // followed) then only repeats it.
    result.diagnosis = "time integration failed: " + (failure.empty() ? one_line_message(e).substr(0, 400) : failure);
    return false;
  }
  solution = y;
  if (!missed.empty() || evaluations > max_evaluations) {
    result.diagnosis = (missed.empty() ? std::string("IDA did not finish") : missed) +
                       (failure.empty() ? std::string() : " [" + failure + "]");
    return false;
  }
  return true;
}

LayerSnapshot DepthResolvedLayer::snapshot(double t) const {
  LayerSnapshot s;
  s.t = t;
  // The assembly's quadrature (with degree + 1 points the top point of a coarse top cell lay deeper than the
  // assembly's, and a weakened skin near the free surface, p -> 0, acted on the solution without showing in
  // mu_s_ratio).
  const QGauss<1> quadrature = this->quadrature();
  FEValues<1> fv(fe, quadrature, update_values | update_gradients | update_quadrature_points | update_JxW_values);
  std::vector<double> val(quadrature.size()), theta(quadrature.size(), 0.0);
  std::vector<Tensor<1, 1>> grad(quadrature.size());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    fv.get_function_values(solution.block(0), val);
    fv.get_function_gradients(solution.block(0), grad);
    if (thermal) fv.get_function_values(solution.block(1), theta);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      const double z = fv.quadrature_point(q)[0], p = scene.pressure(z), A = local_amplitude(t, z);
      const auto v = rheology.viscosity(grad[q][0], p, A, scene.shaking.frequency_at(t), theta[q]);
      s.z.push_back(z);
      if (thermal) s.Theta.push_back(theta[q]);
      s.u.push_back(val[q]);
      s.gamma_dot.push_back(grad[q][0]);
      s.tau.push_back(v.eta * grad[q][0]);
      s.p.push_back(p);
      s.mu.push_back(v.mu);
      s.I.push_back(v.I);
      s.Gamma.push_back(v.Gamma);
      s.A2_over_p.push_back(v.p_tilde > 0.0 ? rheology::A2_over_p(v.A_tilde, v.p_tilde) : 0.0);
      s.f_tilde.push_back(v.f_tilde);
      s.mu_s_ratio.push_back(v.mu_s_ratio);
      s.well_posedness.push_back(v.well_posedness);
      s.weight.push_back(fv.JxW(q));
    }
  }
  return s;
}

// The history row of the current solution, from its snapshot `s`.
LayerHistoryRow DepthResolvedLayer::history_row(const LayerSnapshot& s) const {
  LayerHistoryRow row;
  row.t = s.t;
  row.shaking = scene.shaking.active(s.t);
  row.slip_rate = solution.block(0)(top_dof);
  // The bulk's velocity: the mass-weighted median of u (density uniform: the weights are the assembly's JxW).
  {
    std::vector<std::pair<double, double>> uw;
    double total = 0.0;
    for (std::size_t k = 0; k < s.z.size(); ++k) {
      uw.emplace_back(s.u[k], s.weight[k]);
      total += s.weight[k];
    }
    std::sort(uw.begin(), uw.end());
    double below = 0.0;
    for (const auto& [u, w] : uw) {
      below += w;
      if (below >= 0.5 * total) {
        row.bulk_velocity = u;
        break;
      }
    }
  }
  // Effective friction at the base: tau / sigma at the lowest quadrature point; band width: where the
  // shear rate exceeds 10 % of its maximum (the quadrature points' spacing resolves it).
  if (!s.z.empty()) row.effective_friction = s.tau.front() / std::max(s.p.front(), 1e-300);
  double gmax = 0.0;
  for (double g : s.gamma_dot) gmax = std::max(gmax, std::abs(g));
  if (gmax > 0.0) {
    double lo = scene.thickness, hi = 0.0;
    for (std::size_t k = 0; k < s.z.size(); ++k)
      if (std::abs(s.gamma_dot[k]) > 0.1 * gmax) {
        lo = std::min(lo, s.z[k]);
        hi = std::max(hi, s.z[k]);
      }
    row.band_width = std::max(0.0, hi - lo);
  }
  return row;
}


Layer1DResult DepthResolvedLayer::run() {
  const auto t0 = std::chrono::steady_clock::now();
  Layer1DResult result;
  setup_system();
  result.n_dofs = dof_handler.n_dofs();
  const auto& s = scene;
  result.active.push_back("solver: 1D depth-resolved layer (laterally uniform scene), Q" + std::to_string(s.degree) +
                          " elements, " + std::to_string(s.cells) + " cells" +
                          (s.grading > 1.0 ? " graded toward the top (exponent " + rheology::format_short(s.grading) + ")" : ""));
  result.active.push_back(std::string("drive: ") +
                          (s.drive == LayerDrive::gravity       ? "gravity alone"
                           : s.drive == LayerDrive::top_stress ? "top shear stress"
                                                                : "top velocity"));
  result.active.push_back(s.shaking.present()
                              ? "vibration: on (" +
                                    (s.shaking.has_record()
                                         ? "a record of " + std::to_string(s.shaking.record_t.size()) + " rows, " +
                                               rheology::format_short(s.shaking.first_on()) + " - " +
                                               rheology::format_short(s.shaking.last_on()) + " s"
                                         : "A = " + rheology::format_short(s.shaking.A) + " m, f = " +
                                               rheology::format_short(s.shaking.f) + " Hz") +
                                    (s.shaking.attenuation_length > 0.0
                                         ? ", attenuated over " + rheology::format_short(s.shaking.attenuation_length) + " m"
                                         : "") +
                                    (thermal ? "): it heats the layer, at the base (Theta_w) and in the bulk (Theta_v)"
                                             : "): the weakening law is evaluated where the shaking is on")
                              : std::string("vibration: off (no shaking in the scene)") +
                                    (thermal ? ": the layer's temperature is the shear's own" : ": the unvibrated mu(I) law alone"));
  if (thermal) {
    const auto& m = s.material;
    const double p_ref = pressure_scale;
    result.active.push_back(
        "law: the temperature law, mu(I, Theta, p_tilde) with the granular temperature Theta = rho_s T / p a second field "
        "(ell^2 Theta'' = Theta - Theta_b, ell = " + rheology::format_short(rheology.diffusion_length()) +
        " m; Theta(0) = Theta_b + Theta_w at the base, insulating top); quasi-steady in time (it relaxes in a few grain "
        "times, d sqrt(rho_s / p) = " + rheology::format_short(m.d * std::sqrt(m.rho_s / p_ref)) + " s at the base)");
  } else {
    result.active.push_back("law: the gated vibration-weakening law (mu(I) weakened by the local shaking's groups)");
  }
  if (!s.base_acceleration_t.empty()) {
    double a_max = 0.0;
    for (double a : s.base_acceleration) a_max = std::max(a_max, std::abs(a));
    result.active.push_back("inertial forcing: an accelerating base (" + std::to_string(s.base_acceleration_t.size()) +
                            " samples, peak " + rheology::format_short(a_max) + " m/s^2), a body force in the base's frame");
  } else {
    result.active.push_back("inertial forcing: off (the base does not accelerate in this scene)");
  }
  result.active.push_back("regularisation: " + s.regularisation.describe());
  if (s.steady) {
    result.active.push_back("time: steady state (Newton with line search, continued in the regularisation)");
  } else {
    std::string restarts;
    for (double t : s.shaking.switches())
      if (t < s.t_end) restarts += (restarts.empty() ? "" : ", ") + rheology::format_short(t);
    result.active.push_back("time: SUNDIALS IDA (variable order BDF) to t = " + rheology::format_short(s.t_end) + " s" +
                            (restarts.empty() ? std::string()
                                              : ", restarted where the shaking switches on or off (t = " + restarts + " s)"));
  }
  if (s.steady) {
    result.converged = solve_steady(result);
    result.snapshots.push_back(snapshot(0.0));
    result.history.push_back(history_row(result.snapshots.back()));
    stored.emplace_back(0.0, solution);
  } else {
    result.converged = solve_transient(result);
  }
  // Resolution: a shear band narrower than two cells is not resolved.
  if (result.converged && !result.history.empty()) {
    double h_max = 0.0;
    for (const auto& cell : triangulation.active_cell_iterators()) h_max = std::max(h_max, cell->diameter());
    double band = 0.0;
    for (const auto& row : result.history) band = std::max(band, row.band_width);
    if (band > 0.0 && band < 2.0 * h_max)
      result.active.push_back("warning: the shear band (" + rheology::format_short(band) +
                              " m) is narrower than two cells (" + rheology::format_short(2.0 * h_max) +
                              " m): the mesh is too coarse to resolve it; raise numerics.cells");
  }
  // Well-posedness (Barker et al. 2015): the flowing part of the layer where C(I) >= 0.
  for (const auto& snap : result.snapshots) {
    double ill = 0.0;
    for (std::size_t k = 0; k < snap.z.size(); ++k)
      if (snap.I[k] > 1e-6 && snap.well_posedness[k] >= 0.0) ill += snap.weight[k];
    result.ill_posed_flowing_fraction = std::max(result.ill_posed_flowing_fraction, ill / s.thickness);
  }
  if (result.ill_posed_flowing_fraction > 0.0)
    result.active.push_back("warning: the flowing layer lies in Barker et al.'s ill-posed range over " +
                            rheology::format_short(100.0 * result.ill_posed_flowing_fraction) +
                            " % of its thickness (C(I) >= 0; as a 2D flow it may not converge under refinement); "
                            "consider regularisation = \"barker_gray\"");
  // Resolution check of a steady solve: the same scene with twice the cells.
  if (result.converged && s.steady && s.resolution_check) {
    Layer1DScene fine_scene = s;
    fine_scene.cells = 2 * s.cells;
    fine_scene.resolution_check = false;
    std::unique_ptr<Layer1D> fine_layer = thermal ? std::make_unique<Layer1D>(fine_scene, rheology.temperature_law())
                                                  : std::make_unique<Layer1D>(fine_scene, rheology.law());
    Layer1D& fine = *fine_layer;
    const auto fine_result = fine.run();
    if (fine_result.converged) {
      std::vector<double> z, w;
      error_quadrature(z, w);
      const auto uh = values_at(z);
      std::vector<double> uf(z.size());
      for (std::size_t q = 0; q < z.size(); ++q) uf[q] = fine.velocity(z[q]);
      double e2 = 0.0, n2 = 0.0;
      for (std::size_t q = 0; q < z.size(); ++q) {
        e2 += w[q] * (uh[q] - uf[q]) * (uh[q] - uf[q]);
        n2 += w[q] * uf[q] * uf[q];
      }
      result.resolution_estimate = n2 > 0.0 ? std::sqrt(e2 / n2) : 0.0;
      const std::string change = rheology::format_short(100.0 * result.resolution_estimate) + " %";
      if (result.resolution_estimate > 0.1) {
        result.converged = false;
        result.diagnosis = "mesh far too coarse: the velocity changes by " + change +
                           " with twice the cells; raise numerics.cells";
      } else {
        result.active.push_back("resolution check: the velocity changes by " + change + " with twice the cells");
        if (result.resolution_estimate > 0.01)
          result.active.push_back("warning: the mesh resolves the velocity only to ~" + change + "; raise numerics.cells");
      }
    } else {
      result.active.push_back("resolution check: not available (the solve with twice the cells failed: " +
                              fine_result.diagnosis + ")");
    }
  }
  for (double v : solution)
    if (!std::isfinite(v)) {
      result.converged = false;
      result.diagnosis = "non-finite velocity in the solution";
      break;
    }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::vector<std::string> DepthResolvedLayer::write_vtu_series(const std::string& dir) const {
  std::vector<std::string> files;
  std::vector<std::pair<double, std::string>> records;
  for (std::size_t k = 0; k < stored.size(); ++k) {
    DataOut<1> data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(stored[k].second.block(0), "velocity");
    if (thermal) data_out.add_data_vector(stored[k].second.block(1), "Theta");
    data_out.build_patches(scene.degree);
    char name[64];
    std::snprintf(name, sizeof name, "solution-%04zu.vtu", k);
    std::ostringstream o;
    data_out.write_vtu(o);
    const std::string path = (std::filesystem::path(dir) / name).string();
    rheology::write_file_atomically(path, o);
    files.push_back(path);
    records.emplace_back(stored[k].first, name);
  }
  std::ostringstream pvd;
  DataOutBase::write_pvd_record(pvd, records);
  const std::string path = (std::filesystem::path(dir) / "solution.pvd").string();
  rheology::write_file_atomically(path, pvd.str());
  files.push_back(path);
  return files;
}

double DepthResolvedLayer::velocity(double z) const {
  Functions::FEFieldFunction<1> u(dof_handler, solution.block(0));
  return u.value(Point<1>(std::clamp(z, 0.0, scene.thickness)));
}

double DepthResolvedLayer::temperature(double z) const {
  if (!thermal) throw std::logic_error("temperature(): the layer has no temperature field (a gated law)");
  Functions::FEFieldFunction<1> Theta(dof_handler, solution.block(1));
  return Theta.value(Point<1>(std::clamp(z, 0.0, scene.thickness)));
}

void DepthResolvedLayer::error_quadrature(std::vector<double>& z, std::vector<double>& w) const {
  const QGauss<1> quadrature(scene.degree + 3);
  FEValues<1> fv(fe, quadrature, update_quadrature_points | update_JxW_values);
  z.clear();
  w.clear();
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    for (unsigned int q = 0; q < quadrature.size(); ++q) {
      z.push_back(fv.quadrature_point(q)[0]);
      w.push_back(fv.JxW(q));
    }
  }
}

std::vector<double> DepthResolvedLayer::values_at(const std::vector<double>& z, unsigned int block) const {
  if (block >= n_blocks()) throw std::logic_error("values_at: no such field");
  const QGauss<1> quadrature(scene.degree + 3);
  FEValues<1> fv(fe, quadrature, update_values);
  std::vector<double> out, val(quadrature.size());
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    fv.reinit(cell);
    fv.get_function_values(solution.block(block), val);
    out.insert(out.end(), val.begin(), val.end());
  }
  if (out.size() != z.size()) throw std::logic_error("values_at: points are not the error quadrature's");
  return out;
}

}  // namespace

struct Layer1D::Impl {
  DepthResolvedLayer layer;
  Impl(const Layer1DScene& s, const rheology::VibrationLaw& law) : layer(s, law) {}
  Impl(const Layer1DScene& s, const rheology::TemperatureLaw& law) : layer(s, law) {}
};

Layer1D::Layer1D(const Layer1DScene& scene, const rheology::VibrationLaw& law) {
  scene.validate();
  impl_ = std::make_unique<Impl>(scene, law);
}

Layer1D::Layer1D(const Layer1DScene& scene, const rheology::TemperatureLaw& law) {
  scene.validate();
  impl_ = std::make_unique<Impl>(scene, law);
}

Layer1D::~Layer1D() = default;

Layer1DResult Layer1D::run() { return impl_->layer.run(); }
std::vector<std::string> Layer1D::write_vtu_series(const std::string& dir) const { return impl_->layer.write_vtu_series(dir); }
double Layer1D::velocity(double z) const { return impl_->layer.velocity(z); }
double Layer1D::temperature(double z) const { return impl_->layer.temperature(z); }
void Layer1D::error_quadrature(std::vector<double>& z, std::vector<double>& w) const { impl_->layer.error_quadrature(z, w); }
std::vector<double> Layer1D::values_at(const std::vector<double>& z) const { return impl_->layer.values_at(z); }
std::vector<double> Layer1D::temperature_values_at(const std::vector<double>& z) const {
  return impl_->layer.values_at(z, 1);
}

}  // namespace vibrheo::fem

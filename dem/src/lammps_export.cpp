#include "vibrheo/dem/lammps_export.hpp"

#include "vibrheo/dem/contact_model.hpp"
#include "vibrheo/dem/contact_parameters.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace vibrheo::dem {

void check_lammps_exportable(const ShearCellConfig& c) {
  if (c.contact != "linear" && c.contact != "hertz")
    throw std::invalid_argument("LAMMPS export: contact.normal: got \"" + c.contact +
                                "\"; allowed: \"linear\" or \"hertz\"");
  const std::string damping = damping_or_default(c.contact, c.damping);
  if (damping != "per_pair" && !(damping == "mean_pair" && c.contact == "linear"))
    throw std::invalid_argument("LAMMPS export: contact.damping: got \"" + damping + "\" with \"" + c.contact +
                                "\"; allowed: \"mean_pair\" (linear only) or \"per_pair\"");
  if (damping == "per_pair") (void)tsuji_restitution(per_pair_alpha(c));  // within the reach of pair granular's
}

namespace {

// pair granular's Tsuji damping, eta = alpha(e) sqrt(m_eff k), alpha the polynomial fit of Tsuji et al. (1992)
// that LAMMPS evaluates at the restitution coefficient its pair_coeff gives (pair_granular.cpp).
double tsuji_alpha(double e) {
  const double c[] = {1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218};
  double v = 0.0;
  for (int k = 6; k >= 0; --k) v = v * e + c[k];
  return v;
}

}  // namespace

// The engine's per-pair damping, eta = 2 shape zeta(e_n) sqrt(m_eff S) with S the tangent stiffness, written as
// pair granular's alpha sqrt(m_eff knfac) (F = knfac delta: knfac = k_n for hooke, k_n a for hertz): alpha = 2 zeta
// for linear contacts (S = knfac, shape 1), 2 sqrt(5/6) sqrt(3/2) zeta = sqrt(5) zeta for Hertz (S = 2 Y* a =
// (3/2) knfac with k_n = (4/3) Y*, shape sqrt(5/6)).
double per_pair_alpha(const ShearCellConfig& c) {
  return (c.contact == "hertz" ? std::sqrt(5.0) : 2.0) * damping_ratio(c.e_n);
}

double tsuji_restitution(double alpha) {
  const double hi_alpha = tsuji_alpha(0.0), lo_alpha = tsuji_alpha(1.0);
  if (!(alpha < hi_alpha && alpha > lo_alpha))
    throw std::invalid_argument("LAMMPS export: contact.e_n: the per-pair damping's alpha = " + std::to_string(alpha) +
                                " is outside what pair granular's Tsuji damping reaches (" + std::to_string(lo_alpha) +
                                ", " + std::to_string(hi_alpha) + "): e_n too small for the export");
  double lo = 0.0, hi = 1.0;  // tsuji_alpha(lo) > alpha > tsuji_alpha(hi)
  for (int k = 0; k < 200 && hi - lo > 1e-16; ++k) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
// The pair style. Linear contacts with the mean pair's damping: gran/hooke (frictionless) or gran/hooke/history
// (Cundall-Strack), with k_n, the per-mass gamma_n of the mean pair and k_t = kt_over_kn k_n, gamma_t = eta_t/eta_n
// gamma_n, mu_g (dampflag 1). Per-pair damping (linear or Hertz): pair granular with Tsuji damping (above) and the
// tangential model linear_nohistory with nothing in it (frictionless) or linear_history with k_t, eta_t/eta_n
// (pair granular's gamma_t is that ratio) and mu_g. Hertz: F = k_n sqrt(R* delta) delta, k_n = (4/3) Y*.
std::string pair_style_lines(const ShearCell& cell, double gamma_n) {
  const auto& c = cell.config();
  const double stiffness = cell.simulation().model().stiffness_parameter();  // k_n, or Y* for Hertz
  const ContactModelSpec spec;  // the shear cell's tangential ratios are the spec's defaults (scene_common)
  const bool hertz = c.contact == "hertz";
  const std::string damping = damping_or_default(c.contact, c.damping);
  // k_t is a fraction of the normal model's stiffness scale: k_n, or Y* d_mean (d_mean = 1) for Hertz.
  const double k_t = spec.kt_over_kn * stiffness;
  std::ostringstream s;
  s << std::setprecision(17);
  if (damping == "mean_pair") {
    const double k_n = stiffness;
    if (c.mu_g > 0.0) {
      s << "# linear spring-dashpot, k_n = E d = 1/p_tilde, per-mass gamma_n of the mean pair; Cundall-Strack\n"
        << "pair_style gran/hooke/history " << k_n << " " << k_t << " " << gamma_n << " "
        << spec.eta_t_over_eta_n * gamma_n << " " << c.mu_g << " 1\npair_coeff * *\n";
    } else {
      s << "# linear spring-dashpot, k_n = E d = 1/p_tilde, per-mass gamma_n of the mean pair, frictionless\n"
        << "pair_style gran/hooke " << k_n << " 0 " << gamma_n << " 0 0 0\npair_coeff * *\n";
    }
    return s.str();
  }
  const double alpha = per_pair_alpha(c);
  const double k_n = hertz ? 4.0 / 3.0 * stiffness : stiffness;
  s << "# " << (hertz ? "Hertz, k_n = (4/3) Y*" : "linear, k_n = E d") << ", per-pair damping as Tsuji's: the"
    << " restitution given makes LAMMPS's alpha = " << alpha << " (e_n = " << c.e_n << ")\n"
    << "pair_style granular\npair_coeff * * " << (hertz ? "hertz " : "hooke ") << k_n << " "
    << tsuji_restitution(alpha) << " damping tsuji tangential ";
  if (c.mu_g > 0.0) s << "linear_history " << k_t << " " << spec.eta_t_over_eta_n << " " << c.mu_g << "\n";
  else s << "linear_nohistory 0 0\n";
  return s.str();
}
}  // namespace

void write_lammps_cell(const ShearCell& cell, const std::string& data_path, const std::string& input_path,
                       const std::string& series_path, const LammpsDeckOptions& options) {
  const auto& c = cell.config();
  check_lammps_exportable(c);
  const auto& sim = cell.simulation();
  const auto& p = sim.particles();
  const auto& walls = sim.walls();
  const auto& box = sim.box();
  double z_min = INFINITY, z_max = -INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i) {
    z_min = std::min(z_min, p.z[i]);
    z_max = std::max(z_max, p.z[i]);
  }
  {
    std::ofstream out(data_path);
    out << std::setprecision(17);
    out << "vibrheo shear cell (units d = rho = p = 1)\n\n" << p.size() << " atoms\n3 atom types\n\n";
    out << "0 " << box.Lx << " xlo xhi\n0 " << box.Ly << " ylo yhi\n"
        << z_min - 2.0 << " " << z_max + 4.0 * (z_max - z_min) << " zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const int type = p.body[i] < 0 ? 1 : 2 + p.body[i];
      // id type diameter density x y z (density 1: mass = pi d^3 / 6)
      out << p.id[i] + 1 << " " << type << " " << 2.0 * p.radius[i] << " 1 " << box.fold_x(p.x[i]) << " "
          << box.fold_y(p.y[i]) << " " << p.z[i] << "\n";
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      out << p.id[i] + 1 << " " << p.vx[i] << " " << p.vy[i] << " " << p.vz[i];
      if (p.has_rotation()) out << " " << p.wx[i] << " " << p.wy[i] << " " << p.wz[i] << "\n";
      else out << " 0 0 0\n";
    }
    if (!out) throw std::runtime_error("cannot write " + data_path);
  }
  // H from the top wall's centre of mass: Z_origin = zcm - sum(m oz)/M.
  const auto& top = walls[1];
  double m_sum = 0.0, moz = 0.0;
  for (std::size_t k = 0; k < top.count; ++k) {
    m_sum += p.mass[top.first + k];
    moz += p.mass[top.first + k] * top.oz[k];
  }
  const double top_shift = top.oz.empty() ? 0.0 : moz / m_sum;
  const double bottom_level = walls[0].Z + cell.bottom_surface_offset();
  const auto steps = options.steps.value_or(cell.shear_total_steps());
  const double skin = options.skin.value_or(c.skin);
  const auto& bottom = walls[0];
  const auto every = cell.sample_interval();
  const double gamma_n = cell.simulation().model().mean_pair_gamma_n();
  std::ofstream in(input_path);
  in << std::setprecision(17);
  in << "# LAMMPS input generated by vibrheo: the same shear cell as vibrheo dem run\n"
     << "units lj\natom_style sphere\ndimension 3\nboundary p p f\nnewton off\ncomm_modify vel yes\n"
     << "read_data " << options.data_path_in_deck.value_or(data_path) << "\n"
     << "group flow type 1\ngroup bottom type 2\ngroup top type 3\n"
     << pair_style_lines(cell, gamma_n)
     << "neighbor " << skin << " bin\nneigh_modify delay 0 every 1 check yes exclude type 2 2 exclude type 3 3 "
     << "exclude type 2 3\n"
     << "timestep " << cell.dt() << "\n"
     << "fix integrate flow nve/sphere\n"
     << "fix still bottom freeze\n";
  if (bottom.amplitude != 0.0) {
    // Our wall: Z = Z0 + A sin(omega (t - t0)). LAMMPS's clock starts at 0 with the data file, at our
    // phase time s0 = t - t0: its displacement from the data file's position is
    // A [sin(omega (time + s0)) - sin(omega s0)], with velocity A omega cos(omega (time + s0)).
    const double s0 = sim.time() - bottom.t0;
    in << "# the vibrating bottom wall (freeze keeps its atoms out of the integration and their mass out of m_eff)\n"
       << "variable dzb equal " << bottom.amplitude << "*(sin(" << bottom.omega << "*(time+" << s0 << "))-sin("
       << bottom.omega * s0 << "))\n"
       << "variable vzb equal " << bottom.amplitude * bottom.omega << "*cos(" << bottom.omega << "*(time+" << s0
       << "))\n"
       << "fix shake bottom move variable NULL NULL v_dzb NULL NULL v_vzb\n";
  }
  in << "# top wall: the load -F_p shared by its atoms; one rigid body free in z only, keeping its vx = v\n"
     << "fix load top addforce 0 0 " << -cell.F_p() / static_cast<double>(top.count) << "\n"
     << "fix wall top rigid single force * off off on torque * off off off\n"
     ;
  if (options.write_series)
    // The columns of ShearSample, each averaged over the sample interval (step, F_tau, F_normal, H, F_tau_bottom,
    // kinetic energy, coordination): the bottom wall's contact force is its atoms' force before freeze zeroes
    // it (fix freeze's own output), the coordination LAMMPS's contacts per flow atom, walls included.
    in << "compute ftop top reduce sum fx fz\n"
     << "variable Ftau equal -c_ftop[1]\n"
     << "variable Fn equal c_ftop[2]+" << cell.F_p() << "\n"
     << "variable H equal xcm(top,z)-(" << top_shift << ")+(" << cell.top_surface_offset() << ")-(" << bottom_level
     << ")\n"
     << "variable Fbottom equal f_still[1]\n"
     << "compute ke_t flow ke\n"
     << (c.mu_g > 0.0 ? "compute ke_r flow erotate/sphere\nvariable Ekin equal c_ke_t+c_ke_r\n"
                      : "variable Ekin equal c_ke_t\n")
     << "compute contacts flow contact/atom\ncompute Z flow reduce ave c_contacts\n"
     << "fix series all ave/time 1 " << every << " " << every
     << " v_Ftau v_Fn v_H v_Fbottom v_Ekin c_Z file " << series_path << "\n"
     << "thermo " << 100 * every << "\nthermo_style custom step v_Ftau v_Fn v_H\nthermo_modify norm no\n";
  else
    in << "thermo " << steps << "\n";
  in << "run " << steps << "\n";
  if (!in) throw std::runtime_error("cannot write " + input_path);
}

}  // namespace vibrheo::dem

#include "vibrheo/dem/contact_model.hpp"

#include <cmath>
#include <stdexcept>

#include "contact/damping_mean_pair.hpp"
#include "contact/damping_per_pair.hpp"
#include "contact/normal_hertz.hpp"
#include "contact/normal_linear.hpp"
#include "contact/tangential_cundall_strack.hpp"
#include "contact/tangential_none.hpp"
#include "vibrheo/dem/contact_parameters.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem {

std::vector<std::string> normal_model_names() { return {contact::LinearNormal::name, contact::HertzNormal::name}; }
std::vector<std::string> damping_model_names() {
  return {contact::MeanPairDamping::name, contact::PerPairDamping::name};
}
std::vector<std::string> tangential_model_names() {
  return {contact::NoTangential::name, contact::CundallStrack::name};
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + ("\"" + n + "\"");
  return s;
}

void require_name(const std::string& field, const std::string& value, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (a == value) return;
  throw std::invalid_argument(field + ": got \"" + value + "\"; allowed: " + join(allowed));
}

// The compiled kernel for one composition.
template <class Normal, class Damping, class Tangential>
class ComposedModel final : public ContactModel {
public:
  ComposedModel(Normal normal, Damping damping, Tangential tangential, bool limit_damping, double e_n)
      : normal_(normal), damping_(damping), tangential_(tangential), limit_damping_(limit_damping), e_n_(e_n) {}

  std::string description() const override {
    return std::string(Normal::name) + " + " + Damping::name + " + " + Tangential::name;
  }
  bool needs_rotation() const override { return Tangential::active; }
  int history_width() const override { return Tangential::active ? 3 : 0; }
  double mean_pair_gamma_n() const override {
    if constexpr (std::is_same_v<Damping, contact::MeanPairDamping>) return damping_.gamma_n;
    return 0.0;
  }
  double stiffness_parameter() const override {
    if constexpr (std::is_same_v<Normal, contact::LinearNormal>)
      return normal_.k_n;
    else
      return normal_.Y_star;
  }

  TimeScales time_scales(double m_eff, double R_star, double v_ref) const override {
    const double zeta = damping_ratio(e_n_);
    if constexpr (std::is_same_v<Normal, contact::LinearNormal>) {
      const double k = normal_.k_n;
      // With mean_pair damping the lightest pair has gamma_n of the mean pair.
      const double gamma = std::is_same_v<Damping, contact::MeanPairDamping> ? mean_pair_gamma_n()
                                                                             : gamma_n_from_restitution(e_n_, k, m_eff);
      const double omega_sq = k / m_eff - 0.25 * gamma * gamma;
      const double zeta_pair = 0.5 * gamma / std::sqrt(k / m_eff);
      return {std::acos(-1.0) / std::sqrt(omega_sq), stability_limit(std::sqrt(k / m_eff), zeta_pair)};
    } else {
      // Hertz: the collision time depends on the impact speed; the stiffness at the largest overlap
      // of that impact, delta_max = (15 m_eff v^2 / (16 Y* sqrt(R*)))^(2/5), sets the stability limit.
      const double Y = normal_.Y_star;
      const double delta_max = std::pow(15.0 * m_eff * v_ref * v_ref / (16.0 * Y * std::sqrt(R_star)), 0.4);
      const double S = 2.0 * Y * std::sqrt(R_star * delta_max);
      return {collision_time_hertz(Y, R_star, m_eff, v_ref), stability_limit(std::sqrt(S / m_eff), zeta)};
    }
  }

  void compute(ParticleSystem& p, NeighborList& list, const PeriodicBox& box, double dt,
               ContactStats& stats) const override {
    const std::size_t n = p.size();
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.fz.begin(), p.fz.end(), 0.0);
    if constexpr (Tangential::active) {
      std::fill(p.tx.begin(), p.tx.end(), 0.0);
      std::fill(p.ty.begin(), p.ty.end(), 0.0);
      std::fill(p.tz.begin(), p.tz.end(), 0.0);
    }
    stats = ContactStats{};
    const double* x = p.x.data();
    const double* y = p.y.data();
    const double* z = p.z.data();
    const double* vx = p.vx.data();
    const double* vy = p.vy.data();
    const double* vz = p.vz.data();
    const double* rad = p.radius.data();
    const double* inv_m = p.contact_inv_mass.data();
    double* fx = p.fx.data();
    double* fy = p.fy.data();
    double* fz = p.fz.data();
    (void)dt;
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0;
      for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const std::uint32_t j = list.neighbors[k];
        const double dx = box.wrap_dx(xi - x[j]);
        const double dy = box.wrap_dy(yi - y[j]);
        const double dz = zi - z[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        const double rs = ri + rad[j];
        if (r2 >= rs * rs) {
          if constexpr (Tangential::active) {  // contact lost: forget the spring
            double* xi_hist = &list.history[3 * k];
            xi_hist[0] = xi_hist[1] = xi_hist[2] = 0.0;
          }
          continue;
        }
        const double r = std::sqrt(r2);
        const double delta = rs - r;
        const double inv_r = 1.0 / r;
        const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
        const double m_eff = 1.0 / (inv_m[i] + inv_m[j]);
        const double R_star = ri * rad[j] / rs;
        const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j], dvz = vz[i] - vz[j];
        const double vn = dvx * nx + dvy * ny + dvz * nz;
        const auto elastic = normal_(delta, R_star);
        const double eta = damping_.eta(m_eff, elastic.stiffness);
        double fn = elastic.force - eta * vn;
        if (limit_damping_ && fn < 0.0) fn = 0.0;
        double gx = fn * nx, gy = fn * ny, gz = fn * nz;
        if constexpr (Tangential::active) {
          const double* wx = p.wx.data();
          const double* wy = p.wy.data();
          const double* wz = p.wz.data();
          // Relative velocity at the contact point: v_i - v_j - (r_i w_i + r_j w_j) x n.
          const double sx = ri * wx[i] + rad[j] * wx[j], sy = ri * wy[i] + rad[j] * wy[j],
                       sz = ri * wz[i] + rad[j] * wz[j];
          const double cx = sy * nz - sz * ny, cy = sz * nx - sx * nz, cz = sx * ny - sy * nx;
          const double vt[3] = {dvx - vn * nx - cx, dvy - vn * ny - cy, dvz - vn * nz - cz};
          const double nvec[3] = {nx, ny, nz};
          double ft[3];
          tangential_.force(&list.history[3 * k], nvec, vt, std::abs(fn), eta, dt, ft);
          gx += ft[0];
          gy += ft[1];
          gz += ft[2];
          // Torques: -r n x F_t on both grains.
          const double tcx = ny * ft[2] - nz * ft[1], tcy = nz * ft[0] - nx * ft[2], tcz = nx * ft[1] - ny * ft[0];
          p.tx[i] -= ri * tcx;
          p.ty[i] -= ri * tcy;
          p.tz[i] -= ri * tcz;
          p.tx[j] -= rad[j] * tcx;
          p.ty[j] -= rad[j] * tcy;
          p.tz[j] -= rad[j] * tcz;
        }
        fxi += gx;
        fyi += gy;
        fzi += gz;
        fx[j] -= gx;
        fy[j] -= gy;
        fz[j] -= gz;
        ++stats.contacts;
        if (p.body[i] < 0 && p.body[j] < 0) ++stats.free_free_contacts;
        if (delta > stats.max_overlap) {
          stats.max_overlap = delta;
          stats.max_overlap_particle = i;
        }
      }
      fx[i] += fxi;
      fy[i] += fyi;
      fz[i] += fzi;
    }
  }

private:
  Normal normal_;
  Damping damping_;
  Tangential tangential_;
  bool limit_damping_;
  double e_n_;
};

template <class Normal, class Damping>
std::unique_ptr<ContactModel> with_tangential(const ContactModelSpec& s, Normal normal, Damping damping,
                                              double k_ref) {
  if (s.tangential == contact::NoTangential::name)
    return std::make_unique<ComposedModel<Normal, Damping, contact::NoTangential>>(normal, damping,
                                                                                   contact::NoTangential{},
                                                                                   s.limit_damping, s.e_n);
  contact::CundallStrack t;
  t.k_t = s.kt_over_kn * k_ref;
  t.eta_ratio = s.eta_t_over_eta_n;
  t.mu_g = s.mu_g;
  return std::make_unique<ComposedModel<Normal, Damping, contact::CundallStrack>>(normal, damping, t,
                                                                                  s.limit_damping, s.e_n);
}

}  // namespace

void ContactModelSpec::validate() const {
  require_name("contact.normal", normal, normal_model_names());
  require_name("contact.damping", damping, damping_model_names());
  require_name("contact.tangential", tangential, tangential_model_names());
  rheology::require_positive("contact.E", E);
  rheology::require_restitution("contact.e_n", e_n);
  rheology::require_positive("contact.d_mean", d_mean);
  rheology::require_positive("contact.m_mean", m_mean);
  rheology::require_in_interval("contact.poisson", poisson, 0.0, true, 0.5, false);
  rheology::require_non_negative("contact.mu_g", mu_g);
  if (tangential == "cundall_strack" && mu_g == 0.0)
    throw std::invalid_argument(
        "contact.tangential: \"cundall_strack\" with mu_g = 0 is frictionless; use \"none\" (no tangential work)");
  if (tangential == "none" && mu_g > 0.0)
    throw std::invalid_argument("contact.mu_g: got " + std::to_string(mu_g) +
                                " with tangential \"none\"; use tangential \"cundall_strack\" for friction");
  rheology::require_positive("contact.kt_over_kn", kt_over_kn);
  rheology::require_non_negative("contact.eta_t_over_eta_n", eta_t_over_eta_n);
  if (normal == "hertz" && damping == "mean_pair")
    throw std::invalid_argument(
        "contact.damping: \"mean_pair\" needs a fixed stiffness (normal \"linear\"); use \"per_pair\" with \"hertz\"");
}

std::unique_ptr<ContactModel> make_contact_model(const ContactModelSpec& s) {
  s.validate();
  const double zeta = damping_ratio(s.e_n);
  if (s.normal == contact::LinearNormal::name) {
    const contact::LinearNormal normal{s.E * s.d_mean};
    if (s.damping == contact::MeanPairDamping::name) {
      // The mean pair: two grains of diameter d_mean, m_eff = m_mean / 2.
      const contact::MeanPairDamping damping{gamma_n_from_restitution(s.e_n, normal.k_n, 0.5 * s.m_mean)};
      return with_tangential(s, normal, damping, normal.k_n);
    }
    const contact::PerPairDamping damping{2.0 * contact::LinearNormal::damping_shape * zeta};
    return with_tangential(s, normal, damping, normal.k_n);
  }
  const contact::HertzNormal normal{s.E / (2.0 * (1.0 - s.poisson * s.poisson))};
  const contact::PerPairDamping damping{2.0 * contact::HertzNormal::damping_shape * zeta};
  // Tangential stiffness for Hertz: kt_over_kn times the normal stiffness scale Y* d_mean.
  return with_tangential(s, normal, damping, normal.Y_star * s.d_mean);
}

}  // namespace vibrheo::dem

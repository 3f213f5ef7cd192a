#include "vibrheo/dem/contact_model.hpp"

#include <cmath>
#include <stdexcept>

#include "contact_passes.hpp"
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

std::string simd_instruction_set() { return simd::active_target(); }
std::vector<std::string> simd_instruction_sets() { return simd::available_targets(); }
void use_simd_instruction_set(const std::string& name) { simd::use_target(name); }

void ContactWorkspace::reserve(std::size_t n) {
  // Some slack, so that a growing list does not reallocate at every build.
  const std::size_t size = n + n / 4 + 64;
  ij.resize(size);
  for (auto* v : {&dx, &dy, &dz, &r2, &rs, &gx, &gy, &gz, &delta}) v->resize(size);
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

  void compute(const ForcePass& pass, ContactStats& stats) const override {
    if constexpr (Tangential::active)
      compute_with_history(pass, stats);
    else
      compute_compacted(pass, stats);
  }

private:
  // Frictionless contacts in passes over arrays. Pass 1 walks the list entries and keeps those in
  // contact, compacted without a data-dependent branch (about half the entries touch: a branch on it
  // mispredicts often); pass 2 computes the force of each contact; pass 3 adds them to the particles.
  // Passes 1 and 2 are vectorised (contact_passes_simd.cpp) for the linear, mean-pair model; the other
  // normal and damping parts share pass 1 and run pass 2 here, one contact at a time.
  void compute_compacted(const ForcePass& pass, ContactStats& stats) const {
    const NeighborList& list = *pass.list;
    ContactWorkspace& ws = *pass.workspace;
    const std::size_t k0 = list.offsets[pass.row_begin], k1 = list.offsets[pass.row_end];
    // The entries in blocks whose contact buffers stay in the L1/L2 cache between the passes (a pass
    // over all entries of a large cell would stream megabytes through memory three times).
    constexpr std::size_t block = 2048;
    if (ws.ij.size() < block + 16) ws.reserve(block + 16);
    for (std::size_t kb = k0; kb < k1; kb += block) compute_block(pass, kb, std::min(k1, kb + block), stats);
  }

  void compute_block(const ForcePass& pass, std::size_t k0, std::size_t k1, ContactStats& stats) const {
    const ParticleSystem& p = *pass.particles;
    const NeighborList& list = *pass.list;
    ContactWorkspace& ws = *pass.workspace;
    const simd::ContactBuffers buffers{ws.ij.data(), ws.dx.data(), ws.dy.data(),
                                       ws.dz.data(), ws.r2.data(), ws.rs.data()};
    const std::size_t m = simd::compact_contacts(list.owner.data(), list.neighbors.data(), k0, k1, pass.pos4,
                                                 pass.Lx, pass.Ly, buffers);
    double* gx = ws.gx.data();
    double* gy = ws.gy.data();
    double* gz = ws.gz.data();
    double* dl = ws.delta.data();
    if constexpr (std::is_same_v<Normal, contact::LinearNormal> && std::is_same_v<Damping, contact::MeanPairDamping>) {
      std::size_t free_free = 0;
      const double max_overlap =
          simd::linear_mean_pair_accumulate(buffers, m, pass.vel4, normal_.k_n, damping_.gamma_n, limit_damping_,
                                            pass.fx, pass.fy, pass.fz, dl, static_cast<std::uint32_t>(p.n_free),
                                            free_free);
      stats.contacts += m;
      stats.free_free_contacts += free_free;
      if (m > 0 && max_overlap > stats.max_overlap) {
        // The particle of the largest overlap: a search that only ends early.
        std::size_t c = 0;
        while (c + 1 < m && dl[c] != max_overlap) ++c;
        stats.max_overlap = max_overlap;
        stats.max_overlap_particle = static_cast<std::uint32_t>(ws.ij[c]);
      }
      return;
    } else {
      const double* vel4 = pass.vel4;
      const double* pos4 = pass.pos4;
      for (std::size_t c = 0; c < m; ++c) {
        const auto i = static_cast<std::uint32_t>(ws.ij[c]), j = static_cast<std::uint32_t>(ws.ij[c] >> 32);
        const double* vi = vel4 + 4 * std::size_t{i};
        const double* vj = vel4 + 4 * std::size_t{j};
        const double r = std::sqrt(ws.r2[c]);
        const double inv_r = 1.0 / r;
        const double delta = ws.rs[c] - r;
        const double nx = ws.dx[c] * inv_r, ny = ws.dy[c] * inv_r, nz = ws.dz[c] * inv_r;
        const double m_eff = 1.0 / (vi[3] + vj[3]);
        const double vn = (vi[0] - vj[0]) * nx + (vi[1] - vj[1]) * ny + (vi[2] - vj[2]) * nz;
        double R_star = 0.0;
        if constexpr (Normal::needs_R_star) R_star = pos4[4 * i + 3] * pos4[4 * j + 3] / ws.rs[c];
        const auto elastic = normal_(delta, R_star);
        double fn = elastic.force - damping_.eta(m_eff, elastic.stiffness) * vn;
        if (limit_damping_) fn = std::max(fn, 0.0);
        gx[c] = fn * nx;
        gy[c] = fn * ny;
        gz[c] = fn * nz;
        dl[c] = delta;
      }
    }
    // Pass 3: accumulate (i's row is contiguous: its sum stays in registers until i changes).
    double* fx = pass.fx;
    double* fy = pass.fy;
    double* fz = pass.fz;
    const auto n_free = static_cast<std::uint32_t>(p.n_free);
    std::size_t free_free = 0;
    double max_overlap = 0.0;
    std::size_t max_at = 0;
    for (std::size_t c = 0; c < m; ++c) {
      const auto i = static_cast<std::uint32_t>(ws.ij[c]), j = static_cast<std::uint32_t>(ws.ij[c] >> 32);
      fx[i] += gx[c];
      fy[i] += gy[c];
      fz[i] += gz[c];
      fx[j] -= gx[c];
      fy[j] -= gy[c];
      fz[j] -= gz[c];
      free_free += static_cast<std::size_t>(j < n_free);
      if (dl[c] > max_overlap) {
        max_overlap = dl[c];
        max_at = i;
      }
    }
    stats.contacts += m;
    stats.free_free_contacts += free_free;
    if (max_overlap > stats.max_overlap) {
      stats.max_overlap = max_overlap;
      stats.max_overlap_particle = max_at;
    }
  }

  // Contacts with tangential history: one pass over the entries (the spring of an entry that lost
  // contact is reset, so every entry is visited anyway).
  void compute_with_history(const ForcePass& pass, ContactStats& stats) const {
    const ParticleSystem& p = *pass.particles;
    NeighborList& list = *pass.list;
    const double* pos4 = pass.pos4;
    const double* vel4 = pass.vel4;
    const double* wx = p.wx.data();
    const double* wy = p.wy.data();
    const double* wz = p.wz.data();
    const double* rad = p.radius.data();
    const double* shx = list.image_dx();
    const double* shy = list.image_dy();
    double* fx = pass.fx;
    double* fy = pass.fy;
    double* fz = pass.fz;
    const double dt = pass.dt;
    for (std::size_t i = pass.row_begin; i < pass.row_end; ++i) {
      const double xi = pos4[4 * i], yi = pos4[4 * i + 1], zi = pos4[4 * i + 2], ri = rad[i];
      const double* vi = vel4 + 4 * i;
      double fxi = 0.0, fyi = 0.0, fzi = 0.0;
      for (std::uint32_t k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const std::uint32_t e = list.neighbors[k];
        const std::uint32_t j = NeighborList::index_of(e), s = NeighborList::image_of(e);
        const double* pj = pos4 + 4 * std::size_t{j};
        const double* vj = vel4 + 4 * std::size_t{j};
        const double dx = xi - pj[0] + shx[s], dy = yi - pj[1] + shy[s], dz = zi - pj[2];
        const double r2 = dx * dx + dy * dy + dz * dz;
        const double rs = ri + rad[j];
        double* xi_hist = &list.history[3 * k];
        if (r2 >= rs * rs) {  // contact lost: forget the spring
          xi_hist[0] = xi_hist[1] = xi_hist[2] = 0.0;
          continue;
        }
        const double r = std::sqrt(r2);
        const double delta = rs - r;
        const double inv_r = 1.0 / r;
        const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
        const double m_eff = 1.0 / (vi[3] + vj[3]);
        const double R_star = ri * rad[j] / rs;
        const double dvx = vi[0] - vj[0], dvy = vi[1] - vj[1], dvz = vi[2] - vj[2];
        const double vn = dvx * nx + dvy * ny + dvz * nz;
        const auto elastic = normal_(delta, R_star);
        const double eta = damping_.eta(m_eff, elastic.stiffness);
        double fn = elastic.force - eta * vn;
        if (limit_damping_ && fn < 0.0) fn = 0.0;
        // Relative velocity at the contact point: v_i - v_j - (r_i w_i + r_j w_j) x n.
        const double sx = ri * wx[i] + rad[j] * wx[j], sy = ri * wy[i] + rad[j] * wy[j],
                     sz = ri * wz[i] + rad[j] * wz[j];
        const double cx = sy * nz - sz * ny, cy = sz * nx - sx * nz, cz = sx * ny - sy * nx;
        const double vt[3] = {dvx - vn * nx - cx, dvy - vn * ny - cy, dvz - vn * nz - cz};
        const double nvec[3] = {nx, ny, nz};
        double ft[3];
        tangential_.force(xi_hist, nvec, vt, std::abs(fn), eta, dt, ft);
        const double gx = fn * nx + ft[0], gy = fn * ny + ft[1], gz = fn * nz + ft[2];
        // Torques: -r n x F_t on both grains.
        const double tcx = ny * ft[2] - nz * ft[1], tcy = nz * ft[0] - nx * ft[2], tcz = nx * ft[1] - ny * ft[0];
        pass.tx[i] -= ri * tcx;
        pass.ty[i] -= ri * tcy;
        pass.tz[i] -= ri * tcz;
        pass.tx[j] -= rad[j] * tcx;
        pass.ty[j] -= rad[j] * tcy;
        pass.tz[j] -= rad[j] * tcz;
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

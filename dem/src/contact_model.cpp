#include "vibrheo/dem/contact_model.hpp"

#include <cmath>
#include <stdexcept>

#include "contact_passes.hpp"
#include "contact/registry.hpp"
#include "vibrheo/dem/contact_parameters.hpp"
#include "vibrheo/rheology/input_error.hpp"

namespace vibrheo::dem {

std::vector<std::string> normal_model_names() { return contact::NormalModels::names(); }
std::vector<std::string> damping_model_names() { return contact::DampingModels::names(); }
std::vector<std::string> tangential_model_names() { return contact::TangentialModels::names(); }

std::string simd_instruction_set() { return simd::active_target(); }
std::vector<std::string> simd_instruction_sets() { return simd::available_targets(); }
void use_simd_instruction_set(const std::string& name) { simd::use_target(name); }

void ContactWorkspace::reserve(std::size_t n) {
  // Some slack, so that a growing list does not reallocate at every build.
  const std::size_t size = n + n / 4 + 64;
  ij.resize(size);
  entry.resize(size);
  for (auto* v : {&dx, &dy, &dz, &r2, &rs, &gx, &gy, &gz, &delta}) v->resize(size);
  friction.resize(8 * size);
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + ("\"" + n + "\"");
  return s;
}

// Calls f.operator()<Model>() for the model of `list` called `name` (none when no model has that name).
template <class... Models, class F>
void with_model(contact::ModelList<Models...>, const std::string& name, F&& f) {
  (void)((name == Models::name ? (f.template operator()<Models>(), true) : false) || ...);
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
  int history_width() const override { return Tangential::history_width; }
  double mean_pair_gamma_n() const override { return damping_.mean_pair_gamma_n(); }
  double stiffness_parameter() const override { return normal_.stiffness_parameter(); }
  TimeScales time_scales(double m_eff, double R_star, double v_ref) const override {
    const double gamma = damping_.gamma(e_n_, normal_.stiffness_parameter(), m_eff);
    return normal_.time_scales(gamma, m_eff, R_star, v_ref, damping_ratio(e_n_));
  }

  // The list entries in blocks whose contact buffers stay in the L1/L2 cache between the passes (a pass over
  // all entries of a large cell would stream megabytes through memory three times).
  void compute(const ForcePass& pass, ContactStats& stats) const override {
    const NeighborList& list = *pass.list;
    ContactWorkspace& ws = *pass.workspace;
    const std::size_t k0 = list.offsets[pass.row_begin], k1 = list.offsets[pass.row_end];
    constexpr std::size_t block = 2048;
    if (ws.ij.size() < block + 16) ws.reserve(block + 16);
    for (std::size_t kb = k0; kb < k1; kb += block) {
      if constexpr (Tangential::active)
        history_block(pass, kb, std::min(k1, kb + block), stats);
      else
        compute_block(pass, kb, std::min(k1, kb + block), stats);
    }
  }

private:
  // Frictionless contacts in passes over arrays. Pass 1 walks the list entries and keeps those in
  // contact, compacted without a data-dependent branch (about half the entries touch: a branch on it
  // mispredicts often); pass 2 computes the force of each contact; pass 3 adds them to the particles.
  // Passes 1 and 2 are vectorised (contact_passes_simd.cpp) for the linear, mean-pair model; the other
  // normal and damping parts share pass 1 and run pass 2 here, one contact at a time.
  // Pass 1 of both paths: the entries [k0, k1) in contact, into the workspace's buffers, with each contact's list
  // index when `with_entries` (the frictional path reaches the contact's spring through it); returns how many.
  static std::size_t compact(const ForcePass& pass, std::size_t k0, std::size_t k1, bool with_entries,
                             simd::ContactBuffers& buffers) {
    ContactWorkspace& ws = *pass.workspace;
    buffers = {ws.ij.data(), ws.dx.data(), ws.dy.data(), ws.dz.data(),
               ws.r2.data(), ws.rs.data(), with_entries ? ws.entry.data() : nullptr};
    return simd::compact_contacts(pass.list->owner.data(), pass.list->neighbors.data(), k0, k1, pass.pos4, pass.Lx,
                                  pass.Ly, buffers);
  }

  void compute_block(const ForcePass& pass, std::size_t k0, std::size_t k1, ContactStats& stats) const {
    const ParticleSystem& p = *pass.particles;
    ContactWorkspace& ws = *pass.workspace;
    simd::ContactBuffers buffers{};
    const std::size_t m = compact(pass, k0, k1, false, buffers);
    double* gx = ws.gx.data();
    double* gy = ws.gy.data();
    double* gz = ws.gz.data();
    double* dl = ws.delta.data();
    if constexpr (std::is_same_v<Normal, contact::LinearNormal> && std::is_same_v<Damping, contact::MeanPairDamping>) {
      std::size_t free_free = 0;
      const double max_overlap =
          simd::linear_mean_pair_accumulate(buffers, m, pass.vel4, normal_.k_n, damping_.gamma_n, limit_damping_,
                                            pass.fx, pass.fy, pass.fz, dl, static_cast<std::uint32_t>(p.n_free),
                                            free_free, gx, gy, gz);
      record_contacts(ws, m, free_free, max_overlap, stats);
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
    const std::size_t free_free =
        simd::scatter_contact_forces(ws.ij.data(), m, gx, gy, gz, fx, fy, fz, static_cast<std::uint32_t>(p.n_free));
    double max_overlap = 0.0;
    for (std::size_t c = 0; c < m; ++c) max_overlap = std::max(max_overlap, dl[c]);
    record_contacts(ws, m, free_free, max_overlap, stats);
  }

  // Adds a vectorised block's contacts to the statistics; the particle of the largest overlap is found by a
  // search of the block's overlaps that only ends early.
  static void record_contacts(const ContactWorkspace& ws, std::size_t m, std::size_t free_free, double max_overlap,
                              ContactStats& stats) {
    stats.contacts += m;
    stats.free_free_contacts += free_free;
    if (m > 0 && max_overlap > stats.max_overlap) {
      std::size_t c = 0;
      while (c + 1 < m && ws.delta[c] != max_overlap) ++c;
      stats.max_overlap = max_overlap;
      stats.max_overlap_particle = static_cast<std::uint32_t>(ws.ij[c]);
    }
  }

  // Contacts with tangential history: the same compaction (pass 1) keeps each contact's list index, through
  // which its spring is read and written; the springs of entries that stopped touching are reset lazily
  // (NeighborList::claim_history).
  void history_block(const ForcePass& pass, std::size_t k0, std::size_t k1, ContactStats& stats) const {
    const ParticleSystem& p = *pass.particles;
    NeighborList& list = *pass.list;
    ContactWorkspace& ws = *pass.workspace;
    simd::ContactBuffers buffers{};
    const std::size_t m = compact(pass, k0, k1, true, buffers);
    if constexpr (std::is_same_v<Normal, contact::LinearNormal> &&
                  std::is_same_v<Damping, contact::MeanPairDamping> &&
                  std::is_same_v<Tangential, contact::CundallStrack>) {
      // Passes 2 and 3 vectorised (contact_passes_simd.cpp), the same model as tangential_.force.
      const simd::FrictionKernel kernel{normal_.k_n, damping_.gamma_n, tangential_.k_t, tangential_.eta_ratio,
                                        tangential_.mu_g, pass.dt, limit_damping_, pass.vel4, pass.spin4,
                                        pass.fx, pass.fy, pass.fz,
                                        pass.tx, pass.ty, pass.tz, static_cast<std::uint32_t>(p.n_free),
                                        ws.gx.data(), ws.gy.data(), ws.gz.data(), ws.friction.data(),
                                        ws.friction.size() / 8};
      std::size_t free_free = 0;
      double* dl = ws.delta.data();
      const double max_overlap =
          simd::linear_mean_pair_friction_accumulate(buffers, m, kernel, list, dl, free_free);
      record_contacts(ws, m, free_free, max_overlap, stats);
      return;
    }
    // Otherwise passes 2 and 3 together, one contact at a time.
    const double* vel4 = pass.vel4;
    const double* wx = p.wx.data();
    const double* wy = p.wy.data();
    const double* wz = p.wz.data();
    const double* rad = p.radius.data();
    double* fx = pass.fx;
    double* fy = pass.fy;
    double* fz = pass.fz;
    const auto n_free = static_cast<std::uint32_t>(p.n_free);
    const double dt = pass.dt;
    for (std::size_t c = 0; c < m; ++c) {
      const auto i = static_cast<std::uint32_t>(ws.ij[c]), j = static_cast<std::uint32_t>(ws.ij[c] >> 32);
      const std::size_t k = ws.entry[c];
      double* xi_hist = &list.history[3 * k];
      if (!list.claim_history(k)) xi_hist[0] = xi_hist[1] = xi_hist[2] = 0.0;  // a new contact: no spring yet
      const double* vi = vel4 + 4 * std::size_t{i};
      const double* vj = vel4 + 4 * std::size_t{j};
      const double ri = rad[i], rj = rad[j];
      const double r = std::sqrt(ws.r2[c]);
      const double inv_r = 1.0 / r;
      const double delta = ws.rs[c] - r;
      const double nx = ws.dx[c] * inv_r, ny = ws.dy[c] * inv_r, nz = ws.dz[c] * inv_r;
      const double m_eff = 1.0 / (vi[3] + vj[3]);
      const double R_star = ri * rj / ws.rs[c];
      const double dvx = vi[0] - vj[0], dvy = vi[1] - vj[1], dvz = vi[2] - vj[2];
      const double vn = dvx * nx + dvy * ny + dvz * nz;
      const auto elastic = normal_(delta, R_star);
      const double eta = damping_.eta(m_eff, elastic.stiffness);
      double fn = elastic.force - eta * vn;
      if (limit_damping_ && fn < 0.0) fn = 0.0;
      // Relative velocity at the contact point: v_i - v_j - (r_i w_i + r_j w_j) x n.
      const double sx = ri * wx[i] + rj * wx[j], sy = ri * wy[i] + rj * wy[j], sz = ri * wz[i] + rj * wz[j];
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
      pass.tx[j] -= rj * tcx;
      pass.ty[j] -= rj * tcy;
      pass.tz[j] -= rj * tcz;
      fx[i] += gx;
      fy[i] += gy;
      fz[i] += gz;
      fx[j] -= gx;
      fy[j] -= gy;
      fz[j] -= gz;
      stats.free_free_contacts += static_cast<std::size_t>(j < n_free);
      if (delta > stats.max_overlap) {
        stats.max_overlap = delta;
        stats.max_overlap_particle = i;
      }
    }
    stats.contacts += m;
  }

  Normal normal_;
  Damping damping_;
  Tangential tangential_;
  bool limit_damping_;
  double e_n_;
};

}  // namespace

void ContactModelSpec::validate() const {
  require_contact_part("contact.normal", normal, normal_model_names());
  require_contact_part("contact.damping", damping, damping_model_names());
  require_contact_part("contact.tangential", tangential, tangential_model_names());
  rheology::require_positive("contact.E", E);
  rheology::require_restitution("contact.e_n", e_n);
  rheology::require_positive("contact.d_mean", d_mean);
  rheology::require_positive("contact.m_mean", m_mean);
  rheology::require_non_negative("contact.mu_g", mu_g);
  // Each part's own checks, and the compositions a damping model refuses.
  with_model(contact::NormalModels{}, normal, [&]<class Normal>() {
    Normal::check(*this);
    with_model(contact::DampingModels{}, damping, [&]<class Damping>() {
      const std::string why = Damping::template refuses<Normal>();
      if (!why.empty())
        throw std::invalid_argument("contact.damping: \"" + damping + "\" " + why + " with \"" + normal + "\"");
    });
  });
  with_model(contact::TangentialModels{}, tangential, [&]<class Tangential>() { Tangential::check(*this); });
}

std::unique_ptr<ContactModel> make_contact_model(const ContactModelSpec& s) {
  s.validate();
  std::unique_ptr<ContactModel> model;
  with_model(contact::NormalModels{}, s.normal, [&]<class Normal>() {
    const Normal normal = Normal::from(s);
    with_model(contact::DampingModels{}, s.damping, [&]<class Damping>() {
      if constexpr (Damping::template refuses<Normal>()[0] == '\0') {
        const Damping damping = Damping::from(s, normal);
        with_model(contact::TangentialModels{}, s.tangential, [&]<class Tangential>() {
          model = std::make_unique<ComposedModel<Normal, Damping, Tangential>>(
              normal, damping, Tangential::from(s, normal), s.limit_damping, s.e_n);
        });
      }
    });
  });
  return model;
}

std::string default_damping(const std::string& normal) {
  std::string damping;
  with_model(contact::NormalModels{}, normal, [&]<class Normal>() { damping = Normal::default_damping; });
  return damping;
}

std::string damping_or_default(const std::string& normal, const std::string& damping) {
  return damping.empty() ? default_damping(normal) : damping;
}

void require_contact_part(const std::string& field, const std::string& value, const std::vector<std::string>& allowed) {
  for (const auto& a : allowed)
    if (a == value) return;
  throw std::invalid_argument(field + ": got \"" + value + "\"; allowed: " + join(allowed));
}

}  // namespace vibrheo::dem

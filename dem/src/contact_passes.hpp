#pragma once
// The vectorised passes of the force kernels (Highway, dispatched at run time to the best of
// AVX-512, AVX2, SSE4 or portable code for the CPU that runs it). Particle data come as packed records of
// four doubles: positions (x, y, z, radius) and velocities (vx, vy, vz, contact inverse mass).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vibrheo/dem/neighbor_list.hpp"

namespace vibrheo::dem::simd {

/// Output of the compaction: the pairs in contact, (i | j << 32) and their geometry.
struct ContactBuffers {
  std::uint64_t* ij;
  double* dx;
  double* dy;
  double* dz;
  double* r2;
  double* rs;  ///< r_i + r_j
  std::uint32_t* entry = nullptr;  ///< the list index k of each contact (written only when not null)
};

/// Pass 3 of the frictionless kernels: the contacts' forces g = (gx, gy, gz) on i, in the contacts' order, added to
/// f_i and subtracted from f_j; returns how many contacts have j < n_free (a free particle).
inline std::size_t scatter_contact_forces(const std::uint64_t* __restrict ij, std::size_t m,
                                          const double* __restrict gx, const double* __restrict gy,
                                          const double* __restrict gz, double* __restrict fx, double* __restrict fy,
                                          double* __restrict fz, std::uint32_t n_free) {
  std::size_t free_free = 0;
  for (std::size_t q = 0; q < m; ++q) {
    const auto i = static_cast<std::uint32_t>(ij[q]), j = static_cast<std::uint32_t>(ij[q] >> 32);
    fx[i] += gx[q];
    fy[i] += gy[q];
    fz[i] += gz[q];
    fx[j] -= gx[q];
    fy[j] -= gy[q];
    fz[j] -= gz[q];
    free_free += static_cast<std::size_t>(j < n_free);
  }
  return free_free;
}

/// Pass 1: the list entries [k0, k1) (packed j and image code, with their owner i) whose spheres overlap,
/// appended to `out` from index 0; returns how many. `out` must hold (k1 - k0) + 8 entries.
std::size_t compact_contacts(const std::uint32_t* owner, const std::uint32_t* entries, std::size_t k0,
                             std::size_t k1, const double* pos4, double Lx, double Ly, const ContactBuffers& out);

/// Passes 2 and 3 for the linear spring with mean-pair damping: for contacts [0, m) the force on i,
/// g = (k_n delta - gamma_n m_eff v_n) n (clipped at 0 if `limit`), written to (gx, gy, gz) by the vector loop, then
/// added to f_i and subtracted from f_j in a scalar pass; the overlaps go to `delta` (m + 8 entries, as gx, gy, gz).
/// Returns the largest overlap and counts the contacts whose j is a free particle (j < n_free) in `free_free`.
double linear_mean_pair_accumulate(const ContactBuffers& c, std::size_t m, const double* vel4, double k_n,
                                   double gamma_n, bool limit, double* fx, double* fy, double* fz, double* delta,
                                   std::uint32_t n_free, std::size_t& free_free, double* gx, double* gy, double* gz);

/// Passes 2 and 3 for the linear spring with mean-pair damping and Cundall-Strack friction (the model of
/// contact/tangential_cundall_strack.hpp, 8 contacts at a time on AVX-512, 4 or fewer elsewhere): for contacts
/// [0, m) with their list entries in c.entry, the spring of each is claimed from `list` (zero for a new contact),
/// rotated into the tangent plane,
/// advanced by v_t dt and capped at mu_g |F_n|; F_n n + F_t is added to f_i and subtracted from f_j, and
/// -r n x F_t added to the torques of both. The overlaps go to `delta` (m + 8 entries). Returns the largest
/// overlap and counts the contacts whose j is a free particle (j < n_free) in `free_free`.
struct FrictionKernel {
  double k_n, gamma_n, k_t, eta_ratio, mu_g, dt;
  bool limit;
  const double *vel4, *spin4;  ///< packed (vx, vy, vz, contact 1/m) and (wx, wy, wz, radius)
  double *fx, *fy, *fz, *tx, *ty, *tz;
  std::uint32_t n_free;
  double *gx, *gy, *gz;  ///< scratch of m + 8 doubles each: the contacts' forces on i
  double* scratch;       ///< 8 arrays of `stride` >= m + 8 doubles: n x F_t, r_i, r_j, the new springs
  std::size_t stride;
};
double linear_mean_pair_friction_accumulate(const ContactBuffers& c, std::size_t m, const FrictionKernel& k,
                                            NeighborList& list, double* delta, std::size_t& free_free);

/// The first half of a velocity-Verlet step for the free particles [0, n), in one pass: v += (dt/2) F/m,
/// x += dt v, the packed records (x, y, z, radius) and (v + (dt/2) F/m, contact 1/m) for the force kernel;
/// returns the bounding box of the displacements from (x0, y0, z0), the positions at the last list build.
struct DriftArrays {
  double *x, *y, *z, *vx, *vy, *vz;
  const double *fx, *fy, *fz, *inv_m, *radius, *contact_inv_m, *x0, *y0, *z0;
  double *pos4, *vel4;
};
DisplacementBox kick_drift_pack(const DriftArrays& a, std::size_t n, double dt);

/// The instruction set the dispatch chooses on this CPU ("AVX3", "AVX2", "SSE4", "EMU128", ...).
const char* active_target();
/// The compiled instruction sets this CPU can run, best first.
std::vector<std::string> available_targets();
/// Restricts the dispatch to one of them ("" restores the best).
void use_target(const std::string& name);

}  // namespace vibrheo::dem::simd

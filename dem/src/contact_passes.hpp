#pragma once
// The vectorised passes of the frictionless force kernel (Highway, dispatched at run time to the best of
// AVX-512, AVX2, SSE4 or portable code for the CPU that runs it). Particle data come as packed records of
// four doubles: positions (x, y, z, radius) and velocities (vx, vy, vz, contact inverse mass).
#include <cstddef>
#include <cstdint>

namespace vibrheo::dem::simd {

/// Output of the compaction: the pairs in contact, (i | j << 32) and their geometry.
struct ContactBuffers {
  std::uint64_t* ij;
  double* dx;
  double* dy;
  double* dz;
  double* r2;
  double* rs;  ///< r_i + r_j
};

/// Pass 1: the list entries [k0, k1) (packed j and image code, with their owner i) whose spheres overlap,
/// appended to `out` from index 0; returns how many. `out` must hold (k1 - k0) + 8 entries.
std::size_t compact_contacts(const std::uint32_t* owner, const std::uint32_t* entries, std::size_t k0,
                             std::size_t k1, const double* pos4, double Lx, double Ly, const ContactBuffers& out);

/// Pass 2 for the linear spring with mean-pair damping: for contacts [0, m) the force on i,
/// g = (k_n delta - gamma_n m_eff v_n) n (clipped at 0 if `limit`), and the overlap delta.
/// The buffers must hold m + 8 entries (the last block is computed in full).
void linear_mean_pair_forces(const ContactBuffers& c, std::size_t m, const double* vel4, double k_n, double gamma_n,
                             bool limit, double* gx, double* gy, double* gz, double* delta);

/// The instruction set the dispatch chose on this CPU ("AVX3", "AVX2", "SSE4", "EMU128", ...).
const char* active_target();
/// Restricts the dispatch to the portable baseline (tests of the non-AVX path on an AVX-512 machine).
void use_baseline_only(bool on);

}  // namespace vibrheo::dem::simd

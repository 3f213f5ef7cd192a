// Highway implementation of contact_passes.hpp: compiled once per target by foreach_target.h.
#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "contact_passes.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "contact_passes_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace vibrheo::dem::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// At most four lanes of doubles: one record of four doubles per lane, transposed in registers.
using D = hn::CappedTag<double, 4>;
using V = hn::Vec<D>;

// Loads the records rec[idx[l]] (four doubles each, `stride` doubles apart) of the N lanes and transposes
// them into (a, b, c, w) vectors: one lane per record. Record loads and in-register shuffles are much cheaper
// than gathers on current x86 CPUs. (A stride of 3 reads records of three doubles and one of the next.)
template <std::size_t stride = 4, class DD, class VV = hn::Vec<DD>>
HWY_INLINE void load_records(DD d, const double* HWY_RESTRICT rec, const std::uint32_t* idx, VV& a, VV& b, VV& c,
                             VV& w) {
  constexpr std::size_t N = hn::MaxLanes(DD());
  // (Unqualified calls: found by argument-dependent lookup only in the branches a target instantiates.)
  if constexpr (N == 4) {
    const VV r0 = hn::LoadU(d, rec + stride * std::size_t{idx[0]});
    const VV r1 = hn::LoadU(d, rec + stride * std::size_t{idx[1]});
    const VV r2 = hn::LoadU(d, rec + stride * std::size_t{idx[2]});
    const VV r3 = hn::LoadU(d, rec + stride * std::size_t{idx[3]});
    const VV t0 = InterleaveLower(d, r0, r1);  // a0 a1 | c0 c1
    const VV t1 = InterleaveUpper(d, r0, r1);  // b0 b1 | w0 w1
    const VV t2 = InterleaveLower(d, r2, r3);
    const VV t3 = InterleaveUpper(d, r2, r3);
    a = ConcatLowerLower(d, t2, t0);
    c = ConcatUpperUpper(d, t2, t0);
    b = ConcatLowerLower(d, t3, t1);
    w = ConcatUpperUpper(d, t3, t1);
  } else if constexpr (N == 8) {
#if HWY_TARGET <= HWY_AVX3
    // Records (0, 2), (1, 3), (4, 6), (5, 7) in the halves of four vectors; interleaving within 128-bit blocks
    // and picking blocks across two vectors completes the 8x4 transpose.
    const hn::Half<DD> dh;
    auto record = [&](std::size_t l) { return hn::LoadU(dh, rec + stride * std::size_t{idx[l]}); };
    const VV v0 = hn::Combine(d, record(2), record(0)), v1 = hn::Combine(d, record(3), record(1));
    const VV v2 = hn::Combine(d, record(6), record(4)), v3 = hn::Combine(d, record(7), record(5));
    const VV t0 = InterleaveLower(d, v0, v1);  // a0 a1 | c0 c1 | a2 a3 | c2 c3
    const VV t1 = InterleaveUpper(d, v0, v1);  // b0 b1 | w0 w1 | b2 b3 | w2 w3
    const VV t2 = InterleaveLower(d, v2, v3);  // a4 a5 | c4 c5 | a6 a7 | c6 c7
    const VV t3 = InterleaveUpper(d, v2, v3);
    a = VV{_mm512_shuffle_f64x2(t0.raw, t2.raw, _MM_SHUFFLE(2, 0, 2, 0))};
    c = VV{_mm512_shuffle_f64x2(t0.raw, t2.raw, _MM_SHUFFLE(3, 1, 3, 1))};
    b = VV{_mm512_shuffle_f64x2(t1.raw, t3.raw, _MM_SHUFFLE(2, 0, 2, 0))};
    w = VV{_mm512_shuffle_f64x2(t1.raw, t3.raw, _MM_SHUFFLE(3, 1, 3, 1))};
#endif
  } else if constexpr (N == 2) {
    const VV lo0 = hn::LoadU(d, rec + stride * std::size_t{idx[0]}), hi0 = hn::LoadU(d, rec + stride * std::size_t{idx[0]} + 2);
    const VV lo1 = hn::LoadU(d, rec + stride * std::size_t{idx[1]}), hi1 = hn::LoadU(d, rec + stride * std::size_t{idx[1]} + 2);
    a = InterleaveLower(d, lo0, lo1);
    b = InterleaveUpper(d, lo0, lo1);
    c = InterleaveLower(d, hi0, hi1);
    w = InterleaveUpper(d, hi0, hi1);
  } else {
    static_assert(N == 1, "one, two, four or eight lanes");
    const double* r = rec + stride * std::size_t{idx[0]};
    a = hn::Set(d, r[0]);
    b = hn::Set(d, r[1]);
    c = hn::Set(d, r[2]);
    w = hn::Set(d, r[3]);
  }
}

// The inverse of load_records: lane l of (a, b, c, w) becomes the record rec[first + l].
template <class DD, class VV = hn::Vec<DD>>
HWY_INLINE void store_records(DD d, VV a, VV b, VV c, VV w, double* HWY_RESTRICT rec) {
  constexpr std::size_t N = hn::MaxLanes(DD());
  if constexpr (N == 4) {
    const VV t0 = InterleaveLower(d, a, b);  // a0 b0 | a2 b2
    const VV t1 = InterleaveUpper(d, a, b);  // a1 b1 | a3 b3
    const VV t2 = InterleaveLower(d, c, w);
    const VV t3 = InterleaveUpper(d, c, w);
    hn::StoreU(ConcatLowerLower(d, t2, t0), d, rec);
    hn::StoreU(ConcatLowerLower(d, t3, t1), d, rec + 4);
    hn::StoreU(ConcatUpperUpper(d, t2, t0), d, rec + 8);
    hn::StoreU(ConcatUpperUpper(d, t3, t1), d, rec + 12);
  } else if constexpr (N == 2) {
    hn::StoreU(InterleaveLower(d, a, b), d, rec);
    hn::StoreU(InterleaveLower(d, c, w), d, rec + 2);
    hn::StoreU(InterleaveUpper(d, a, b), d, rec + 4);
    hn::StoreU(InterleaveUpper(d, c, w), d, rec + 6);
  } else {
    rec[0] = hn::GetLane(a);
    rec[1] = hn::GetLane(b);
    rec[2] = hn::GetLane(c);
    rec[3] = hn::GetLane(w);
  }
}

// Eight lanes where the vectors hold eight doubles (AVX-512), for both force kernels: twice the contacts per
// instruction shortens their chains of square roots and divisions per contact. (The compaction stays 4-wide: with
// eight lanes it ran at half the speed, measured.)
#if HWY_TARGET <= HWY_AVX3
using DF = hn::CappedTag<double, 8>;
#else
using DF = D;
#endif

DisplacementBox KickDriftPack(const DriftArrays& q, std::size_t n, double dt) {
  const D d;
  constexpr std::size_t N = hn::MaxLanes(D());
  const double half = 0.5 * dt;
  const V vdt = hn::Set(d, dt), vhalf = hn::Set(d, half);
  const V inf = hn::Set(d, std::numeric_limits<double>::infinity()), ninf = hn::Neg(inf);
  V lo_x = inf, lo_y = inf, lo_z = inf, hi_x = ninf, hi_y = ninf, hi_z = ninf;
  std::size_t i = 0;
  for (; i + N <= n; i += N) {
    const V a = hn::Mul(vhalf, hn::LoadU(d, q.inv_m + i));
    const V ax = hn::Mul(a, hn::LoadU(d, q.fx + i)), ay = hn::Mul(a, hn::LoadU(d, q.fy + i)),
            az = hn::Mul(a, hn::LoadU(d, q.fz + i));
    const V vx = hn::Add(hn::LoadU(d, q.vx + i), ax), vy = hn::Add(hn::LoadU(d, q.vy + i), ay),
            vz = hn::Add(hn::LoadU(d, q.vz + i), az);
    const V x = hn::MulAdd(vdt, vx, hn::LoadU(d, q.x + i)), y = hn::MulAdd(vdt, vy, hn::LoadU(d, q.y + i)),
            z = hn::MulAdd(vdt, vz, hn::LoadU(d, q.z + i));
    hn::StoreU(vx, d, q.vx + i);
    hn::StoreU(vy, d, q.vy + i);
    hn::StoreU(vz, d, q.vz + i);
    hn::StoreU(x, d, q.x + i);
    hn::StoreU(y, d, q.y + i);
    hn::StoreU(z, d, q.z + i);
    store_records(d, x, y, z, hn::LoadU(d, q.radius + i), q.pos4 + 4 * i);
    store_records(d, hn::Add(vx, ax), hn::Add(vy, ay), hn::Add(vz, az), hn::LoadU(d, q.contact_inv_m + i),
                  q.vel4 + 4 * i);
    const V dx = hn::Sub(x, hn::LoadU(d, q.x0 + i)), dy = hn::Sub(y, hn::LoadU(d, q.y0 + i)),
            dz = hn::Sub(z, hn::LoadU(d, q.z0 + i));
    lo_x = hn::Min(lo_x, dx);
    lo_y = hn::Min(lo_y, dy);
    lo_z = hn::Min(lo_z, dz);
    hi_x = hn::Max(hi_x, dx);
    hi_y = hn::Max(hi_y, dy);
    hi_z = hn::Max(hi_z, dz);
  }
  DisplacementBox box;
  if (i > 0) {
    box.lo[0] = hn::GetLane(hn::MinOfLanes(d, lo_x));
    box.lo[1] = hn::GetLane(hn::MinOfLanes(d, lo_y));
    box.lo[2] = hn::GetLane(hn::MinOfLanes(d, lo_z));
    box.hi[0] = hn::GetLane(hn::MaxOfLanes(d, hi_x));
    box.hi[1] = hn::GetLane(hn::MaxOfLanes(d, hi_y));
    box.hi[2] = hn::GetLane(hn::MaxOfLanes(d, hi_z));
  }
  for (; i < n; ++i) {
    const double a = half * q.inv_m[i];
    const double ax = a * q.fx[i], ay = a * q.fy[i], az = a * q.fz[i];
    q.vx[i] += ax;
    q.vy[i] += ay;
    q.vz[i] += az;
    q.x[i] += dt * q.vx[i];
    q.y[i] += dt * q.vy[i];
    q.z[i] += dt * q.vz[i];
    double* r = q.pos4 + 4 * i;
    r[0] = q.x[i];
    r[1] = q.y[i];
    r[2] = q.z[i];
    r[3] = q.radius[i];
    double* v = q.vel4 + 4 * i;
    v[0] = q.vx[i] + ax;
    v[1] = q.vy[i] + ay;
    v[2] = q.vz[i] + az;
    v[3] = q.contact_inv_m[i];
    box.add(q.x[i] - q.x0[i], q.y[i] - q.y0[i], q.z[i] - q.z0[i]);
  }
  return box;
}

std::size_t CompactContacts(const std::uint32_t* HWY_RESTRICT owner, const std::uint32_t* HWY_RESTRICT entries,
                            std::size_t k0, std::size_t k1, const double* HWY_RESTRICT pos4, double Lx, double Ly,
                            const ContactBuffers& out) {
  const D d;
  constexpr std::size_t N = hn::MaxLanes(D());
  const hn::Rebind<std::uint32_t, D> du32;
  const hn::Rebind<std::int32_t, D> di32;
  const hn::Rebind<std::uint64_t, D> du64;
  const auto index_mask = hn::Set(du32, (1u << 28) - 1u);
  const auto three = hn::Set(du32, 3u);
  const auto one = hn::Set(di32, 1);
  const V vLx = hn::Set(d, Lx), vLy = hn::Set(d, Ly);
  std::size_t m = 0;
  std::size_t k = k0;
  HWY_ALIGN std::uint32_t jj[N];
  for (; k + N <= k1; k += N) {
    const auto e = hn::LoadU(du32, entries + k);
    const auto i = hn::LoadU(du32, owner + k);
    const auto j = hn::And(e, index_mask);
    const auto code = hn::ShiftRight<28>(e);
    // Image shift: ((code & 3) - 1) Lx, ((code >> 2) - 1) Ly.
    const V sx = hn::Mul(hn::PromoteTo(d, hn::Sub(hn::BitCast(di32, hn::And(code, three)), one)), vLx);
    const V sy = hn::Mul(hn::PromoteTo(d, hn::Sub(hn::BitCast(di32, hn::ShiftRight<2>(code)), one)), vLy);
    hn::Store(j, du32, jj);
    V xi, yi, zi, ri, xj, yj, zj, rj;
    load_records(d, pos4, owner + k, xi, yi, zi, ri);
    load_records(d, pos4, jj, xj, yj, zj, rj);
    const V dx = hn::Add(hn::Sub(xi, xj), sx);
    const V dy = hn::Add(hn::Sub(yi, yj), sy);
    const V dz = hn::Sub(zi, zj);
    const V r2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
    const V rs = hn::Add(ri, rj);
    const auto touch = hn::Lt(r2, hn::Mul(rs, rs));
    // (i | j << 32) in 64-bit lanes, so that one mask compacts everything.
    const auto ij = hn::Or(hn::PromoteTo(du64, i), hn::ShiftLeft<32>(hn::PromoteTo(du64, j)));
    // Compress in registers and store whole vectors (the buffers have room for the spill-over):
    // no masked compress-to-memory, which is slow on some CPUs.
    hn::StoreU(hn::Compress(ij, hn::RebindMask(du64, touch)), du64, out.ij + m);
    hn::StoreU(hn::Compress(dx, touch), d, out.dx + m);
    hn::StoreU(hn::Compress(dy, touch), d, out.dy + m);
    hn::StoreU(hn::Compress(dz, touch), d, out.dz + m);
    hn::StoreU(hn::Compress(r2, touch), d, out.r2 + m);
    hn::StoreU(hn::Compress(rs, touch), d, out.rs + m);
    if (out.entry != nullptr)
      hn::StoreU(hn::TruncateTo(du32, hn::Compress(hn::Iota(du64, std::uint64_t{k}), hn::RebindMask(du64, touch))),
                 du32, out.entry + m);
    m += hn::CountTrue(d, touch);
  }
  for (; k < k1; ++k) {  // the last few entries
    const std::uint32_t e = entries[k], i = owner[k], j = e & ((1u << 28) - 1u), code = e >> 28;
    const double* pi = pos4 + 4 * std::size_t{i};
    const double* pj = pos4 + 4 * std::size_t{j};
    const double dx = pi[0] - pj[0] + (static_cast<double>(code & 3u) - 1.0) * Lx;
    const double dy = pi[1] - pj[1] + (static_cast<double>(code >> 2) - 1.0) * Ly;
    const double dz = pi[2] - pj[2];
    const double r2 = dx * dx + dy * dy + dz * dz, rs = pi[3] + pj[3];
    out.ij[m] = std::uint64_t{i} | std::uint64_t{j} << 32;
    out.dx[m] = dx;
    out.dy[m] = dy;
    out.dz[m] = dz;
    out.r2[m] = r2;
    out.rs[m] = rs;
    if (out.entry != nullptr) out.entry[m] = static_cast<std::uint32_t>(k);
    m += static_cast<std::size_t>(r2 < rs * rs);
  }
  // Pad one block with a harmless pair (0, 0) so that pass 2 may read whole vectors.
  for (std::size_t p = m; p < m + 8; ++p) {
    out.ij[p] = 0;
    out.dx[p] = 1.0;
    out.dy[p] = out.dz[p] = 0.0;
    out.r2[p] = 1.0;
    out.rs[p] = 0.5;
    if (out.entry != nullptr) out.entry[p] = 0;
  }
  return m;
}

// The overlaps and unit normals of the contacts [q, q + lanes) from the compaction's geometry: r = |x_i - x_j|,
// delta = (r_i + r_j) - r, n = (x_i - x_j) / r (one square root and one division per contact).
template <class DD, class VV = hn::Vec<DD>>
HWY_INLINE void contact_geometry(DD d, const ContactBuffers& c, std::size_t q, VV& delta, VV& nx, VV& ny, VV& nz) {
  const VV r = hn::Sqrt(hn::LoadU(d, c.r2 + q));
  const VV inv_r = hn::Div(hn::Set(d, 1.0), r);
  delta = hn::Sub(hn::LoadU(d, c.rs + q), r);
  nx = hn::Mul(hn::LoadU(d, c.dx + q), inv_r);
  ny = hn::Mul(hn::LoadU(d, c.dy + q), inv_r);
  nz = hn::Mul(hn::LoadU(d, c.dz + q), inv_r);
}

double LinearMeanPairAccumulate(const ContactBuffers& c, std::size_t m, const double* HWY_RESTRICT vel4, double k_n,
                                double gamma_n, bool limit, double* HWY_RESTRICT fx, double* HWY_RESTRICT fy,
                                double* HWY_RESTRICT fz, double* HWY_RESTRICT delta_out, std::uint32_t n_free,
                                std::size_t& free_free, double* HWY_RESTRICT gx, double* HWY_RESTRICT gy,
                                double* HWY_RESTRICT gz) {
  // Eight lanes on AVX-512 (DF), four elsewhere.
  const DF d;
  using VF = hn::Vec<DF>;
  constexpr std::size_t N = hn::MaxLanes(DF());
  const VF k = hn::Set(d, k_n), g = hn::Set(d, gamma_n), one = hn::Set(d, 1.0), zero = hn::Zero(d);
  HWY_ALIGN std::uint32_t ii[N], jj[N];
  VF max_delta = hn::Set(d, -1.0);
  for (std::size_t q = 0; q < m; q += N) {
    for (std::size_t l = 0; l < N; ++l) {
      ii[l] = static_cast<std::uint32_t>(c.ij[q + l]);
      jj[l] = static_cast<std::uint32_t>(c.ij[q + l] >> 32);
    }
    VF vxi, vyi, vzi, mi, vxj, vyj, vzj, mj;
    load_records(d, vel4, ii, vxi, vyi, vzi, mi);
    load_records(d, vel4, jj, vxj, vyj, vzj, mj);
    VF delta, nx, ny, nz;
    contact_geometry(d, c, q, delta, nx, ny, nz);
    const VF vn = hn::MulAdd(hn::Sub(vzi, vzj), nz, hn::MulAdd(hn::Sub(vyi, vyj), ny, hn::Mul(hn::Sub(vxi, vxj), nx)));
    const VF m_eff = hn::Div(one, hn::Add(mi, mj));
    // F_n = k_n delta - m_eff gamma_n v_n (Schaefer's convention, LAMMPS gran/hooke).
    VF fn = hn::NegMulAdd(hn::Mul(g, m_eff), vn, hn::Mul(k, delta));
    if (limit) fn = hn::Max(fn, zero);
    hn::StoreU(hn::Mul(fn, nx), d, gx + q);
    hn::StoreU(hn::Mul(fn, ny), d, gy + q);
    hn::StoreU(hn::Mul(fn, nz), d, gz + q);
    hn::StoreU(delta, d, delta_out + q);
    // The padding lanes of the last block (pair 0, 0) carry delta = -0.5: they never win the maximum.
    max_delta = hn::Max(max_delta, delta);
  }
  // Pass 3, out of the vector loop (as the frictional kernel's): the forces onto the grains, in the contacts'
  // order (the sums are those of the loop that scattered each block of lanes in turn, bit for bit). Inside the
  // loop the narrow reloads of a block just written by wide stores wait on them.
  free_free = scatter_contact_forces(c.ij, m, gx, gy, gz, fx, fy, fz, n_free);
  return hn::GetLane(hn::MaxOfLanes(d, max_delta));
}

double LinearMeanPairFrictionAccumulate(const ContactBuffers& c, std::size_t m, const FrictionKernel& K,
                                        NeighborList& list, double* HWY_RESTRICT delta_out, std::size_t& free_free) {
  const DF d;
  using VF = hn::Vec<DF>;
  constexpr std::size_t N = hn::MaxLanes(DF());
  const VF k = hn::Set(d, K.k_n), g = hn::Set(d, K.gamma_n), kt = hn::Set(d, K.k_t), ratio = hn::Set(d, K.eta_ratio),
          mu = hn::Set(d, K.mu_g), vdt = hn::Set(d, K.dt), one = hn::Set(d, 1.0), zero = hn::Zero(d);
  const VF neg_inv_kt = hn::Set(d, -1.0 / K.k_t);
  HWY_ALIGN std::uint32_t ii[N], jj[N], ee[N];
  // Pass 3 reads what the vector loop wrote to these buffers (rather than from per-block arrays just
  // stored, whose narrow reloads wait on the wide stores).
  double* HWY_RESTRICT gx = K.gx;
  double* HWY_RESTRICT gy = K.gy;
  double* HWY_RESTRICT gz = K.gz;
  double* HWY_RESTRICT tcx = K.scratch;
  double* HWY_RESTRICT tcy = K.scratch + K.stride;
  double* HWY_RESTRICT tcz = K.scratch + 2 * K.stride;
  double* HWY_RESTRICT ri_ = K.scratch + 3 * K.stride;
  double* HWY_RESTRICT rj_ = K.scratch + 4 * K.stride;
  double* HWY_RESTRICT hx = K.scratch + 5 * K.stride;
  double* HWY_RESTRICT hy = K.scratch + 6 * K.stride;
  double* HWY_RESTRICT hz = K.scratch + 7 * K.stride;
  double* history = list.history.data();
  VF max_delta = hn::Set(d, -1.0);
  std::size_t ff = 0;
  for (std::size_t q = 0; q < m; q += N) {
    const std::size_t lanes = std::min(N, m - q);
    for (std::size_t l = 0; l < N; ++l) {
      ii[l] = static_cast<std::uint32_t>(c.ij[q + l]);
      jj[l] = static_cast<std::uint32_t>(c.ij[q + l] >> 32);
      ee[l] = c.entry[q + l];
      // A new contact starts with no spring: zeroed in place before the record load (rare, so the load's
      // wait for these stores costs little). The padding lanes (entry 0) claim nothing and read entry 0.
      if (l < lanes && !list.claim_history(ee[l])) {
        double* h = history + 3 * std::size_t{ee[l]};
        h[0] = h[1] = h[2] = 0.0;
      }
    }
    VF vxi, vyi, vzi, mi, vxj, vyj, vzj, mj, wxi, wyi, wzi, ri, wxj, wyj, wzj, rj, xx, xy, xz, unused;
    load_records(d, K.vel4, ii, vxi, vyi, vzi, mi);
    load_records(d, K.vel4, jj, vxj, vyj, vzj, mj);
    load_records(d, K.spin4, ii, wxi, wyi, wzi, ri);
    load_records(d, K.spin4, jj, wxj, wyj, wzj, rj);
    load_records<3>(d, history, ee, xx, xy, xz, unused);
    if (lanes < N) {  // the padding lanes keep no spring
      const auto real = hn::FirstN(d, lanes);
      xx = hn::IfThenElseZero(real, xx);
      xy = hn::IfThenElseZero(real, xy);
      xz = hn::IfThenElseZero(real, xz);
    }
    hn::StoreU(ri, d, ri_ + q);
    hn::StoreU(rj, d, rj_ + q);
    VF delta, nx, ny, nz;
    contact_geometry(d, c, q, delta, nx, ny, nz);
    const VF dvx = hn::Sub(vxi, vxj), dvy = hn::Sub(vyi, vyj), dvz = hn::Sub(vzi, vzj);
    const VF vn = hn::MulAdd(dvz, nz, hn::MulAdd(dvy, ny, hn::Mul(dvx, nx)));
    const VF m_eff = hn::Div(one, hn::Add(mi, mj));
    // Normal force: F_n = k_n delta - eta_n v_n with eta_n = m_eff gamma_n.
    const VF eta = hn::Mul(g, m_eff);
    VF fn = hn::NegMulAdd(eta, vn, hn::Mul(k, delta));
    if (K.limit) fn = hn::Max(fn, zero);
    // Relative velocity at the contact point: v_t = dv - v_n n - (r_i w_i + r_j w_j) x n.
    const VF sx = hn::MulAdd(ri, wxi, hn::Mul(rj, wxj));
    const VF sy = hn::MulAdd(ri, wyi, hn::Mul(rj, wyj));
    const VF sz = hn::MulAdd(ri, wzi, hn::Mul(rj, wzj));
    const VF vtx = hn::Sub(hn::NegMulAdd(vn, nx, dvx), hn::MulSub(sy, nz, hn::Mul(sz, ny)));
    const VF vty = hn::Sub(hn::NegMulAdd(vn, ny, dvy), hn::MulSub(sz, nx, hn::Mul(sx, nz)));
    const VF vtz = hn::Sub(hn::NegMulAdd(vn, nz, dvz), hn::MulSub(sx, ny, hn::Mul(sy, nx)));
    // The spring, rotated into the current tangent plane at its old length, then advanced by v_t dt.
    const VF xn = hn::MulAdd(xz, nz, hn::MulAdd(xy, ny, hn::Mul(xx, nx)));
    const VF old_len2 = hn::MulAdd(xz, xz, hn::MulAdd(xy, xy, hn::Mul(xx, xx)));
    xx = hn::NegMulAdd(xn, nx, xx);
    xy = hn::NegMulAdd(xn, ny, xy);
    xz = hn::NegMulAdd(xn, nz, xz);
    const VF new_len2 = hn::MulAdd(xz, xz, hn::MulAdd(xy, xy, hn::Mul(xx, xx)));
    const auto has_spring = hn::Gt(new_len2, zero);
    const VF scale = hn::IfThenElse(has_spring, hn::Sqrt(hn::Div(old_len2, hn::IfThenElse(has_spring, new_len2, one))), one);
    xx = hn::MulAdd(vtx, vdt, hn::Mul(xx, scale));
    xy = hn::MulAdd(vty, vdt, hn::Mul(xy, scale));
    xz = hn::MulAdd(vtz, vdt, hn::Mul(xz, scale));
    // F_t = -k_t xi - eta_t v_t, capped at mu_g |F_n| (sliding: the spring set to the capped force).
    const VF eta_t = hn::Mul(ratio, eta);
    VF ftx = hn::Neg(hn::MulAdd(kt, xx, hn::Mul(eta_t, vtx)));
    VF fty = hn::Neg(hn::MulAdd(kt, xy, hn::Mul(eta_t, vty)));
    VF ftz = hn::Neg(hn::MulAdd(kt, xz, hn::Mul(eta_t, vtz)));
    const VF ft_len = hn::Sqrt(hn::MulAdd(ftz, ftz, hn::MulAdd(fty, fty, hn::Mul(ftx, ftx))));
    const VF cap = hn::Mul(mu, hn::Abs(fn));
    // (No branch on whether a lane slides: which ones do is random, and a mispredicted branch costs more.)
    const auto slides = hn::Gt(ft_len, cap);
    const VF s = hn::Div(cap, hn::IfThenElse(slides, ft_len, one));
    ftx = hn::IfThenElse(slides, hn::Mul(ftx, s), ftx);
    fty = hn::IfThenElse(slides, hn::Mul(fty, s), fty);
    ftz = hn::IfThenElse(slides, hn::Mul(ftz, s), ftz);
    xx = hn::IfThenElse(slides, hn::Mul(hn::MulAdd(eta_t, vtx, ftx), neg_inv_kt), xx);
    xy = hn::IfThenElse(slides, hn::Mul(hn::MulAdd(eta_t, vty, fty), neg_inv_kt), xy);
    xz = hn::IfThenElse(slides, hn::Mul(hn::MulAdd(eta_t, vtz, ftz), neg_inv_kt), xz);
    hn::StoreU(xx, d, hx + q);
    hn::StoreU(xy, d, hy + q);
    hn::StoreU(xz, d, hz + q);
    hn::StoreU(hn::MulAdd(fn, nx, ftx), d, gx + q);
    hn::StoreU(hn::MulAdd(fn, ny, fty), d, gy + q);
    hn::StoreU(hn::MulAdd(fn, nz, ftz), d, gz + q);
    // n x F_t (the torque on each grain is -r n x F_t).
    hn::StoreU(hn::MulSub(ny, ftz, hn::Mul(nz, fty)), d, tcx + q);
    hn::StoreU(hn::MulSub(nz, ftx, hn::Mul(nx, ftz)), d, tcy + q);
    hn::StoreU(hn::MulSub(nx, fty, hn::Mul(ny, ftx)), d, tcz + q);
    hn::StoreU(delta, d, delta_out + q);
    max_delta = hn::Max(max_delta, delta);
  }
  // Pass 3, in two loops that each keep their pointers in registers: the springs back into the list and the
  // forces onto the grains, then the torques.
  const std::uint64_t* HWY_RESTRICT ij = c.ij;
  const std::uint32_t* HWY_RESTRICT entry = c.entry;
  double* HWY_RESTRICT fx = K.fx;
  double* HWY_RESTRICT fy = K.fy;
  double* HWY_RESTRICT fz = K.fz;
  for (std::size_t q = 0; q < m; ++q) {
    const auto i = static_cast<std::uint32_t>(ij[q]), j = static_cast<std::uint32_t>(ij[q] >> 32);
    double* h = history + 3 * std::size_t{entry[q]};
    h[0] = hx[q];
    h[1] = hy[q];
    h[2] = hz[q];
    fx[i] += gx[q];
    fy[i] += gy[q];
    fz[i] += gz[q];
    fx[j] -= gx[q];
    fy[j] -= gy[q];
    fz[j] -= gz[q];
    ff += static_cast<std::size_t>(j < K.n_free);
  }
  double* HWY_RESTRICT tx = K.tx;
  double* HWY_RESTRICT ty = K.ty;
  double* HWY_RESTRICT tz = K.tz;
  for (std::size_t q = 0; q < m; ++q) {
    const auto i = static_cast<std::uint32_t>(ij[q]), j = static_cast<std::uint32_t>(ij[q] >> 32);
    tx[i] -= ri_[q] * tcx[q];
    ty[i] -= ri_[q] * tcy[q];
    tz[i] -= ri_[q] * tcz[q];
    tx[j] -= rj_[q] * tcx[q];
    ty[j] -= rj_[q] * tcy[q];
    tz[j] -= rj_[q] * tcz[q];
  }
  free_free = ff;
  return hn::GetLane(hn::MaxOfLanes(d, max_delta));
}

}  // namespace HWY_NAMESPACE
}  // namespace vibrheo::dem::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vibrheo::dem::simd {

HWY_EXPORT(CompactContacts);
HWY_EXPORT(LinearMeanPairAccumulate);
HWY_EXPORT(KickDriftPack);
HWY_EXPORT(LinearMeanPairFrictionAccumulate);

double linear_mean_pair_friction_accumulate(const ContactBuffers& c, std::size_t m, const FrictionKernel& k,
                                            NeighborList& list, double* delta, std::size_t& free_free) {
  return HWY_DYNAMIC_DISPATCH(LinearMeanPairFrictionAccumulate)(c, m, k, list, delta, free_free);
}

DisplacementBox kick_drift_pack(const DriftArrays& a, std::size_t n, double dt) {
  return HWY_DYNAMIC_DISPATCH(KickDriftPack)(a, n, dt);
}

std::size_t compact_contacts(const std::uint32_t* owner, const std::uint32_t* entries, std::size_t k0,
                             std::size_t k1, const double* pos4, double Lx, double Ly, const ContactBuffers& out) {
  return HWY_DYNAMIC_DISPATCH(CompactContacts)(owner, entries, k0, k1, pos4, Lx, Ly, out);
}

double linear_mean_pair_accumulate(const ContactBuffers& c, std::size_t m, const double* vel4, double k_n,
                                   double gamma_n, bool limit, double* fx, double* fy, double* fz, double* delta,
                                   std::uint32_t n_free, std::size_t& free_free, double* gx, double* gy, double* gz) {
  return HWY_DYNAMIC_DISPATCH(LinearMeanPairAccumulate)(c, m, vel4, k_n, gamma_n, limit, fx, fy, fz, delta, n_free,
                                                         free_free, gx, gy, gz);
}

const char* active_target() {
  // The target the dispatch table resolves to: the best one supported and not disabled (lower bit = better).
  const std::int64_t supported = hwy::SupportedTargets() & (HWY_TARGETS);
  return hwy::TargetName(supported & -supported);
}

std::vector<std::string> available_targets() {
  std::vector<std::string> out;
  hwy::SetSupportedTargetsForTest(0);
  for (std::int64_t bits = hwy::SupportedTargets() & (HWY_TARGETS); bits != 0; bits &= bits - 1)
    out.emplace_back(hwy::TargetName(bits & -bits));
  return out;
}

void use_target(const std::string& name) {
  hwy::SetSupportedTargetsForTest(0);
  if (name.empty()) return;
  for (std::int64_t bits = hwy::SupportedTargets() & (HWY_TARGETS); bits != 0; bits &= bits - 1)
    if (name == hwy::TargetName(bits & -bits)) {
      hwy::SetSupportedTargetsForTest(bits & -bits);
      return;
    }
  throw std::invalid_argument("SIMD instruction set \"" + name + "\" is not available on this CPU");
}

}  // namespace vibrheo::dem::simd
#endif

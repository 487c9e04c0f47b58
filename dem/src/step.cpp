// The time step: make_state, the velocity-Verlet step with its force passes, the computed
// stable time step.
//
// Component dispatch: step() turns the scene's runtime switches (gravity, damping, bonds and
// their model, rotation, walls) into template arguments ONCE per step, so each pass runs a
// loop compiled for exactly the components in use; a component left out costs nothing.
// Fixed-order accumulation: contact forces are computed per contact and added to both discs
// so that each disc sums its contacts in increasing contact order whatever the number of
// threads (see pass 2). Every floating-point result is therefore independent of it.
// Vector forms: the passes' loops take two discs or contacts per SSE2 instruction, four per
// AVX2 instruction where the CPU has it (chosen at run time), each lane the scalar code's
// operations in its order, so every form gives the same bits (simd.hpp).
#include "demla/dem/step.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "demla/dem/laws/dispatch.hpp"
#include "simd.hpp"
#include "demla/dem/bonding.hpp"
#include "demla/dem/generate.hpp"
#include "demla/dem/neighbour.hpp"
#include "parallel.hpp"
#include "walls.hpp"

#if DEMLA_DEM_AVX2
namespace demla::dem::detail::simd {
namespace {
bool cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}
bool avx2_default() {
  const char* e = std::getenv("DEMLA_SIMD");
  return cpu_has_avx2() && !(e != nullptr && std::strcmp(e, "sse2") == 0);
}
std::atomic<bool>& avx2_flag() {
  static std::atomic<bool> on{avx2_default()};
  return on;
}
}  // namespace
bool avx2_on() { return avx2_flag().load(std::memory_order_relaxed); }
void set_avx2(bool on) { avx2_flag().store(on && cpu_has_avx2(), std::memory_order_relaxed); }
}  // namespace demla::dem::detail::simd
#endif

namespace demla::dem {

namespace {

using laws::BondEvent;
using laws::LawParams;
using detail::DiscCut;
using detail::threads_for;

constexpr std::uint8_t kIntact = static_cast<std::uint8_t>(BondState::intact);
constexpr std::uint8_t kJustBroke = 0x80;  // transient flag on a bond that broke this step

// Per-disc broken-bond counters: a serial pass (fixed order), only in steps with breaks.
void count_breaks_per_disc(State& s) {
  ContactStore& C = s.contacts;
  std::uint16_t* nb = s.particles.bonds_broken.data();
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] & kJustBroke) {
      C.bond[c] = static_cast<std::uint8_t>(C.bond[c] & ~kJustBroke);
      if (nb[C.i[c]] < 0xffff) nb[C.i[c]] += 1;
      if (nb[C.j[c]] < 0xffff) nb[C.j[c]] += 1;
    }
  }
}

// Calls f.template operator()<b0, b1, ...>() with the runtime bools as template arguments.
template <bool... Bs, class F>
void with_flags(F&& f) {
  f.template operator()<Bs...>();
}
template <bool... Bs, class F, class... Rest>
void with_flags(F&& f, bool b, Rest... rest) {
  if (b) {
    with_flags<Bs..., true>(std::forward<F>(f), rest...);
  } else {
    with_flags<Bs..., false>(std::forward<F>(f), rest...);
  }
}

inline double sgn(double v) { return static_cast<double>((v > 0.0) - (v < 0.0)); }

// After a force pass: move the cut towards the threads' measured rates (discs per busy
// second), a fifth of the way per step and at most 1 % of the discs per share, so that one
// noisy step (a thread preempted for a moment) moves it little; each thread keeps at least a
// quarter of an even share. INVARIANT: 0 = cut[0] < ... < cut[nb] = 1.
void balance_split(ThreadSplit& split, std::uint32_t nb, const double* busy_s) {
  std::vector<double>& cut = split.cut;
  if (cut.size() != nb + 1u) {
    cut.resize(nb + 1u);
    for (std::uint32_t b = 0; b <= nb; ++b) cut[b] = static_cast<double>(b) / nb;
  }
  std::vector<double> share(nb), rate(nb);
  double rate_sum = 0.0;
  for (std::uint32_t b = 0; b < nb; ++b) {
    share[b] = cut[b + 1] - cut[b];
    rate[b] = share[b] / std::max(busy_s[b], 1e-9);
    rate_sum += rate[b];
  }
  if (!(rate_sum > 0.0) || !std::isfinite(rate_sum)) return;
  const double floor = 0.25 / nb;
  double total = 0.0;
  for (std::uint32_t b = 0; b < nb; ++b) {
    const double move = std::clamp(0.2 * (rate[b] / rate_sum - share[b]), -0.01, 0.01);
    share[b] = std::max(floor, share[b] + move);
    total += share[b];
  }
  double acc = 0.0;
  for (std::uint32_t b = 0; b < nb; ++b) {
    cut[b] = acc;
    acc += share[b] / total;
  }
  cut[nb] = 1.0;
}

#if DEMLA_DEM_AVX2
// Pass 1, four discs at a time from p while four are left (AVX2): the lanes
// perform the scalar loop's operations in its order; their maxima go into d2max with
// std::max (exact in any order; a NaN displacement passed over, as in the other forms).
// Returns the first disc not done.
template <bool kRot>
DEMLA_AVX2 std::uint32_t kick_drift_quads(std::uint32_t p, std::uint32_t pe, double dt, double hdt, double* __restrict x,
                                          double* __restrict y, double* __restrict vx, double* __restrict vy,
                                          const double* __restrict fx, const double* __restrict fy,
                                          const double* __restrict im, const double* __restrict xr,
                                          const double* __restrict yr, double& d2max,
                                          [[maybe_unused]] const double* __restrict r, [[maybe_unused]] double* __restrict w,
                                          [[maybe_unused]] double* __restrict th, [[maybe_unused]] const double* __restrict tq) {
  using namespace detail::simd;
  const V4 vhdt = set4(hdt), vdt = set4(dt);
  V4 m2 = set4(0.0);
  for (; p + 3 < pe; p += 4) {
    if constexpr (kRot) {
      const V4 rr = load4(r + p);
      const V4 ii = set4(2.0) * load4(im + p) / (rr * rr);
      const V4 iw = load4(w + p) + vhdt * load4(tq + p) * ii;
      store4(w + p, iw);
      store4(th + p, load4(th + p) + vdt * iw);
    }
    const V4 ivx = load4(vx + p) + vhdt * load4(fx + p) * load4(im + p);
    const V4 ivy = load4(vy + p) + vhdt * load4(fy + p) * load4(im + p);
    store4(vx + p, ivx);
    store4(vy + p, ivy);
    const V4 nxp = load4(x + p) + vdt * ivx;
    const V4 nyp = load4(y + p) + vdt * ivy;
    store4(x + p, nxp);
    store4(y + p, nyp);
    const V4 dx = nxp - load4(xr + p), dy = nyp - load4(yr + p);
    m2 = std_max(m2, dx * dx + dy * dy);
  }
  double lane[4];
  store4(lane, m2);
  for (double l : lane) d2max = std::max(d2max, l);
  return p;
}
#endif

// ---- Pass 1: half kick and drift; returns the largest squared displacement since the last
// neighbour rebuild (an exact max reduction: thread-count independent).
template <bool kRot>
double kick_drift(State& s, int threads) {
  ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  const double dt = s.dt_s, hdt = 0.5 * dt;
  double* __restrict x = P.x_m.data();
  double* __restrict y = P.y_m.data();
  double* __restrict vx = P.vx_m_per_s.data();
  double* __restrict vy = P.vy_m_per_s.data();
  const double* __restrict fx = P.fx_N.data();
  const double* __restrict fy = P.fy_N.data();
  const double* __restrict im = P.inv_mass_per_kg.data();
  const double* __restrict xr = s.neighbour.x_ref_m.data();
  const double* __restrict yr = s.neighbour.y_ref_m.data();
  [[maybe_unused]] const double* __restrict r = P.radius_m.data();
  [[maybe_unused]] double* __restrict w = P.omega_rad_per_s.data();
  [[maybe_unused]] double* __restrict th = P.theta_rad.data();
  [[maybe_unused]] const double* __restrict tq = P.torque_N_m.data();
  const int nt = threads_for(threads, static_cast<long>(n));
  const DiscCut dc{&s.split.cut, n, static_cast<std::uint32_t>(nt)};
  std::vector<double> part(dc.nb, 0.0);  // each block's max, combined below (max is exact)
#if DEMLA_DEM_AVX2
  const bool avx2 = detail::simd::avx2_on();
#endif
  detail::parallel_blocks(dc.nb, [&, x = x, y = y, vx = vx, vy = vy, fx = fx, fy = fy, im = im, xr = xr, yr = yr](std::uint32_t b) {
    // (The pointers captured by value: by reference they are reloaded after every store.)
    double d2max = 0.0;
    std::uint32_t p = dc.lo(b);
    const std::uint32_t pe = dc.lo(b + 1);
#if DEMLA_DEM_AVX2
    if (avx2) p = kick_drift_quads<kRot>(p, pe, dt, hdt, x, y, vx, vy, fx, fy, im, xr, yr, d2max, r, w, th, tq);
#endif
#if DEMLA_DEM_SSE2
    if constexpr (!kRot) {
      // Two discs at a time, each lane the scalar loop's operations in its order (the same
      // bits); the lanes' maxima combined with std::max (a max is exact in any order, and
      // std_max keeps std::max's NaN rule: a NaN displacement is passed over, as below).
      using namespace detail::simd;
      const V2 vhdt(hdt), vdt(dt);
      V2 m2(0.0);
      for (; p + 1 < pe; p += 2) {
        const V2 ivx = load2(vx + p) + vhdt * load2(fx + p) * load2(im + p);
        const V2 ivy = load2(vy + p) + vhdt * load2(fy + p) * load2(im + p);
        store2(vx + p, ivx);
        store2(vy + p, ivy);
        const V2 nxp = load2(x + p) + vdt * ivx;
        const V2 nyp = load2(y + p) + vdt * ivy;
        store2(x + p, nxp);
        store2(y + p, nyp);
        const V2 dx = nxp - load2(xr + p), dy = nyp - load2(yr + p);
        m2 = std_max(m2, dx * dx + dy * dy);
      }
      double lane[2];
      m2.store(lane);
      d2max = std::max(std::max(d2max, lane[0]), lane[1]);
    }
#endif
    for (; p < pe; ++p) {
      const double ivx = vx[p] + hdt * fx[p] * im[p];
      const double ivy = vy[p] + hdt * fy[p] * im[p];
      vx[p] = ivx;
      vy[p] = ivy;
      const double nxp = x[p] + dt * ivx;
      const double nyp = y[p] + dt * ivy;
      x[p] = nxp;
      y[p] = nyp;
      const double dx = nxp - xr[p], dy = nyp - yr[p];
      d2max = std::max(d2max, dx * dx + dy * dy);
      if constexpr (kRot) {
        const double ii = 2.0 * im[p] / (r[p] * r[p]);
        const double iw = w[p] + hdt * tq[p] * ii;
        w[p] = iw;
        th[p] += dt * iw;
      }
    }
    part[b] = d2max;
  });
  return *std::max_element(part.begin(), part.end());
}

struct BreakCounts {
  std::uint64_t tension = 0;
  std::uint64_t shear = 0;
};

// Every evaluation of the bond law (a step, evaluate_forces, rebuild_derived, and through
// them conform_state and scale_radii) ends here: the breaks it made are counted once, in the
// run's counters and per disc, and the transient flag is cleared, so no bond byte is left
// outside BondState (breaks made outside step() are counted too).
void record_breaks(State& s, const BreakCounts& br) {
  s.counters.bonds_broken_tension += br.tension;
  s.counters.bonds_broken_shear += br.shear;
  if (br.tension + br.shear > 0) count_breaks_per_disc(s);
}

// Body force, local damping and (kKick) the closing half kick of one disc.
struct FinishParams {
  double hdt;
  double gx, gy;        // gravity, m/s^2
  double mass_per_r2;   // density * pi * 1 m, kg/m^2
  double alpha;         // local damping
};

template <bool kGravity, bool kDamping, bool kRot, bool kKick>
inline void finish_disc(const FinishParams& fp, std::uint32_t p, double fx, double fy, double tq, double* __restrict vx,
                        double* __restrict vy, double* __restrict pfx, double* __restrict pfy,
                        const double* __restrict im, const double* __restrict r, double* __restrict w,
                        double* __restrict ptq) {
  if constexpr (kGravity) {
    const double m = fp.mass_per_r2 * r[p] * r[p];
    fx += m * fp.gx;
    fy += m * fp.gy;
  }
  if constexpr (kDamping) {
    fx -= fp.alpha * std::abs(fx) * sgn(vx[p]);
    fy -= fp.alpha * std::abs(fy) * sgn(vy[p]);
    if constexpr (kRot) tq -= fp.alpha * std::abs(tq) * sgn(w[p]);
  }
  pfx[p] = fx;
  pfy[p] = fy;
  if constexpr (kRot) ptq[p] = tq;
  if constexpr (kKick) {
    vx[p] += fp.hdt * fx * im[p];
    vy[p] += fp.hdt * fy * im[p];
    if constexpr (kRot) w[p] += fp.hdt * tq * (2.0 * im[p] / (r[p] * r[p]));
  }
}

#if DEMLA_DEM_AVX2
// finish_disc (without wall terms), four discs at a time from p while
// four are left (AVX2), each lane finish_disc's operations in its order; sgn(v) as
// (v > 0) - (v < 0), 1, -1 or +0. Returns the first disc not done.
template <bool kGravity, bool kDamping, bool kRot, bool kKick>
DEMLA_AVX2 std::uint32_t finish_quads(const FinishParams& fp, std::uint32_t p, std::uint32_t pe, double* __restrict vx,
                                      double* __restrict vy, double* __restrict pfx, double* __restrict pfy,
                                      const double* __restrict im, const double* __restrict r,
                                      [[maybe_unused]] double* __restrict w, [[maybe_unused]] double* __restrict ptq) {
  using namespace detail::simd;
  [[maybe_unused]] const V4 one = set4(1.0);
  [[maybe_unused]] const __m256d zero = _mm256_setzero_pd();
  [[maybe_unused]] auto sgn4 = [&](V4 v) DEMLA_AVX2 {
    return V4{_mm256_and_pd(_mm256_cmp_pd(v.v, zero, _CMP_GT_OQ), one.v)} -
           V4{_mm256_and_pd(_mm256_cmp_pd(v.v, zero, _CMP_LT_OQ), one.v)};
  };
  for (; p + 3 < pe; p += 4) {
    V4 fx = load4(pfx + p), fy = load4(pfy + p);
    if constexpr (kGravity) {
      const V4 rr = load4(r + p);
      const V4 m = set4(fp.mass_per_r2) * rr * rr;
      fx = fx + m * set4(fp.gx);
      fy = fy + m * set4(fp.gy);
    }
    if constexpr (kDamping) {
      fx = fx - set4(fp.alpha) * abs(fx) * sgn4(load4(vx + p));
      fy = fy - set4(fp.alpha) * abs(fy) * sgn4(load4(vy + p));
    }
    [[maybe_unused]] V4 tq;
    if constexpr (kRot) {
      tq = load4(ptq + p);
      if constexpr (kDamping) tq = tq - set4(fp.alpha) * abs(tq) * sgn4(load4(w + p));
      store4(ptq + p, tq);
    }
    store4(pfx + p, fx);
    store4(pfy + p, fy);
    if constexpr (kKick) {
      const V4 ip = load4(im + p);
      store4(vx + p, load4(vx + p) + set4(fp.hdt) * fx * ip);
      store4(vy + p, load4(vy + p) + set4(fp.hdt) * fy * ip);
      if constexpr (kRot) {
        const V4 rr = load4(r + p);
        store4(w + p, load4(w + p) + set4(fp.hdt) * tq * (set4(2.0) * ip / (rr * rr)));
      }
    }
  }
  return p;
}
#endif

FinishParams finish_params(const Scene& scene, const State& s) {
  FinishParams fp{};
  fp.hdt = 0.5 * s.dt_s;
  if (scene.gravity_m_per_s2) {
    fp.gx = scene.gravity_m_per_s2->x;
    fp.gy = scene.gravity_m_per_s2->y;
  }
  fp.mass_per_r2 = scene.material.density_kg_per_m3 * std::numbers::pi;
  fp.alpha = scene.damping ? scene.damping->alpha : 0.0;
  return fp;
}

// ---- Pass 3: completes each disc's force in a fixed order: its contact sum (pass 2), then
// its wall contacts (list order), then body force and damping; kKick closes the step with
// the second half kick. Runs per block of discs right after pass 2 of that block (same
// thread, data still in its cache); each block finds its share of the wall-contact list
// (sorted by disc) and walks it with a cursor, so the sums do not depend on the blocking.
struct FinishCtx {
  FinishParams fp;
  ParticleStore* P;
  const WallContactStore* W;
  std::vector<detail::WallGeom> geom;  // per wall
  std::vector<double> wall_k;          // per wall
  detail::WallHit* hits;               // [nw] out: each candidate's gap and direction
};
using FinishFn = void (*)(const FinishCtx&, std::uint32_t lo, std::uint32_t hi);

template <bool kRot, bool kWalls, bool kGravity, bool kDamping, bool kKick>
void finish_block(const FinishCtx& ctx, std::uint32_t lo, std::uint32_t hi) {
  ParticleStore& P = *ctx.P;
  const FinishParams fp = ctx.fp;
  double* __restrict vx = P.vx_m_per_s.data();
  double* __restrict vy = P.vy_m_per_s.data();
  double* __restrict pfx = P.fx_N.data();
  double* __restrict pfy = P.fy_N.data();
  const double* __restrict im = P.inv_mass_per_kg.data();
  const double* __restrict r = P.radius_m.data();
  [[maybe_unused]] const double* __restrict px = P.x_m.data();
  [[maybe_unused]] const double* __restrict py = P.y_m.data();
  double* __restrict w = P.omega_rad_per_s.data();
  double* __restrict ptq = P.torque_N_m.data();
  [[maybe_unused]] const std::uint32_t nw = ctx.W->size();
  [[maybe_unused]] const std::uint32_t* __restrict wp = ctx.W->particle.data();
  [[maybe_unused]] const std::uint32_t* __restrict ww = ctx.W->wall.data();
  [[maybe_unused]] const detail::WallGeom* geom = ctx.geom.data();
  [[maybe_unused]] const double* wall_k = ctx.wall_k.data();
  [[maybe_unused]] detail::WallHit* hits = ctx.hits;
  [[maybe_unused]] std::uint32_t cur = 0;
  if constexpr (kWalls) cur = static_cast<std::uint32_t>(std::lower_bound(wp, wp + nw, lo) - wp);
#if DEMLA_DEM_AVX2
  [[maybe_unused]] const bool avx2 = detail::simd::avx2_on();
#endif
  for (std::uint32_t p = lo; p < hi;) {
    // The discs up to the next one with wall candidates (most of them): no wall terms, a loop
    // without the cursor test (the same operations per disc as below without its walls).
    std::uint32_t run_end = hi;
    if constexpr (kWalls) run_end = cur < nw ? std::min(hi, wp[cur]) : hi;
#if DEMLA_DEM_AVX2
    if (avx2) p = finish_quads<kGravity, kDamping, kRot, kKick>(fp, p, run_end, vx, vy, pfx, pfy, im, r, w, ptq);
#endif
    for (; p < run_end; ++p) {
      double tq = 0.0;
      if constexpr (kRot) tq = ptq[p];
      finish_disc<kGravity, kDamping, kRot, kKick>(fp, p, pfx[p], pfy[p], tq, vx, vy, pfx, pfy, im, r, w, ptq);
    }
    if (p >= hi) break;
    // Disc p has wall candidates (list order).
    double fx = pfx[p], fy = pfy[p], tq = 0.0;
    if constexpr (kRot) tq = ptq[p];
    if constexpr (kWalls) {
      for (; cur < nw && wp[cur] == p; ++cur) {
        const detail::WallHit h = detail::wall_hit(geom[ww[cur]], px[p], py[p], r[p]);
        hits[cur] = h;  // for the read-out
        const double f = h.gap_m < 0.0 ? -wall_k[ww[cur]] * h.gap_m : 0.0;
        fx += f * h.dx;
        fy += f * h.dy;
      }
    }
    finish_disc<kGravity, kDamping, kRot, kKick>(fp, p, fx, fy, tq, vx, vy, pfx, pfy, im, r, w, ptq);
    ++p;
  }
}

// ---- Pass 2: contact forces, one contact at a time, then summed into the discs.
// shear_dt is the time over which the relative tangential velocity accumulates into fs: dt
// in a step, 0 for an evaluation (initial forces, rebuild_derived), which leaves fs unchanged
// and breaks only the bonds an edit of the state (cohesion, radii, positions) put beyond
// their strength; the caller counts the breaks (record_breaks). Every contact leaves its fs,
// fn, fx, fy in the contact arrays.
//
// kScatter: the contact sums of each disc go into P.fx_N / fy_N (and, with rotation, the sum
// of -fs times the branch-vector lengths into P.torque_N_m), in a FIXED order: 0, then the disc's
// contacts in increasing contact index (the order of a gather through its adjacency), so the
// sums do not depend on the thread count. The list is sorted by (i, j), so a disc's contacts
// as j all come before its own row, and a row ends with its largest j. The discs are cut into
// nb contiguous blocks (one per thread, at State::split's cut), block b taking the rows of
// its discs; a "cross"
// contact of block b has j beyond the block (at the end of its row; rare once the discs are
// sorted by cell):
//  A. each block evaluates all its contacts into the contact arrays and lists its cross
//     contacts with their forces; barrier;
//  B. each block zeroes its discs' sums, adds the cross contacts of the earlier blocks that
//     end in it (their indices are below all of its own), adds its non-cross contacts to
//     both discs in contact order, ends with its cross contacts' i side (nothing else reaches
//     a disc i after its row) and completes its discs (pass 3).
// Each disc thus sums exactly the sequence of a serial pass, for any nb and any cut; no thread waits for
// another's share of the work before the barrier (evaluating then summing costs the same as
// doing both per contact: measured).
// The force of one contact (pass 2's kernel). Each thread works on its own copy, so that
// the pointers and constants stay in registers (nothing the loop stores can alias them).
template <bool kBonds, class Law, bool kRot>
struct ContactKernel {
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const double* r;
  const double* w;
  double* fs;
  double* fn;
  double* cfx;
  double* cfy;
  std::uint8_t* bond;
  const double* coh;
  LawParams law;
  double shear_dt;

  ContactKernel(const Scene& scene, State& s, double shear_dt_s)
      : x(s.particles.x_m.data()),
        y(s.particles.y_m.data()),
        vx(s.particles.vx_m_per_s.data()),
        vy(s.particles.vy_m_per_s.data()),
        r(s.particles.radius_m.data()),
        w(s.particles.omega_rad_per_s.data()),
        fs(s.contacts.fs_N.data()),
        fn(s.contacts.fn_N.data()),
        cfx(s.contacts.fx_N.data()),
        cfy(s.contacts.fy_N.data()),
        bond(s.contacts.bond.data()),
        coh(s.contacts.c_mu_N_per_m.data()),
        law{scene.material.k_normal_N_per_m, scene.material.k_shear_N_per_m, scene.material.tan_phi_mu},
        shear_dt(shear_dt_s) {}

  // Contact c = (i, j): its force on j (Fx, Fy) and shear force Fs; fs written back, fn, fx,
  // fy stored; returns what happened to its bond (counted by the caller).
  BondEvent operator()(std::uint32_t c, std::uint32_t i, std::uint32_t j, double& Fx, double& Fy, double& Fs) const {
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double d2 = dx * dx + dy * dy;
    const double rsum = r[i] + r[j];
    // Unit normal from i to j. The 1e-300 is below the rounding of any real d2 (so d is
    // exact) and keeps coincident centres finite (n = 0, no force); no branch.
    const double d = std::sqrt(d2 + 1e-300);
    const double inv = 1.0 / d;
    const double nx = dx * inv;
    const double ny = dy * inv;
    const double overlap = rsum - d;
    double vt = (vy[j] - vy[i]) * nx - (vx[j] - vx[i]) * ny;  // along t = (-ny, nx)
    // Spins act through the branch vectors to the contact point (PFC), of lengths
    // r_i - overlap / 2 and r_j - overlap / 2: two discs in rigid co-rotation then have vt = 0
    // (with the full radii it was -omega overlap). Pass 2B uses the same arms for the torques.
    if constexpr (kRot) {
      const double h = 0.5 * overlap;
      vt -= w[i] * (r[i] - h) + w[j] * (r[j] - h);
    }
    const double du_t = vt * shear_dt;
    double f_n = 0.0, f_s = fs[c];
    BondEvent ev = BondEvent::none;
    bool bonded = false;
    if constexpr (kBonds) bonded = bond[c] == kIntact;
    if (bonded) {
      if constexpr (kBonds) {
        ev = Law::bonded(overlap, du_t, law, coh[c], f_n, f_s, bond[c]);
        if (ev != BondEvent::none) bond[c] |= kJustBroke;  // cleared by count_breaks_per_disc
      }
    } else {
      laws::slip_law(overlap, du_t, law, f_n, f_s);  // branch-free: apart gives zeros
    }
    Fx = f_n * nx - f_s * ny;
    Fy = f_n * ny + f_s * nx;
    Fs = f_s;
    fs[c] = f_s;
    fn[c] = f_n;
    cfx[c] = Fx;
    cfy[c] = Fy;
    return ev;
  }

#if DEMLA_DEM_SSE2
  // Two contacts c, c + 1 at once in the two lanes of SSE2 registers (baseline x86-64):
  // every lane performs exactly the operations of operator() and of the law in the same order
  // (IEEE: the same bits; the library is built with -ffp-contract=off so neither path fuses a
  // multiply-add), half the sqrt/div issue slots; results into the contact arrays.
  // The geometry both laws share: overlap and tangential increment of each lane.
  struct PairGeom {
    detail::simd::V2 nx, ny, overlap, du_t;
  };
  PairGeom pair_geom(std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1) const {
    using namespace detail::simd;
    const V2 dx = lanes(x, j0, j1) - lanes(x, i0, i1);
    const V2 dy = lanes(y, j0, j1) - lanes(y, i0, i1);
    const V2 d2 = dx * dx + dy * dy;
    const V2 rsum = lanes(r, i0, i1) + lanes(r, j0, j1);
    const V2 d = sqrt(d2 + V2(1e-300));
    const V2 inv = V2(1.0) / d;
    const V2 nx = dx * inv;
    const V2 ny = dy * inv;
    const V2 overlap = rsum - d;
    V2 vt = (lanes(vy, j0, j1) - lanes(vy, i0, i1)) * nx - (lanes(vx, j0, j1) - lanes(vx, i0, i1)) * ny;
    if constexpr (kRot) {
      const V2 h = V2(0.5) * overlap;
      vt = vt - (lanes(w, i0, i1) * (lanes(r, i0, i1) - h) + lanes(w, j0, j1) * (lanes(r, j0, j1) - h));
    }
    return {nx, ny, overlap, vt * V2(shear_dt)};
  }
  void store_pair(std::uint32_t c, const PairGeom& g, detail::simd::V2 f_n, detail::simd::V2 f_s) const {
    using namespace detail::simd;
    const V2 fx = f_n * g.nx - f_s * g.ny;
    const V2 fy = f_n * g.ny + f_s * g.nx;
    store2(fs + c, f_s);
    store2(fn + c, f_n);
    store2(cfx + c, fx);
    store2(cfy + c, fy);
  }
  // slip_law()'s normal force, lane by lane: fn = kn (o + |o|) / 2 (0 apart).
  detail::simd::V2 slip_fn(detail::simd::V2 overlap) const {
    using namespace detail::simd;
    return V2(law.kn_N_per_m) * (V2(0.5) * (overlap + abs(overlap)));
  }
  // Two slip contacts (not intact bonds).
  void pair(std::uint32_t c, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1) const {
    using namespace detail::simd;
    const PairGeom g = pair_geom(i0, j0, i1, j1);
    // slip_law(), lane by lane: fn, lim = mu fn, fs = min(max(fs - ks du, -lim), lim).
    const V2 f_n = slip_fn(g.overlap);
    const V2 lim = V2(law.mu) * f_n;
    const V2 f_s = std_min(std_max(load2(fs + c) - V2(law.ks_N_per_m) * g.du_t, -lim), lim);
    store_pair(c, g, f_n, f_s);
  }
  // Two contacts of the DF law in any bond states: an intact bond's lane runs its bond law
  // (laws::DuctileFragile::bonded), any other lane the slip law, chosen per lane by a mask, so
  // each lane performs exactly its law's operations (the same bits as operator()). Returns
  // false, having stored nothing, when an intact lane breaks in tension: the caller evaluates
  // it one by one (operator()), which breaks and flags the bond. Otherwise the shear limit:
  // where |fs| > lim, fs = copysign(lim, fs), written as min(max(fs, -lim), lim): the same
  // bits, since a bond that is not too tense has lim = fn mu + c_mu >= +0 (fn mu >= -c_mu
  // rounds to a sum >= +0; c_mu = 0 needs fn >= 0), and NaN passes through both unchanged.
  // A pair of mixed states (an intact bond beside a contact without one) was two scalar
  // evaluations behind a branch that the contact order makes unpredictable.
  bool pair_df(std::uint32_t c, std::uint32_t i0, std::uint32_t j0, std::uint32_t i1, std::uint32_t j1, bool bonded0,
               bool bonded1) const {
    using namespace detail::simd;
    const PairGeom g = pair_geom(i0, j0, i1, j1);
    const __m128d bonded = _mm_castsi128_pd(_mm_set_epi64x(bonded1 ? -1 : 0, bonded0 ? -1 : 0));
    // The trial shear force, the same in both laws (bond_trial; slip_law).
    const V2 f_t = load2(fs + c) - V2(law.ks_N_per_m) * g.du_t;
    // The bond law: fn = kn overlap; too_tense: c_mu > 0 ? fn mu < -c_mu : fn < 0.
    const V2 fn_bond = V2(law.kn_N_per_m) * g.overlap;
    const V2 cm = load2(coh + c);
    const __m128d pos = _mm_cmpgt_pd(cm.v, _mm_setzero_pd());
    const __m128d t_c = _mm_cmplt_pd((fn_bond * V2(law.mu)).v, (-cm).v);
    const __m128d t_0 = _mm_cmplt_pd(fn_bond.v, _mm_setzero_pd());
    const __m128d tense = _mm_and_pd(bonded, _mm_or_pd(_mm_and_pd(pos, t_c), _mm_andnot_pd(pos, t_0)));
    if (_mm_movemask_pd(tense) != 0) return false;
    const V2 lim_bond = fn_bond * V2(law.mu) + cm;  // shear_limit
    // The slip law: fn, lim = mu fn.
    const V2 fn_slip = slip_fn(g.overlap);
    const V2 lim_slip = V2(law.mu) * fn_slip;
    const V2 f_n = select(bonded, fn_bond, fn_slip);
    const V2 lim = select(bonded, lim_bond, lim_slip);
    const V2 f_s = std_min(std_max(f_t, -lim), lim);
    store_pair(c, g, f_n, f_s);
    return true;
  }
  // One step of the DF law's two-lane loop at contact c (c + 1 below the block's end): two
  // contacts without an intact bond by pair(), two in any states by pair_df(), or, where a bond
  // breaks in tension, contact c alone by operator(), which breaks, flags and is counted here.
  // Returns the next contact. The two-lane loop and the four-lane loop's fallback both call it.
  std::uint32_t df_two(std::uint32_t c, const std::uint32_t* __restrict ci, const std::uint32_t* __restrict cj,
                       const std::uint8_t* __restrict bd, std::uint64_t& n_tension, std::uint64_t& n_shear) const {
    const bool b0 = bd[c] == kIntact, b1 = bd[c + 1] == kIntact;
    if (!(b0 || b1)) {
      pair(c, ci[c], cj[c], ci[c + 1], cj[c + 1]);
      return c + 2;
    }
    if (pair_df(c, ci[c], cj[c], ci[c + 1], cj[c + 1], b0, b1)) return c + 2;
    double Fx, Fy, Fs;
    const BondEvent ev = (*this)(c, ci[c], cj[c], Fx, Fy, Fs);
    n_tension += ev == BondEvent::broke_tension;
    n_shear += ev == BondEvent::broke_shear;
    return c + 1;
  }
#endif

#if DEMLA_DEM_AVX2
  // Four contacts c .. c + 3 at once in AVX2 registers: pair_geom, pair and pair_df above with
  // four lanes, the same operations in the same order per lane (the same bits). k_i and k_j
  // are the four contacts' disc indices.
  struct QuadGeom {
    detail::simd::V4 nx, ny, overlap, du_t;
  };
  DEMLA_AVX2 QuadGeom quad_geom(const std::uint32_t* k_i, const std::uint32_t* k_j) const {
    using namespace detail::simd;
    const V4 dx = gather4(x, k_j) - gather4(x, k_i);
    const V4 dy = gather4(y, k_j) - gather4(y, k_i);
    const V4 d2 = dx * dx + dy * dy;
    const V4 ri = gather4(r, k_i), rj = gather4(r, k_j);
    const V4 rsum = ri + rj;
    const V4 d = sqrt(d2 + set4(1e-300));
    const V4 inv = set4(1.0) / d;
    const V4 nx = dx * inv;
    const V4 ny = dy * inv;
    const V4 overlap = rsum - d;
    V4 vt = (gather4(vy, k_j) - gather4(vy, k_i)) * nx - (gather4(vx, k_j) - gather4(vx, k_i)) * ny;
    if constexpr (kRot) {
      const V4 h = set4(0.5) * overlap;
      vt = vt - (gather4(w, k_i) * (ri - h) + gather4(w, k_j) * (rj - h));
    }
    return {nx, ny, overlap, vt * set4(shear_dt)};
  }
  DEMLA_AVX2 void store_quad(std::uint32_t c, const QuadGeom& g, detail::simd::V4 f_n, detail::simd::V4 f_s) const {
    using namespace detail::simd;
    const V4 fx = f_n * g.nx - f_s * g.ny;
    const V4 fy = f_n * g.ny + f_s * g.nx;
    store4(fs + c, f_s);
    store4(fn + c, f_n);
    store4(cfx + c, fx);
    store4(cfy + c, fy);
  }
  DEMLA_AVX2 detail::simd::V4 slip_fn4(detail::simd::V4 overlap) const {
    using namespace detail::simd;
    return set4(law.kn_N_per_m) * (set4(0.5) * (overlap + abs(overlap)));
  }
  // Four slip contacts (not intact bonds).
  DEMLA_AVX2 void quad(std::uint32_t c, const std::uint32_t* ci, const std::uint32_t* cj) const {
    using namespace detail::simd;
    const QuadGeom g = quad_geom(ci + c, cj + c);
    const V4 f_n = slip_fn4(g.overlap);
    const V4 lim = set4(law.mu) * f_n;
    const V4 f_s = std_min(std_max(load4(fs + c) - set4(law.ks_N_per_m) * g.du_t, -lim), lim);
    store_quad(c, g, f_n, f_s);
  }
  // Four contacts of the DF law in any bond states (pair_df with four lanes): false, having
  // stored nothing, when an intact lane breaks in tension.
  DEMLA_AVX2 bool quad_df(std::uint32_t c, const std::uint32_t* ci, const std::uint32_t* cj, __m256d bonded) const {
    using namespace detail::simd;
    const QuadGeom g = quad_geom(ci + c, cj + c);
    const V4 f_t = load4(fs + c) - set4(law.ks_N_per_m) * g.du_t;
    const V4 fn_bond = set4(law.kn_N_per_m) * g.overlap;
    const V4 cm = load4(coh + c);
    const __m256d zero = _mm256_setzero_pd();
    const __m256d pos = _mm256_cmp_pd(cm.v, zero, _CMP_GT_OQ);
    const __m256d t_c = _mm256_cmp_pd((fn_bond * set4(law.mu)).v, (-cm).v, _CMP_LT_OQ);
    const __m256d t_0 = _mm256_cmp_pd(fn_bond.v, zero, _CMP_LT_OQ);
    const __m256d tense = _mm256_and_pd(bonded, _mm256_or_pd(_mm256_and_pd(pos, t_c), _mm256_andnot_pd(pos, t_0)));
    if (_mm256_movemask_pd(tense) != 0) return false;
    const V4 lim_bond = fn_bond * set4(law.mu) + cm;
    const V4 fn_slip = slip_fn4(g.overlap);
    const V4 lim_slip = set4(law.mu) * fn_slip;
    const V4 f_n = select(bonded, fn_bond, fn_slip);
    const V4 lim = select(bonded, lim_bond, lim_slip);
    const V4 f_s = std_min(std_max(f_t, -lim), lim);
    store_quad(c, g, f_n, f_s);
    return true;
  }
  // Block A's contacts [c, ce) four at a time while four are left; returns the first contact
  // not evaluated (the two-lane and scalar loops take the rest). Without bonds, quad(); with
  // the DF law, quad_df() whatever the bond states, four slip contacts by quad(), and a quad
  // where a bond breaks in tension by the two-lane loop's step (df_two) at its first contact.
  DEMLA_AVX2 std::uint32_t quads(std::uint32_t c, std::uint32_t ce, const std::uint32_t* __restrict ci,
                                 const std::uint32_t* __restrict cj, const std::uint8_t* __restrict bd,
                                 std::uint64_t& n_tension, std::uint64_t& n_shear) const {
    if constexpr (!kBonds) {
      for (; c + 3 < ce; c += 4) quad(c, ci, cj);
    } else if constexpr (std::is_same_v<Law, laws::DuctileFragile>) {
      const __m256i intact = _mm256_set1_epi64x(kIntact);
      while (c + 3 < ce) {
        // The four bond bytes widened to lanes: all ones where intact.
        std::uint32_t bytes;
        std::memcpy(&bytes, bd + c, 4);
        const __m256d bonded = _mm256_castsi256_pd(
            _mm256_cmpeq_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(static_cast<int>(bytes))), intact));
        const int m = _mm256_movemask_pd(bonded);
        if (m == 0) {
          quad(c, ci, cj);
          c += 4;
          continue;
        }
        if (quad_df(c, ci, cj, bonded)) {
          c += 4;
          continue;
        }
        c = df_two(c, ci, cj, bd, n_tension, n_shear);
      }
    }
    return c;
  }
#endif
};

template <bool kBonds, class Law, bool kRot, bool kScatter>
BreakCounts contact_forces(const Scene& scene, State& s, double shear_dt, int threads, FinishFn finish,
                           const FinishCtx* finish_ctx) {
  ParticleStore& P = s.particles;
  ContactStore& C = s.contacts;
  const std::uint32_t n = P.size();
  const std::uint32_t nc = C.size();
  using Kernel = ContactKernel<kBonds, Law, kRot>;
  const Kernel kernel(scene, s, shear_dt);
  double* __restrict pfx = P.fx_N.data();
  double* __restrict pfy = P.fy_N.data();
  [[maybe_unused]] double* __restrict ptq = P.torque_N_m.data();
  const std::uint32_t* __restrict ci = C.i.data();
  const std::uint32_t* __restrict cj = C.j.data();
  [[maybe_unused]] const double* __restrict fs = C.fs_N.data();
  const double* __restrict cfx = C.fx_N.data();
  const double* __restrict cfy = C.fy_N.data();
  [[maybe_unused]] const double* __restrict cfn = C.fn_N.data();
  [[maybe_unused]] const double* __restrict rad = P.radius_m.data();
  [[maybe_unused]] const double half_over_kn = 0.5 / scene.material.k_normal_N_per_m;
  // Torques of contact c on i and j: -fs times the branch-vector lengths r - overlap / 2 (the
  // kernel's arms), with overlap = fn / kn, exact wherever fs != 0 (fs is 0 apart, and the
  // only fn that is not kn overlap, DD's tension clamp, comes with fs = 0).
  [[maybe_unused]] auto torques = [&](std::uint32_t c, std::uint32_t i, std::uint32_t j, double& ti, double& tj) {
    const double h = cfn[c] * half_over_kn;
    ti = -((rad[i] - h) * fs[c]);
    tj = -((rad[j] - h) * fs[c]);
  };
  auto count = [](BondEvent ev, std::uint64_t& tension, std::uint64_t& shear) {
    if constexpr (kBonds) {
      tension += ev == BondEvent::broke_tension;
      shear += ev == BondEvent::broke_shear;
    }
  };

  const std::uint32_t nb = static_cast<std::uint32_t>(threads_for(threads, static_cast<long>(nc)));
  const DiscCut dc{&s.split.cut, n, nb};  // block b: discs [dc.lo(b), dc.lo(b + 1))
  std::vector<double> busy_s(kScatter ? nb : 0, 0.0);  // each block's busy time (load balance)
  auto contact_lo = [ci, nc](std::uint32_t p) {  // first contact with i >= p
    return static_cast<std::uint32_t>(std::lower_bound(ci, ci + nc, p) - ci);
  };
  // Cross contacts of each block in increasing index, with their forces: a compact buffer, so
  // that the block that receives them reads a few cache lines written by the other thread.
  struct Cross {
    std::uint32_t c;
    double fx, fy, ti, tj;  // force on j; torques on i and j (rotation only)
  };
  std::vector<std::vector<Cross>> cross(kScatter ? nb : 0);
  std::vector<BreakCounts> breaks(nb);  // each block's, summed below (integers: exact)
#if DEMLA_DEM_AVX2
  const bool avx2 = detail::simd::avx2_on();
#endif
  // Block b on thread b: A, barrier, B.
  detail::parallel_blocks(nb, [&](std::uint32_t b) {
    const Kernel eval = kernel;
    double t0 = nb > 1 ? detail::wtime() : 0.0;
    std::uint64_t n_tension = 0, n_shear = 0;
    // A. Every contact of the block (two at a time where the kernel has a two-lane form).
    {
      const std::uint32_t hi = dc.lo(b + 1);
      const std::uint32_t ce = contact_lo(hi);
      std::uint32_t c = contact_lo(dc.lo(b));
      double Fx, Fy, Fs;
#if DEMLA_DEM_AVX2
      if constexpr (!kBonds || std::is_same_v<Law, laws::DuctileFragile>) {
        if (avx2) c = eval.quads(c, ce, ci, cj, C.bond.data(), n_tension, n_shear);
      }
#endif
#if DEMLA_DEM_SSE2
      if constexpr (!kBonds) {
        for (; c + 1 < ce; c += 2) eval.pair(c, ci[c], cj[c], ci[c + 1], cj[c + 1]);
      } else if constexpr (std::is_same_v<Law, laws::DuctileFragile>) {
        // Two at a time whatever their bond states (the paper's DF law; two contacts without
        // an intact bond, as in the preparation before the bonds, by the slip pair alone); a
        // pair where a bond breaks, one at a time.
        const std::uint8_t* __restrict bd = C.bond.data();
        while (c + 1 < ce) c = eval.df_two(c, ci, cj, bd, n_tension, n_shear);
      }
#endif
      for (; c < ce; ++c) count(eval(c, ci[c], cj[c], Fx, Fy, Fs), n_tension, n_shear);
      if constexpr (kScatter) {
        if (b + 1 < nb) {  // the last block has none: j < n
          std::vector<Cross>& out = cross[b];
          detail::for_each_at_least(cj, contact_lo(dc.lo(b)), ce, hi, [&](std::uint32_t k) {
            Cross x{k, cfx[k], cfy[k], 0.0, 0.0};
            if constexpr (kRot) torques(k, ci[k], cj[k], x.ti, x.tj);
            out.push_back(x);
          });
        }
      }
    }
    breaks[b] = {n_tension, n_shear};
    if constexpr (kScatter) {
      if (nb > 1) {
        busy_s[b] = detail::wtime() - t0;
        detail::team_barrier();
        t0 = detail::wtime();
      }
      // B. The block's sums, in contact order, then its discs' completion.
      {
        const std::uint32_t lo = dc.lo(b), hi = dc.lo(b + 1);
        for (std::uint32_t p = lo; p < hi; ++p) {
          pfx[p] = 0.0;
          pfy[p] = 0.0;
          if constexpr (kRot) ptq[p] = 0.0;
        }
        for (std::uint32_t e = 0; e < b; ++e) {
          for (const Cross& x : cross[e]) {
            const std::uint32_t j = cj[x.c];
            if (j >= lo && j < hi) {
              pfx[j] += x.fx;
              pfy[j] += x.fy;
              if constexpr (kRot) ptq[j] += x.tj;
            }
          }
        }
        // Row by row: disc i's own sum stays in registers over its row (every contact that
        // reaches i as j lies in an earlier row, and no j of its row is i), so each disc still
        // adds exactly the serial sequence. The pointers are copied into the block's locals
        // (captured by reference they would be reloaded after every store).
        {
          double* __restrict bfx = pfx;
          double* __restrict bfy = pfy;
          [[maybe_unused]] double* __restrict btq = ptq;
          const std::uint32_t* __restrict bi = ci;
          const std::uint32_t* __restrict bj = cj;
          const double* __restrict bcx = cfx;
          const double* __restrict bcy = cfy;
          const std::uint32_t ce = contact_lo(hi);
          std::uint32_t c = contact_lo(lo);
          while (c < ce) {
            const std::uint32_t i = bi[c];
            double sx = bfx[i], sy = bfy[i];
            [[maybe_unused]] double st = 0.0;
            if constexpr (kRot) st = btq[i];
            for (; c < ce && bi[c] == i; ++c) {
              const std::uint32_t j = bj[c];
              if (j >= hi) continue;  // a cross contact: its i side below
              const double Fx = bcx[c], Fy = bcy[c];
              sx -= Fx;
              sy -= Fy;
              bfx[j] += Fx;
              bfy[j] += Fy;
              if constexpr (kRot) {
                double ti, tj;
                torques(c, i, j, ti, tj);
                st += ti;
                btq[j] += tj;
              }
            }
            bfx[i] = sx;
            bfy[i] = sy;
            if constexpr (kRot) btq[i] = st;
          }
        }
        for (const Cross& x : cross[b]) {
          const std::uint32_t i = ci[x.c];
          pfx[i] -= x.fx;
          pfy[i] -= x.fy;
          if constexpr (kRot) ptq[i] += x.ti;
        }
        if (finish) finish(*finish_ctx, lo, hi);  // pass 3 on the completed block
      }
      if (nb > 1) busy_s[b] += detail::wtime() - t0;
    }
  });
  std::uint64_t n_tension = 0, n_shear = 0;
  for (const BreakCounts& br : breaks) {
    n_tension += br.tension;
    n_shear += br.shear;
  }
  if constexpr (kScatter) {
    if (nb > 1) balance_split(s.split, nb, busy_s.data());
  }
  return {n_tension, n_shear};
}

template <bool kScatter>
BreakCounts dispatch_contact_forces(const Scene& scene, State& s, double shear_dt, FinishFn finish = nullptr,
                                    const FinishCtx* finish_ctx = nullptr) {
  BreakCounts out;
  const bool bonds = scene.bonds.has_value();
  const BondModel model = bonds ? scene.bonds->model : BondModel::DF;
  with_flags(
      [&]<bool kBonds, bool kRot>() {
        if constexpr (kBonds) {
          out = with_bond_law(model, [&]<class Law>() {
            return contact_forces<true, Law, kRot, kScatter>(scene, s, shear_dt, scene.threads, finish, finish_ctx);
          });
        } else {
          out = contact_forces<false, laws::DuctileFragile, kRot, kScatter>(scene, s, shear_dt, scene.threads, finish, finish_ctx);
        }
      },
      bonds, scene.free_rotation);
  return out;
}

// Contact forces into the discs (pass 2), then walls, body force, damping and, kKick, the
// closing half kick (pass 3); then the walls' read-out (force, stress, contacts), serially
// in list order. Returns the bonds broken in pass 2.
template <bool kKick>
BreakCounts forces_and_kick(const Scene& scene, State& s, double shear_dt) {
  const bool walls = !s.walls.empty();
  std::vector<detail::WallHit> hits(walls ? s.wall_contacts.size() : 0);
  FinishCtx ctx{finish_params(scene, s), &s.particles, &s.wall_contacts, {}, {}, hits.data()};
  if (walls) {
    for (const WallState& ws : s.walls) {
      ctx.geom.push_back(detail::wall_geom(ws));
      ctx.wall_k.push_back(ws.k_normal_N_per_m);
    }
  }
  FinishFn fn = nullptr;
  with_flags([&]<bool kRot, bool kWalls, bool kGravity, bool kDamping>() { fn = &finish_block<kRot, kWalls, kGravity, kDamping, kKick>; },
             scene.free_rotation, walls, scene.gravity_m_per_s2.has_value(), scene.damping.has_value());
  const BreakCounts br = dispatch_contact_forces<true>(scene, s, shear_dt, fn, &ctx);
  if (walls) detail::wall_readout(scene, s, hits);
  return br;
}

void check_state_matches(const Scene& scene, const State& s) {
  const std::uint32_t n = s.particles.size();
  const std::uint32_t nc = s.contacts.size();
  auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("state does not match the scene: ") + what);
  };
  if (s.particles.y_m.size() != n || s.particles.vx_m_per_s.size() != n || s.particles.vy_m_per_s.size() != n ||
      s.particles.fx_N.size() != n || s.particles.fy_N.size() != n || s.particles.radius_m.size() != n ||
      s.particles.inv_mass_per_kg.size() != n || s.particles.id.size() != n) {
    bad("particle arrays differ in length");
  }
  const std::size_t nrot = scene.free_rotation ? n : 0;
  if (s.particles.omega_rad_per_s.size() != nrot || s.particles.torque_N_m.size() != nrot ||
      s.particles.theta_rad.size() != nrot) {
    bad("rotation arrays must be allocated exactly when scene.free_rotation is set");
  }
  const std::size_t nb = scene.bonds ? nc : 0;
  if (s.contacts.bond.size() != nb || s.contacts.c_mu_N_per_m.size() != nb ||
      s.particles.bonds_broken.size() != (scene.bonds ? n : 0)) {
    bad("bond arrays must be allocated exactly when scene.bonds is set");
  }
  if (s.contacts.j.size() != nc || s.contacts.fs_N.size() != nc) bad("contact arrays differ in length");
  if (s.walls.size() != scene.walls.size()) bad("number of walls differs");
  if (!(s.dt_s > 0.0)) bad("dt_s must be > 0");
}

}  // namespace

// ---------------------------------------------------------------------------------------
double critical_time_step(const Scene& scene, const State& s) {
  // Over what can touch a disc before the next neighbour rebuild: its entries in the contact
  // list (every pair within r_i + r_j + skin at the last rebuild, and bonded pairs at any gap:
  // the rebuild comes before any other pair can close its gap) and its wall candidates
  // (within r + skin of the wall), touching yet or not. K_i = N_i max(kn, ks) + the sum of its
  // candidate walls' k, at least kn; dt_i = sqrt(m_i / K_i). With free rotation also
  // sqrt(I_i / (N_i ks r_i^2)) = sqrt(m_i / (2 N_i ks)) (arms <= r_i; a bonded pair pulled
  // apart has r + gap / 2, gap << r below any finite tensile strength).
  // Why this is stable (velocity Verlet needs dt < 2 / omega_max): a contact stores at most
  // max(kn, ks) |u_j - u_i|^2 / 2 <= max(kn, ks) (|u_i|^2 + |u_j|^2), a wall k |u_i|^2 / 2,
  // so the Rayleigh quotient bounds omega_max^2 <= max_i 2 K_i / m_i and dt_i = sqrt(m_i / K_i)
  // is below the limit by sqrt(2) (locked rotation); with rotation the same bound with the
  // shear split over translation and spin gives exactly the two dt_i above. The bound needs
  // only counts and masses (no directions), so it is the same whenever it is evaluated
  // between two rebuilds, for any thread count, and after a restart (the lists are saved).
  // Cheap (it runs at rebuilds only): integer counts (exact in any order), one pass over the
  // discs with the wall candidates walked by a cursor (the list is sorted by disc), and the
  // min of sqrt(m / K) taken as sqrt(1 / max(inv_m K)) (sqrt is monotone: one sqrt).
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  const WallContactStore& W = s.wall_contacts;
  const std::uint32_t n = P.size();
  const double kn = scene.material.k_normal_N_per_m, ks = scene.material.k_shear_N_per_m;
  const double kappa = std::max(kn, ks);
  std::vector<std::uint32_t> count(n, 0);  // list entries per disc
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    count[C.i[c]] += 1;
    count[C.j[c]] += 1;
  }
  double q = 0.0;  // max over free discs of K / m, 1/s^2
  std::uint32_t cur = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    double k_walls = 0.0;
    for (; cur < W.size() && W.particle[cur] == p; ++cur) k_walls += s.walls[W.wall[cur]].k_normal_N_per_m;
    const double im = P.inv_mass_per_kg[p];
    if (!(im > 0.0)) continue;  // kinematic
    q = std::max(q, im * std::max(kappa * count[p] + k_walls, kn));
    if (scene.free_rotation) q = std::max(q, 2.0 * im * (ks * std::max<std::uint32_t>(count[p], 1)));
  }
  return q > 0.0 ? std::sqrt(1.0 / q) : std::numeric_limits<double>::infinity();
}

namespace {

std::string dt_above_message(double dt_s, double crit_s, const char* when) {
  std::ostringstream os;
  os.precision(6);
  os << "scene field 'time_step.dt_s': value " << dt_s << " s is above the critical time step " << crit_s << " s "
     << when
     << " (min over discs of sqrt(m / K), K = max(kn, ks) per contact that can form before the next neighbour "
        "rebuild + the k of each wall it can reach); use a value <= that, or leave dt_s out to use safety * critical";
  return os.str();
}

// The critical step of the current lists into the state, and the dt of the next steps: the
// user's (kept even when above: run() stops on it, check_time_step()), or safety * critical.
void refresh_time_step(const Scene& scene, State& s) {
  const double crit = critical_time_step(scene, s);
  s.dt_critical_s = crit;
  if (scene.time_step.dt_s) {
    s.dt_s = *scene.time_step.dt_s;
  } else {
    s.dt_s = std::isfinite(crit) ? scene.time_step.safety * crit : 1.0;  // no free disc: any dt
  }
}

}  // namespace

void update_time_step(const Scene& scene, State& s) {
  refresh_time_step(scene, s);
  if (scene.time_step.dt_s && *scene.time_step.dt_s > s.dt_critical_s) {
    throw std::invalid_argument(dt_above_message(*scene.time_step.dt_s, s.dt_critical_s, "at the start"));
  }
}

std::string check_time_step(const Scene& scene, const State& s) {
  if (!scene.time_step.dt_s || !(s.dt_s > s.dt_critical_s)) return {};
  std::ostringstream when;
  when.precision(9);
  when << "of the contacts formed by step " << s.step << " (t = " << s.time_s << " s)";
  return dt_above_message(s.dt_s, s.dt_critical_s, when.str().c_str());
}

void rebuild_derived(const Scene& scene, State& s) {
  check_state_matches(scene, s);
  rebuild_adjacency(s);
  const std::uint32_t nc = s.contacts.size();
  s.contacts.fn_N.assign(nc, 0.0);
  s.contacts.fx_N.assign(nc, 0.0);
  s.contacts.fy_N.assign(nc, 0.0);
  // No shear increment: fs and the disc forces are unchanged; a bond breaks only if the state
  // was edited since its last evaluation (a checkpoint is not), and is then counted.
  record_breaks(s, dispatch_contact_forces<false>(scene, s, 0.0));
  detail::wall_readout(scene, s);
}

namespace {

// make_state of a validated scene: the discs are checked (generate.hpp), then taken.
State state_from_discs(const Scene& scene, Discs d) {
  const std::size_t discs = d.x_m.size();
  const ParticleInit& given = scene.particles;
  for (const auto& [field, size] : {std::pair{"particles.vx_m_per_s", given.vx_m_per_s.size()},
                                    std::pair{"particles.vy_m_per_s", given.vy_m_per_s.size()},
                                    std::pair{"particles.fixed", given.fixed.size()}}) {
    if (size != 0 && size != discs) {
      throw std::invalid_argument(std::string("scene field '") + field + "': length " + std::to_string(size) +
                                  " must be 0 or " + std::to_string(discs) + " (one entry per disc)");
    }
  }
  check_initial_discs(scene, d.x_m, d.y_m, d.radius_m, given.generate ? "particles.generate" : "particles");
  State s;
  ParticleStore& P = s.particles;
  P.x_m = std::move(d.x_m);
  P.y_m = std::move(d.y_m);
  P.radius_m = std::move(d.radius_m);
  const std::uint32_t n = P.size();
  P.vx_m_per_s = scene.particles.vx_m_per_s.empty() ? std::vector<double>(n, 0.0) : scene.particles.vx_m_per_s;
  P.vy_m_per_s = scene.particles.vy_m_per_s.empty() ? std::vector<double>(n, 0.0) : scene.particles.vy_m_per_s;
  P.fx_N.assign(n, 0.0);
  P.fy_N.assign(n, 0.0);
  P.inv_mass_per_kg.resize(n);
  const double rho_pi = scene.material.density_kg_per_m3 * std::numbers::pi;
  for (std::uint32_t p = 0; p < n; ++p) {
    const bool fixed = !scene.particles.fixed.empty() && scene.particles.fixed[p] != 0;
    P.inv_mass_per_kg[p] = fixed ? 0.0 : 1.0 / (rho_pi * P.radius_m[p] * P.radius_m[p]);
  }
  if (scene.free_rotation) {
    P.omega_rad_per_s.assign(n, 0.0);
    P.torque_N_m.assign(n, 0.0);
    P.theta_rad.assign(n, 0.0);
  }
  P.id.resize(n);
  for (std::uint32_t p = 0; p < n; ++p) P.id[p] = p;
  if (scene.bonds) P.bonds_broken.assign(n, 0);

  s.walls = detail::init_walls(scene);
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (double r : P.radius_m) {
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  s.neighbour.skin_m = scene.neighbour.skin_m.value_or(0.3 * rmin);

  // Guard domain: given, or the bounding box of discs and walls grown on each side.
  if (scene.guards.domain) {
    s.domain = *scene.guards.domain;
  } else {
    Box b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    auto grow = [&b](double x, double y, double r) {
      b.x_min_m = std::min(b.x_min_m, x - r);
      b.y_min_m = std::min(b.y_min_m, y - r);
      b.x_max_m = std::max(b.x_max_m, x + r);
      b.y_max_m = std::max(b.y_max_m, y + r);
    };
    for (std::uint32_t p = 0; p < n; ++p) grow(P.x_m[p], P.y_m[p], P.radius_m[p]);
    for (const WallState& w : s.walls) {
      grow(w.p0_m.x, w.p0_m.y, 0.0);
      grow(w.p1_m.x, w.p1_m.y, 0.0);
    }
    const double m = std::max({b.x_max_m - b.x_min_m, b.y_max_m - b.y_min_m, 100.0 * rmax});
    s.domain = {b.x_min_m - m, b.y_min_m - m, b.x_max_m + m, b.y_max_m + m};
  }

  rebuild_neighbours(scene, s, scene.neighbour.resort_every_rebuilds > 0 ? Resort::now : Resort::never);
  if (scene.bonds && scene.bonds->bond_initial_contacts) bond_contacts(scene, s, scene.bonds->c_mu_N_per_m);
  update_time_step(scene, s);

  evaluate_forces(scene, s);  // forces at t = 0 for the first half kick
  return s;
}

}  // namespace

State make_state(const Scene& scene, Discs discs) {
  validate(scene);
  const std::size_t n = discs.x_m.size();
  if (n == 0 || n > std::numeric_limits<std::uint32_t>::max() / 2 || discs.y_m.size() != n || discs.radius_m.size() != n) {
    throw std::invalid_argument("make_state: the discs' x_m, y_m and radius_m must have the same length in [1, 2^31) (" +
                                std::to_string(n) + ", " + std::to_string(discs.y_m.size()) + ", " +
                                std::to_string(discs.radius_m.size()) + ")");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(discs.x_m[k]) || !std::isfinite(discs.y_m[k]) ||
        !(discs.radius_m[k] > 0.0 && std::isfinite(discs.radius_m[k]))) {
      throw std::invalid_argument("make_state: disc " + std::to_string(k) +
                                  " needs a finite centre and a finite radius > 0");
    }
  }
  return state_from_discs(scene, std::move(discs));
}

State make_state(const Scene& scene) {
  validate(scene);
  return state_from_discs(scene, initial_discs(scene));
}

void evaluate_forces(const Scene& scene, State& s) {
  check_state_matches(scene, s);
  refresh_time_step(scene, s);  // the lists, radii or masses may have changed (scale_radii)
  // No shear increment: fs is unchanged; bonds the edits put beyond their strength break
  // here, and are counted (as in a step).
  record_breaks(s, forces_and_kick<false>(scene, s, 0.0));
  if (!s.walls.empty()) detail::update_servos(s);
}

void step(const Scene& scene, State& s) {
  // The row offsets are derived: rebuild them if a loader or protocol left them stale.
  if (s.contacts.row_start.size() != static_cast<std::size_t>(s.particles.size()) + 1 ||
      s.contacts.row_start.back() != s.contacts.size()) {
    rebuild_adjacency(s);
  }
  // 1. Half kick and drift.
  double d2max = 0.0;
  if (scene.free_rotation) {
    d2max = kick_drift<true>(s, scene.threads);
  } else {
    d2max = kick_drift<false>(s, scene.threads);
  }
  // 2. Walls move; skin test (pairs close by at most 2 dmax, disc-wall by dmax + wall move).
  double wmax = 0.0;
  if (!s.walls.empty()) {
    detail::move_walls(s);
    for (const WallState& w : s.walls) {
      wmax = std::max(wmax, std::hypot(w.p0_m.x - w.ref_p0_m.x, w.p0_m.y - w.ref_p0_m.y));
    }
  }
  const double dmax = std::sqrt(d2max);
  const bool rebuild =
      s.neighbour.rebuild_requested || 2.0 * dmax > s.neighbour.skin_m || dmax + wmax > s.neighbour.skin_m;
  if (rebuild) rebuild_neighbours(scene, s, Resort::when_due);
  // 3. Contact forces into the discs; 4. walls, body force, damping, closing half kick.
  const double dt = s.dt_s;  // this step's, for both half kicks
  record_breaks(s, forces_and_kick<true>(scene, s, dt));
  // The next steps' dt, from the new lists (critical_time_step: it covers every contact and
  // wall contact that can form before the next rebuild). A user dt above it is kept; run()
  // stops on it before the next step (check_time_step).
  if (rebuild) refresh_time_step(scene, s);
  // 5. Servo walls choose their next velocity (for the next step's dt).
  if (!s.walls.empty()) detail::update_servos(s);
  s.time_s += dt;
  s.step += 1;
}

StopCondition after_steps(const State& state, std::uint64_t n) {
  StopCondition sc;
  sc.end_step = state.step + n;
  return sc;
}

StepComponents step_components(const Scene& scene) {
  // The same switches as the dispatch in dispatch_contact_forces() and forces_and_kick().
  StepComponents c;
  c.bonds = scene.bonds.has_value();
  if (c.bonds) c.bond_model = scene.bonds->model;
  c.free_rotation = scene.free_rotation;
  c.walls = !scene.walls.empty();
  c.gravity = scene.gravity_m_per_s2.has_value();
  c.damping = scene.damping.has_value();
  return c;
}

std::string describe(const StepComponents& c) {
  std::string s = "contacts";
  if (c.bonds) s += std::string(", bonds (") + bond_model_name(c.bond_model) + ")";
  if (c.free_rotation) s += ", free rotation";
  if (c.walls) s += ", walls";
  if (c.gravity) s += ", gravity";
  if (c.damping) s += ", local damping";
  return s;
}

}  // namespace demla::dem

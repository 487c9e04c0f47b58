// Neighbour search: cell grid + Verlet skin, history-preserving merge, re-sort by cell.
//
// Every pass that runs in parallel writes per-disc (or per-row) outputs whose values and
// order do not depend on the thread count: a count pass, a prefix sum, a fill pass.
#include "demla/dem/neighbour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <type_traits>

#include "disc_arrays.hpp"
#include "parallel.hpp"
#include "walls.hpp"

namespace demla::dem {

namespace {

using detail::DiscCut;
using detail::threads_for;
constexpr std::uint8_t kNever = static_cast<std::uint8_t>(BondState::never_bonded);

// The cell grid: square cells of side h = 2 r_max + skin (so every candidate pair lies in the
// same or an adjacent cell) whatever the spread of the discs, so that memory and time stay
// O(n) even with debris far away (a grid that coarsened its cells to fit the bounding box
// tested O(n^2) pairs with one disc 300 m away). Each disc's cell (cx, cy), counted from the
// bounding box's corner from 1 (so cx - 1, cy - 1 are valid), has the key cy W + cx with
// W = nx + 2 (so cx + 1 and the row above are valid too); the discs are listed by key, stably
// (increasing index within a cell): the row-major cell order, which the re-sort uses.
//  - dense (the key range K = W (ny + 2) is at most 2 n + 16, as in an ordinary bed): one
//    counting sort over all K cells; a disc's neighbour ranges are read off the cell starts
//    (cells cx - 1 .. cx + 1 of a row are contiguous). Memory: K + 1 starts.
//  - sparse (discs spread far apart): a stable LSD radix sort of 64-bit keys (passes of at
//    most log2(n) + 2 bits: O(n) buckets each); only the occupied cells (runs of equal keys)
//    are stored, each with the item ranges of its three neighbouring cells in the rows
//    cy - 1, cy, cy + 1, found by two-pointer sweeps (the targets grow with the key).
struct Grid {
  double x0 = 0.0, y0 = 0.0, inv_h = 0.0;
  bool dense = true;
  std::uint64_t row = 0;                  // W: key step of one cell row
  std::vector<std::uint32_t> cell_of;     // [n] dense: the disc's key; sparse: its occupied cell
  std::vector<std::uint32_t> cell_start;  // dense [K + 1] items before each key; sparse [m + 1]
                                          // items of each occupied cell
  std::vector<std::uint32_t> items;       // [n] discs sorted by key, then index
  std::vector<std::uint32_t> nbr;         // sparse [6 m] per cell: rows cy - 1, cy, cy + 1:
                                          // [lo, hi) in items
  std::uint64_t sort_buckets = 0;         // counting buckets of one sort pass (stats)
};

// Bits needed to write v.
int bit_width(std::uint64_t v) {
  int b = 0;
  while (v >> b) ++b;
  return b;
}

// The step's thread cut (detail::DiscCut) for a pass over the discs.
DiscCut disc_blocks(const State& s, int threads) {
  const std::uint32_t n = s.particles.size();
  return {&s.split.cut, n, static_cast<std::uint32_t>(threads_for(threads, static_cast<long>(n)))};
}

void build_grid(const State& s, Grid& g, int threads) {
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  const DiscCut db = disc_blocks(s, threads);
  // Bounding box: per-block std::min / std::max, combined in block order (the same values as
  // one serial scan, NaN positions ignored alike).
  struct Box4 {
    double xmin = std::numeric_limits<double>::infinity(), xmax = -std::numeric_limits<double>::infinity();
    double ymin = std::numeric_limits<double>::infinity(), ymax = -std::numeric_limits<double>::infinity();
    double rmax = 0.0;
  };
  std::vector<Box4> part(db.nb);
  detail::parallel_blocks(db.nb, [&](std::uint32_t b) {
    Box4 q;
    for (std::uint32_t p = db.lo(b); p < db.lo(b + 1); ++p) {
      q.xmin = std::min(q.xmin, P.x_m[p]);
      q.xmax = std::max(q.xmax, P.x_m[p]);
      q.ymin = std::min(q.ymin, P.y_m[p]);
      q.ymax = std::max(q.ymax, P.y_m[p]);
      q.rmax = std::max(q.rmax, P.radius_m[p]);
    }
    part[b] = q;
  });
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin, rmax = 0.0;
  for (const Box4& q : part) {
    xmin = std::min(xmin, q.xmin);
    xmax = std::max(xmax, q.xmax);
    ymin = std::min(ymin, q.ymin);
    ymax = std::max(ymax, q.ymax);
    rmax = std::max(rmax, q.rmax);
  }
  if (!(xmax >= xmin && ymax >= ymin && std::isfinite(xmax - xmin) && std::isfinite(ymax - ymin))) {
    throw std::runtime_error("neighbour search: non-finite disc positions");
  }
  double h = 2.0 * rmax + s.neighbour.skin_m;
  // Cells per axis below 1e9 (keys below 2^60): only a spread of some thousand km for mm
  // discs, far outside any guard domain, makes the cells coarser.
  const double w = xmax - xmin, hh = ymax - ymin;
  while (std::max(w, hh) / h > 1.0e9) h *= 2.0;
  g.x0 = xmin;
  g.y0 = ymin;
  g.inv_h = 1.0 / h;
  const std::uint64_t nx = static_cast<std::uint64_t>(std::floor(w * g.inv_h)) + 1;
  const std::uint64_t ny = static_cast<std::uint64_t>(std::floor(hh * g.inv_h)) + 1;
  const std::uint64_t W = nx + 2, K = W * (ny + 2);  // keys in [W + 1, K - W - 2]
  g.row = W;
  g.dense = K <= 2.0 * n + 16.0;
  // Cell keys, in parallel per disc, into `out`.
  const Grid& cg = g;
  auto cell_keys = [&](auto* out) {
    detail::parallel_blocks(db.nb, [&](std::uint32_t b) {
      for (std::uint32_t p = db.lo(b); p < db.lo(b + 1); ++p) {
        const std::uint64_t cx = std::min<std::uint64_t>(nx - 1, static_cast<std::uint64_t>((P.x_m[p] - cg.x0) * cg.inv_h));
        const std::uint64_t cy = std::min<std::uint64_t>(ny - 1, static_cast<std::uint64_t>((P.y_m[p] - cg.y0) * cg.inv_h));
        out[p] = static_cast<std::remove_reference_t<decltype(*out)>>((cy + 1) * W + cx + 1);
      }
    });
  };
  g.items.resize(n);
  g.cell_of.resize(n);
  if (g.dense) {
    // One counting sort over the K cells (stable); cell_of keeps the keys.
    std::uint32_t* kp = g.cell_of.data();
    cell_keys(kp);
    g.sort_buckets = K;
    g.cell_start.assign(K + 1, 0u);
    for (std::uint32_t p = 0; p < n; ++p) g.cell_start[kp[p] + 1] += 1;
    for (std::uint64_t k = 0; k < K; ++k) g.cell_start[k + 1] += g.cell_start[k];
    std::vector<std::uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
    for (std::uint32_t p = 0; p < n; ++p) g.items[fill[kp[p]]++] = p;
    return;
  }
  // Sparse: 64-bit keys, stable LSD radix sort.
  const auto key = std::make_unique_for_overwrite<std::uint64_t[]>(n);
  std::uint64_t* kp = key.get();
  cell_keys(kp);
  const int bits = bit_width(K);
  const int dmax = std::clamp(bit_width(n) + 2, 8, 22);
  const int passes = (bits + dmax - 1) / dmax;
  const int d = (bits + passes - 1) / passes;
  const std::uint64_t buckets = std::uint64_t{1} << d;
  g.sort_buckets = buckets;
  {
    std::vector<std::uint32_t> a(n), b(n), fill(buckets + 1);
    std::iota(a.begin(), a.end(), 0u);
    for (int pass = 0; pass < passes; ++pass) {
      const int shift = pass * d;
      std::fill(fill.begin(), fill.end(), 0u);
      for (std::uint32_t q = 0; q < n; ++q) fill[((kp[a[q]] >> shift) & (buckets - 1)) + 1] += 1;
      for (std::uint64_t k = 0; k < buckets; ++k) fill[k + 1] += fill[k];
      for (std::uint32_t q = 0; q < n; ++q) b[fill[(kp[a[q]] >> shift) & (buckets - 1)]++] = a[q];
      a.swap(b);
    }
    g.items.swap(a);
  }
  // Occupied cells: the runs of equal keys.
  std::vector<std::uint64_t> ckey;  // [m] key of each occupied cell
  g.cell_start.clear();
  for (std::uint32_t q = 0; q < n; ++q) {
    const std::uint64_t k = kp[g.items[q]];
    if (ckey.empty() || ckey.back() != k) {
      ckey.push_back(k);
      g.cell_start.push_back(q);
    }
    g.cell_of[g.items[q]] = static_cast<std::uint32_t>(ckey.size() - 1);
  }
  const std::uint32_t m = static_cast<std::uint32_t>(ckey.size());
  g.cell_start.push_back(n);
  // Neighbour ranges: the cells of row cy + dy around cx are the keys [k + dy W - 1,
  // k + dy W + 2): the first occupied cells at or above both ends, by sweeps.
  g.nbr.resize(6 * static_cast<std::size_t>(m));
  for (int dy = -1; dy <= 1; ++dy) {
    std::uint32_t pa = 0, pb = 0;
    for (std::uint32_t c = 0; c < m; ++c) {
      const std::uint64_t base = dy < 0 ? ckey[c] - W : dy > 0 ? ckey[c] + W : ckey[c];
      const std::uint64_t ka = base - 1, kb = base + 2;
      while (pa < m && ckey[pa] < ka) ++pa;
      while (pb < m && ckey[pb] < kb) ++pb;
      g.nbr[6 * static_cast<std::size_t>(c) + 2 * (dy + 1)] = g.cell_start[pa];
      g.nbr[6 * static_cast<std::size_t>(c) + 2 * (dy + 1) + 1] = g.cell_start[pb];
    }
  }
}

// Writes at out[len..] every j > i within r_i + r_j + skin of disc i (cells in a fixed
// order) and advances len, without data-dependent branches in the inner loop (the j > i and
// distance tests would mispredict about half the time): every item is written, the cursor
// advances on a match. out only grows (no clearing of the tail).
inline void row_candidates(const ParticleStore& P, const Grid& g, double skin, std::uint32_t i,
                           std::vector<std::uint32_t>& out, std::size_t& len, std::uint64_t& tested) {
  const double xi = P.x_m[i], yi = P.y_m[i], ri = P.radius_m[i] + skin;
  // The item ranges [nb[2 r], nb[2 r + 1]) of cells cx - 1 .. cx + 1 in rows cy - 1, cy, cy + 1
  // (contiguous in the item list).
  std::uint32_t dense_nb[6];
  const std::uint32_t* nb;
  if (g.dense) {
    const std::uint32_t* cs = g.cell_start.data();
    const std::uint64_t k = g.cell_of[i], W = g.row;
    dense_nb[0] = cs[k - W - 1];
    dense_nb[1] = cs[k - W + 2];
    dense_nb[2] = cs[k - 1];
    dense_nb[3] = cs[k + 2];
    dense_nb[4] = cs[k + W - 1];
    dense_nb[5] = cs[k + W + 2];
    nb = dense_nb;
  } else {
    nb = g.nbr.data() + 6 * static_cast<std::size_t>(g.cell_of[i]);
  }
  const std::size_t room = (nb[1] - nb[0]) + (nb[3] - nb[2]) + (nb[5] - nb[4]);
  tested += room;
  if (out.size() < len + room) out.resize(2 * (len + room));
  std::uint32_t* w = out.data() + len;
  std::size_t k = 0;
  const double* __restrict x = P.x_m.data();
  const double* __restrict y = P.y_m.data();
  const double* __restrict r = P.radius_m.data();
  for (int row = 0; row < 3; ++row) {
    const std::uint32_t k0 = nb[2 * row], k1 = nb[2 * row + 1];
    for (std::uint32_t q = k0; q < k1; ++q) {
      const std::uint32_t j = g.items[q];
      const double dx = x[j] - xi, dy = y[j] - yi, rr = ri + r[j];
      w[k] = j;
      k += static_cast<std::size_t>((j > i) & (dx * dx + dy * dy < rr * rr));
    }
  }
  len += k;
}

// Sorts a short row of indices (insertion sort: rows hold a handful of entries).
inline void sort_row(std::uint32_t* a, std::uint32_t len) {
  for (std::uint32_t k = 1; k < len; ++k) {
    const std::uint32_t v = a[k];
    std::uint32_t m = k;
    while (m > 0 && a[m - 1] > v) {
      a[m] = a[m - 1];
      --m;
    }
    a[m] = v;
  }
}

// Row offsets of the list sorted by i: row_start[p] = first contact with i >= p.
void row_offsets(const std::vector<std::uint32_t>& ci, std::uint32_t n, std::vector<std::uint32_t>& row_start) {
  row_start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::uint32_t c : ci) row_start[c + 1] += 1;
  for (std::uint32_t p = 0; p < n; ++p) row_start[p + 1] += row_start[p];
}

void release(std::vector<double>& v) { std::vector<double>().swap(v); }
void release(std::vector<std::uint32_t>& v) { std::vector<std::uint32_t>().swap(v); }

// v sized to `size` for overwriting (its old values are dead): kept in place while it fits
// (std::vector::resize then keeps the capacity), else reallocated with 1/16 headroom.
template <class T>
void size_dead(std::vector<T>& v, std::size_t size) {
  if (size > v.capacity()) {
    std::vector<T>().swap(v);
    v.reserve(size + size / 16 + 16);
  }
  v.resize(size);
}

// Sizes a derived per-contact array whose values the next force pass overwrites: kept in
// place while it fits, else freed first and reallocated with 1/16 headroom (not the 2x of
// vector growth: these arrays are a large share of the memory of a big scene), and shrunk
// the same way if the list has become much shorter.
void resize_derived(std::vector<double>& v, std::size_t size) {
  const std::size_t cap = v.capacity();
  if (size <= cap && cap <= size + size / 4 + 64) {
    v.resize(size);
    return;
  }
  release(v);
  v.reserve(size + size / 16 + 16);
  v.resize(size);
}

// Disc-wall candidates: discs within radius + skin of a wall, sorted by (disc, wall): each
// block of discs collects its own, concatenated in block order. Also sets the skin
// reference positions (same blocks).
void build_wall_candidates_and_refs(State& s, int threads) {
  WallContactStore& W = s.wall_contacts;
  W.particle.clear();
  W.wall.clear();
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  const DiscCut db = disc_blocks(s, threads);
  std::vector<detail::WallGeom> geom;
  for (const WallState& w : s.walls) geom.push_back(detail::wall_geom(w));
  const std::uint32_t nwall = static_cast<std::uint32_t>(geom.size());
  const double skin = s.neighbour.skin_m;
  s.neighbour.x_ref_m.resize(n);
  s.neighbour.y_ref_m.resize(n);
  double* xr = s.neighbour.x_ref_m.data();
  double* yr = s.neighbour.y_ref_m.data();
  std::vector<std::vector<std::uint32_t>> part(db.nb);  // (disc, wall) pairs of each block
  detail::parallel_blocks(db.nb, [&](std::uint32_t b) {
    std::vector<std::uint32_t>& out = part[b];
    for (std::uint32_t p = db.lo(b); p < db.lo(b + 1); ++p) {
      xr[p] = P.x_m[p];
      yr[p] = P.y_m[p];
      for (std::uint32_t w = 0; w < nwall; ++w) {
        double dx = 0.0, dy = 0.0;
        if (detail::wall_gap(geom[w], P.x_m[p], P.y_m[p], P.radius_m[p], dx, dy) < skin) {
          out.push_back(p);
          out.push_back(w);
        }
      }
    }
  });
  for (const std::vector<std::uint32_t>& v : part) {
    for (std::size_t k = 0; k < v.size(); k += 2) {
      W.particle.push_back(v[k]);
      W.wall.push_back(v[k + 1]);
    }
  }
}

}  // namespace

void rebuild_adjacency(State& s) {
  ContactStore& C = s.contacts;
  const std::uint32_t n = s.particles.size();
  if (C.i.size() >= std::numeric_limits<std::uint32_t>::max()) throw std::length_error("too many contacts (>= 2^32)");
  row_offsets(C.i, n, C.row_start);
}

void permute_particles(State& s, const std::vector<std::uint32_t>& new_to_old) {
  ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (new_to_old.size() != n) throw std::invalid_argument("permute_particles: permutation size mismatch");
  // Every per-disc array (those of left-out components are empty and stay so).
  detail::for_each_disc_array(s, [&](const char*, auto& v) {
    if (v.empty()) return;
    std::remove_reference_t<decltype(v)> t(n);
    for (std::uint32_t k = 0; k < n; ++k) t[k] = v[new_to_old[k]];
    v.swap(t);
  });
  std::vector<std::uint32_t> old_to_new(n);
  for (std::uint32_t k = 0; k < n; ++k) old_to_new[new_to_old[k]] = k;

  // Contacts: remap, keep i < j (swapping the ends leaves fs unchanged: n and t both flip),
  // then re-sort by (i, j): counting sort by i, insertion sort by j within each row.
  ContactStore& C = s.contacts;
  const std::uint32_t nc = C.size();
  for (std::uint32_t c = 0; c < nc; ++c) {
    std::uint32_t a = old_to_new[C.i[c]], b = old_to_new[C.j[c]];
    if (a > b) std::swap(a, b);
    C.i[c] = a;
    C.j[c] = b;
  }
  std::vector<std::uint32_t> start;
  row_offsets(C.i, n, start);
  std::vector<std::uint32_t> order(nc);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t c = 0; c < nc; ++c) order[fill[C.i[c]]++] = c;
  }
  for (std::uint32_t p = 0; p < n; ++p) {  // by j within the row
    std::uint32_t* a = order.data() + start[p];
    const std::uint32_t len = start[p + 1] - start[p];
    for (std::uint32_t k = 1; k < len; ++k) {
      const std::uint32_t v = a[k];
      std::uint32_t m = k;
      while (m > 0 && C.j[a[m - 1]] > C.j[v]) {
        a[m] = a[m - 1];
        --m;
      }
      a[m] = v;
    }
  }
  auto apply_c32 = [&](std::vector<std::uint32_t>& v) {
    std::vector<std::uint32_t> t(nc);
    for (std::uint32_t k = 0; k < nc; ++k) t[k] = v[order[k]];
    v.swap(t);
  };
  auto apply_cd = [&](std::vector<double>& v) {
    if (v.empty()) return;
    std::vector<double> t(nc);
    for (std::uint32_t k = 0; k < nc; ++k) t[k] = v[order[k]];
    v.swap(t);
  };
  apply_c32(C.i);
  apply_c32(C.j);
  apply_cd(C.fs_N);
  apply_cd(C.c_mu_N_per_m);
  apply_cd(C.fn_N);
  apply_cd(C.fx_N);
  apply_cd(C.fy_N);
  if (!C.bond.empty()) {
    std::vector<std::uint8_t> t(nc);
    for (std::uint32_t k = 0; k < nc; ++k) t[k] = C.bond[order[k]];
    C.bond.swap(t);
  }
  // Disc-wall candidates: remap, restore the (disc, wall) order.
  WallContactStore& W = s.wall_contacts;
  for (std::uint32_t& p : W.particle) p = old_to_new[p];
  std::vector<std::uint32_t> wo(W.size());
  std::iota(wo.begin(), wo.end(), 0u);
  std::sort(wo.begin(), wo.end(), [&](std::uint32_t a, std::uint32_t b) {
    return W.particle[a] != W.particle[b] ? W.particle[a] < W.particle[b] : W.wall[a] < W.wall[b];
  });
  {
    std::vector<std::uint32_t> pp(W.size()), ww(W.size());
    for (std::size_t k = 0; k < wo.size(); ++k) {
      pp[k] = W.particle[wo[k]];
      ww[k] = W.wall[wo[k]];
    }
    W.particle.swap(pp);
    W.wall.swap(ww);
  }
  rebuild_adjacency(s);
}

bool needs_rebuild(const State& s) {
  if (s.neighbour.rebuild_requested) return true;
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (s.neighbour.x_ref_m.size() != n) return true;
  double d2max = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    const double dx = P.x_m[p] - s.neighbour.x_ref_m[p], dy = P.y_m[p] - s.neighbour.y_ref_m[p];
    d2max = std::max(d2max, dx * dx + dy * dy);
  }
  double wmax = 0.0;
  for (const WallState& w : s.walls) {
    wmax = std::max(wmax, std::hypot(w.p0_m.x - w.ref_p0_m.x, w.p0_m.y - w.ref_p0_m.y));
  }
  const double dmax = std::sqrt(d2max);
  const double skin = s.neighbour.skin_m;
  return 2.0 * dmax > skin || dmax + wmax > skin;
}

RebuildStats rebuild_neighbours(const Scene& scene, State& s, Resort resort) {
  const std::uint32_t n = s.particles.size();
  const bool due = scene.neighbour.resort_every_rebuilds > 0 &&
                   s.neighbour.rebuilds_since_resort + 1 >= scene.neighbour.resort_every_rebuilds;
  const bool do_resort = resort == Resort::now || (resort == Resort::when_due && due);
  ContactStore& C = s.contacts;
  const bool bonds = scene.bonds.has_value();
  if (bonds && (C.bond.size() != C.size() || C.c_mu_N_per_m.size() != C.size())) {
    throw std::logic_error("rebuild_neighbours: bond arrays not allocated for a scene with bonds");
  }

  Grid g;
  build_grid(s, g, scene.threads);
  if (do_resort && n > 0) {
    permute_particles(s, g.items);  // cell order; contacts remapped and re-sorted
    build_grid(s, g, scene.threads);
    s.neighbour.rebuilds_since_resort = 0;
  } else {
    s.neighbour.rebuilds_since_resort += 1;
  }
  row_offsets(C.i, n, C.row_start);  // the old list's rows (it may have been edited)

  // Candidate rows in ONE scan: the discs are cut into nb contiguous blocks (the step's
  // cut); each block collects its rows (sorted by j) into its own buffer. Rows are
  // independent of the blocking, so everything downstream is independent of the thread
  // count and of the cut.
  const ParticleStore& P = s.particles;
  const double skin = s.neighbour.skin_m;
  [[maybe_unused]] const int nt = threads_for(scene.threads, static_cast<long>(n), 1024);
  const std::uint32_t nb = static_cast<std::uint32_t>(nt);
  const DiscCut cut{&s.split.cut, n, nb};  // block b: discs [cut.lo(b), cut.lo(b + 1))
  std::vector<std::vector<std::uint32_t>> cand(nb);
  std::vector<std::uint32_t> cand_count(n);  // candidates of row i
  std::vector<std::uint64_t> tested(nb, 0);  // distance tests of each block
  const double per_disc = n > 0 ? 1.25 * static_cast<double>(C.size()) / n + 0.5 : 2.0;
  detail::parallel_blocks(nb, [&](std::uint32_t b) {
    const std::uint32_t lo = cut.lo(b), hi = cut.lo(b + 1);
    std::vector<std::uint32_t>& v = cand[b];
    v.resize(static_cast<std::size_t>(per_disc * (hi - lo)) + 256);
    std::size_t len = 0;
    std::uint64_t tb = 0;
    for (std::uint32_t i = lo; i < hi; ++i) {
      const std::size_t s0 = len;
      row_candidates(P, g, skin, i, v, len, tb);
      cand_count[i] = static_cast<std::uint32_t>(len - s0);
      sort_row(v.data() + s0, static_cast<std::uint32_t>(len - s0));
    }
    v.resize(len);
    tested[b] = tb;
  });
  RebuildStats stats;
  stats.cell_size_m = 1.0 / g.inv_h;
  stats.grid_cells = g.dense ? g.cell_start.size() - 1 : g.nbr.size() / 6;
  stats.sort_buckets = g.sort_buckets;
  for (std::uint64_t t : tested) stats.pairs_tested += t;
  release(g.cell_of);
  release(g.items);
  release(g.cell_start);
  release(g.nbr);

  // Merge row by row with the old list (sorted by (i, j)): the union of the candidates and
  // the old pairs ever bonded (intact or broken: a broken bond stays on record, so that
  // bond_contacts() never heals it); history (fs, bond, cohesion) copied for pairs in both.
  const std::vector<std::uint32_t>& orow = C.row_start;
  auto merge_row = [&](std::uint32_t i, const std::uint32_t* cj_row, std::uint32_t nrow, auto&& emit) {
    std::uint32_t a = 0;
    std::uint32_t o = orow[i];
    const std::uint32_t oe = orow[i + 1];
    while (a < nrow || o < oe) {
      const std::uint32_t ja = a < nrow ? cj_row[a] : std::numeric_limits<std::uint32_t>::max();
      const std::uint32_t jo = o < oe ? C.j[o] : std::numeric_limits<std::uint32_t>::max();
      if (ja < jo) {
        emit(ja, std::numeric_limits<std::uint32_t>::max());
        ++a;
      } else if (jo < ja) {
        if (bonds && C.bond[o] != kNever) emit(jo, o);
        ++o;
      } else {
        emit(ja, o);
        ++a;
        ++o;
      }
    }
  };
  // New row lengths: without bonds a row is exactly its candidates (old pairs that are no
  // longer candidates are dropped), so only a scene with bonds runs the merge to count.
  std::vector<std::uint32_t> new_start(static_cast<std::size_t>(n) + 1, 0);
  if (bonds) {
    detail::parallel_blocks(nb, [&](std::uint32_t b) {
      const std::uint32_t* row = cand[b].data();
      for (std::uint32_t i = cut.lo(b); i < cut.lo(b + 1); ++i) {
        std::uint32_t cnt = 0;
        merge_row(i, row, cand_count[i], [&](std::uint32_t, std::uint32_t) { ++cnt; });
        new_start[i + 1] = cnt;
        row += cand_count[i];
      }
    });
  } else {
    for (std::uint32_t p = 0; p < n; ++p) new_start[p + 1] = cand_count[p];
  }
  for (std::uint32_t p = 0; p < n; ++p) new_start[p + 1] += new_start[p];
  const std::uint32_t nc = new_start[n];
  // The merge reads the old list through orow (its row offsets) and old j, fs, bond,
  // cohesion, never old i: the new i is written over the old i's buffer. The new fs and
  // cohesion go into the buffers of the derived fn_N / fx_N (dead until the next force
  // pass), and the old fs and cohesion buffers then become fn_N / fx_N. Fewer fresh arrays
  // to allocate (and page in: a fault per 4 KiB) per rebuild.
  std::vector<std::uint32_t> ni, nj(nc);
  ni.swap(C.i);
  size_dead(ni, nc);
  std::vector<double> nfs, ncoh;
  nfs.swap(C.fn_N);
  size_dead(nfs, nc);
  std::vector<std::uint8_t> nbond(bonds ? nc : 0);
  if (bonds) {
    ncoh.swap(C.fx_N);
    size_dead(ncoh, nc);
  }
  detail::parallel_blocks(nb, [&](std::uint32_t b) {
    const std::uint32_t* row = cand[b].data();
    for (std::uint32_t i = cut.lo(b); i < cut.lo(b + 1); ++i) {
      std::uint32_t k = new_start[i];
      merge_row(i, row, cand_count[i], [&](std::uint32_t j, std::uint32_t o) {
        ni[k] = i;
        nj[k] = j;
        if (o != std::numeric_limits<std::uint32_t>::max()) {
          nfs[k] = C.fs_N[o];
          if (bonds) {
            nbond[k] = C.bond[o];
            ncoh[k] = C.c_mu_N_per_m[o];
          }
        } else {
          nfs[k] = 0.0;
          if (bonds) {
            nbond[k] = 0;
            ncoh[k] = 0.0;
          }
        }
        ++k;
      });
      row += cand_count[i];
    }
  });
  std::vector<std::vector<std::uint32_t>>().swap(cand);
  release(cand_count);
  C.i.swap(ni);
  C.j.swap(nj);
  C.fs_N.swap(nfs);
  C.fn_N.swap(nfs);  // the old fs buffer
  C.bond.swap(nbond);
  if (bonds) {
    C.c_mu_N_per_m.swap(ncoh);
    C.fx_N.swap(ncoh);  // the old cohesion buffer
  }
  release(ni);
  release(nj);
  release(nfs);
  std::vector<std::uint8_t>().swap(nbond);
  release(ncoh);
  release(new_start);
  rebuild_adjacency(s);
  // Derived per-contact forces: sized only (capacity kept across rebuilds while it fits, no
  // clearing); their values are unspecified until the next force pass, which writes every entry.
  resize_derived(C.fn_N, nc);
  resize_derived(C.fx_N, nc);
  resize_derived(C.fy_N, nc);

  build_wall_candidates_and_refs(s, scene.threads);
  for (WallState& w : s.walls) w.ref_p0_m = w.p0_m;
  s.neighbour.rebuilds += 1;
  s.neighbour.rebuild_requested = false;
  return stats;
}

}  // namespace demla::dem

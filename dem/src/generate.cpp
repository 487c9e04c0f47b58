// The initial discs: random placement (radii drawn uniform in [r_min, r_max], placed largest
// first by random sequential addition without overlap, overlap tests over a cell grid), the
// initial-state checks and the memory estimate of a generation. Nothing here steps.
#include "demla/dem/generate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace demla::dem {

namespace {

// Uniform deviate in [0, 1) from the top 53 bits (portable, unlike std:: distributions).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("scene field '" + field + "': " + what);
}

// Mean area of a disc with radius uniform in [a, b]: pi (a^2 + a b + b^2) / 3.
double mean_disc_area(double a, double b) { return std::numbers::pi * (a * a + a * b + b * b) / 3.0; }

double box_area(const Box& b) { return (b.x_max_m - b.x_min_m) * (b.y_max_m - b.y_min_m); }

// Physical memory of this machine, bytes; 0 = unknown (then nothing is refused).
double physical_memory_bytes() {
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return static_cast<double>(pages) * static_cast<double>(page);
#endif
  return 0.0;
}

std::string bytes_text(double b) {
  std::ostringstream os;
  os.precision(3);
  const double v = b >= 1e9 ? b / 1e9 : b / 1e6;
  if (v >= 100.0) {
    os << std::llround(v);
  } else {
    os << v;
  }
  os << (b >= 1e9 ? " GB" : " MB");
  return os.str();
}

}  // namespace

double porosity(const std::vector<double>& radius_m, const Box& box) {
  double solid = 0.0;
  for (double r : radius_m) solid += std::numbers::pi * r * r;
  return 1.0 - solid / box_area(box);
}

// --- memory estimate ---------------------------------------------------------------------

double generation_disc_estimate(const Generation& g) {
  if (g.count) return static_cast<double>(*g.count);
  if (g.porosity) return (1.0 - *g.porosity) * box_area(g.box) / mean_disc_area(g.r_min_m, g.r_max_m);
  return 0.0;
}

double generation_memory_bytes(const Generation& g) { return generation_disc_estimate(g) * kGenerationBytesPerDisc; }

void check_generation_memory(const Generation& g) {
  const double need = generation_memory_bytes(g);
  const double have = physical_memory_bytes();
  if (!(have > 0.0) || need <= have) return;
  std::ostringstream os;
  os.precision(4);
  os << (g.count ? "" : "implies about ") << generation_disc_estimate(g) << " discs, which would need about "
     << bytes_text(need) << " (" << kGenerationBytesPerDisc << " bytes per disc), more than this machine's "
     << bytes_text(have) << " of memory";
  fail(g.count ? "particles.generate.count" : "particles.generate.porosity", os.str());
}

// --- random placement --------------------------------------------------------------------

Discs place_discs(const Generation& g) {
  // The spec is checked by validate(Scene); repeat the few checks this needs on its own.
  if (!(g.r_min_m > 0.0) || !(g.r_max_m >= g.r_min_m)) {
    fail("particles.generate.r_max_m", "radii must satisfy 0 < r_min_m <= r_max_m");
  }
  if (!(g.box.x_max_m > g.box.x_min_m) || !(g.box.y_max_m > g.box.y_min_m)) fail("particles.generate.box", "empty box");
  if (g.count.has_value() == g.porosity.has_value()) fail("particles.generate", "give exactly one of count and porosity");
  check_generation_memory(g);
  std::mt19937_64 rng(g.seed);
  const double area = box_area(g.box);

  // 1. Radii, in draw order.
  std::vector<double> radius;
  if (g.count) {
    radius.resize(*g.count);
    for (double& r : radius) r = g.r_min_m + (g.r_max_m - g.r_min_m) * uniform01(rng);
  } else {
    const double target = (1.0 - *g.porosity) * area;
    double solid = 0.0;
    while (solid < target) {
      const double r = g.r_min_m + (g.r_max_m - g.r_min_m) * uniform01(rng);
      radius.push_back(r);
      solid += std::numbers::pi * r * r;
      if (radius.size() > (1u << 31)) fail("particles.generate.porosity", "too many discs (must be < 2^31)");
    }
  }
  const std::size_t n = radius.size();
  const bool expansion = g.method == GenerationMethod::expansion;
  const double f = expansion ? g.expansion_factor : 1.0;

  // 2. Placement order: largest first (ties by draw index), which raises the reachable density.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return radius[a] > radius[b]; });

  // 3. Cell grid: cells at least one placement diameter wide (3 x 3 cells hold every disc a
  // new one can touch), and no more cells than discs (a large box with few discs).
  const double x0 = g.box.x_min_m, y0 = g.box.y_min_m;
  const double bw = g.box.x_max_m - x0, bh = g.box.y_max_m - y0;
  const double cell = std::max(2.0 * f * g.r_max_m, std::sqrt(area / static_cast<double>(std::max<std::size_t>(n, 1))));
  const auto nx = static_cast<std::uint32_t>(std::max(1.0, std::floor(bw / cell)));
  const auto ny = static_cast<std::uint32_t>(std::max(1.0, std::floor(bh / cell)));
  const double hx = bw / nx, hy = bh / ny;  // >= cell
  std::vector<std::int32_t> head(static_cast<std::size_t>(nx) * ny, -1);
  std::vector<std::int32_t> next;
  next.reserve(n);
  Discs out;
  out.x_m.reserve(n);
  out.y_m.reserve(n);
  out.radius_m.reserve(n);
  double placed_solid = 0.0;

  for (std::size_t k = 0; k < n; ++k) {
    const double r = radius[order[k]];
    const double rp = f * r;
    const double wx = bw - 2.0 * rp, wy = bh - 2.0 * rp;
    bool ok = false;
    double px = 0.0, py = 0.0;
    for (std::size_t attempt = 0; attempt < g.max_attempts_per_disc && !ok; ++attempt) {
      px = x0 + rp + wx * uniform01(rng);
      py = y0 + rp + wy * uniform01(rng);
      const auto cx = std::min(nx - 1, static_cast<std::uint32_t>((px - x0) / hx));
      const auto cy = std::min(ny - 1, static_cast<std::uint32_t>((py - y0) / hy));
      ok = true;
      for (std::uint32_t yy = cy > 0 ? cy - 1 : 0; yy <= std::min(cy + 1, ny - 1) && ok; ++yy) {
        for (std::uint32_t xx = cx > 0 ? cx - 1 : 0; xx <= std::min(cx + 1, nx - 1) && ok; ++xx) {
          for (std::int32_t q = head[yy * nx + xx]; q >= 0; q = next[static_cast<std::size_t>(q)]) {
            const double dx = out.x_m[static_cast<std::size_t>(q)] - px, dy = out.y_m[static_cast<std::size_t>(q)] - py;
            const double rr = out.radius_m[static_cast<std::size_t>(q)] + rp;
            if (dx * dx + dy * dy < rr * rr) {
              ok = false;
              break;
            }
          }
        }
      }
    }
    if (!ok) {
      // Say what failed in the terms of the method in use, naming the key to change.
      std::ostringstream os;
      os.precision(4);
      os << "disc " << k + 1 << " of " << n << " (placement radius " << rp << " m) could not be placed without overlap in "
         << g.max_attempts_per_disc << " attempts, at a placed solid fraction of " << placed_solid / area;
      if (expansion) {
        os << ": the placement radii (expansion_factor " << f << " x the drawn radii) are too dense for random "
           << "placement (their solid fraction would reach " << (1.0 - porosity(radius, g.box)) * f * f
           << "); lower particles.generate.expansion_factor or raise max_attempts_per_disc";
        fail("particles.generate.expansion_factor", os.str());
      }
      os << ": too dense for random placement (target solid fraction " << 1.0 - porosity(radius, g.box) << "); "
         << (g.count ? "lower the count" : "raise the porosity") << ", raise max_attempts_per_disc, or use "
         << "method = \"expansion\" (placement at reduced radii, then staged growth)";
      fail(g.count ? "particles.generate.count" : "particles.generate.porosity", os.str());
    }
    const auto cx = std::min(nx - 1, static_cast<std::uint32_t>((px - x0) / hx));
    const auto cy = std::min(ny - 1, static_cast<std::uint32_t>((py - y0) / hy));
    const std::size_t c = static_cast<std::size_t>(cy) * nx + cx;
    next.push_back(head[c]);
    head[c] = static_cast<std::int32_t>(out.x_m.size());
    out.x_m.push_back(px);
    out.y_m.push_back(py);
    out.radius_m.push_back(rp);
    placed_solid += std::numbers::pi * rp * rp;
  }
  return out;
}

// --- the initial discs --------------------------------------------------------------------

Discs initial_discs(const Scene& scene) {
  if (!scene.particles.generate) {
    return Discs{scene.particles.x_m, scene.particles.y_m, scene.particles.radius_m};
  }
  if (scene.particles.generate->method == GenerationMethod::expansion) {
    fail("particles.generate.method",
         "the expansion grows the discs by running the engine, which make_state does not do: make them first "
         "(demla/experiments/expansion.hpp: make_initial_state(scene), or expand_discs(scene) then "
         "make_state(scene, discs))");
  }
  return place_discs(*scene.particles.generate);
}

// --- initial-state checks ----------------------------------------------------------------

void check_initial_discs(const Scene& scene, const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<double>& r, const std::string& field) {
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n || r.size() != n) return;  // validate() reports lengths
  const double limit = scene.guards.max_overlap_over_diameter;
  constexpr std::size_t kListed = 5;  // problems spelled out; the rest are counted
  std::size_t problems = 0;
  std::ostringstream list;
  list.precision(6);
  auto add = [&]() -> std::ostringstream* {
    ++problems;
    if (problems > kListed) return nullptr;
    if (problems > 1) list << "; ";
    return &list;
  };

  // Disc pairs over a sorted cell list: cells 2 r_max wide (an overlapping pair lies in
  // neighbouring cells), keyed (row, column) and sorted, so far-flung discs cost nothing.
  double rmax = 0.0, xmin = std::numeric_limits<double>::infinity(), ymin = xmin;
  for (std::size_t p = 0; p < n; ++p) {
    rmax = std::max(rmax, r[p]);
    xmin = std::min(xmin, x[p]);
    ymin = std::min(ymin, y[p]);
  }
  const double h = 2.0 * rmax;
  constexpr double kMaxCell = 2147483647.0;  // 2^31 - 1: column +- 1 stays in 32 bits
  auto cell_of = [&](double v, double v0) {
    return static_cast<std::uint64_t>(std::min(kMaxCell, std::floor((v - v0) / h)));
  };
  std::vector<std::uint64_t> key(n);
  for (std::size_t p = 0; p < n; ++p) key[p] = (cell_of(y[p], ymin) << 32) | cell_of(x[p], xmin);
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key[a] != key[b] ? key[a] < key[b] : a < b;
  });
  std::vector<std::uint64_t> sorted(n);
  for (std::size_t k = 0; k < n; ++k) sorted[k] = key[order[k]];
  for (std::uint32_t p = 0; p < n; ++p) {
    const std::uint64_t row = key[p] >> 32, col = key[p] & 0xffffffffu;
    for (std::uint64_t rr = row > 0 ? row - 1 : 0; rr <= row + 1; ++rr) {
      const std::uint64_t lo = (rr << 32) | (col > 0 ? col - 1 : 0), hi = (rr << 32) | (col + 1);
      for (auto it = std::lower_bound(sorted.begin(), sorted.end(), lo); it != sorted.end() && *it <= hi; ++it) {
        const std::uint32_t q = order[static_cast<std::size_t>(it - sorted.begin())];
        if (q <= p) continue;  // each pair once
        const double dx = x[q] - x[p], dy = y[q] - y[p];
        const double d = std::hypot(dx, dy);
        const double sum = r[p] + r[q];
        if (d >= sum) continue;
        const double dmin = 2.0 * std::min(r[p], r[q]);
        if (d <= 1e-9 * sum) {
          if (auto* os = add()) {
            *os << "discs " << p << " and " << q << " have coincident centres at (" << x[p] << ", " << y[p]
                << ") m (the contact direction is undefined)";
          }
        } else if (sum - d > limit * dmin) {
          if (auto* os = add()) {
            *os << "discs " << p << " and " << q << " overlap by " << (sum - d) / dmin
                << " of the smaller diameter, above guards.max_overlap_over_diameter = " << limit;
          }
        }
      }
    }
  }

  // Discs outside a guard domain the scene gives (the run would stop at once on left_domain).
  if (scene.guards.domain) {
    const Box& b = *scene.guards.domain;
    for (std::size_t p = 0; p < n; ++p) {
      if (x[p] < b.x_min_m || x[p] > b.x_max_m || y[p] < b.y_min_m || y[p] > b.y_max_m) {
        if (auto* os = add()) {
          *os << "disc " << p << " at (" << x[p] << ", " << y[p] << ") m is outside guards.domain [" << b.x_min_m << ", "
              << b.x_max_m << "] x [" << b.y_min_m << ", " << b.y_max_m << "] m";
        }
      }
    }
  }

  // Discs against walls: centred on one, behind one, or overlapping one beyond the limit.
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    const double ex = wall.p1_m.x - wall.p0_m.x, ey = wall.p1_m.y - wall.p0_m.y;
    const double len = std::hypot(ex, ey);
    if (!(len > 0.0)) continue;  // validate() refuses it
    const double ux = ex / len, uy = ey / len;
    const double nx = wall.particles_on_left ? -uy : uy, ny = wall.particles_on_left ? ux : -ux;  // inward
    const std::string wname = "wall " + std::to_string(w) + (wall.name.empty() ? std::string() : " ('" + wall.name + "')");
    for (std::size_t p = 0; p < n; ++p) {
      const double rx = x[p] - wall.p0_m.x, ry = y[p] - wall.p0_m.y;
      const double s = rx * ux + ry * uy;
      const double tol = 1e-9 * r[p];
      double dist = 0.0;  // centre to the segment, signed (negative = behind) inside its extent
      bool inside = false;
      if (s >= 0.0 && s <= len) {
        dist = rx * nx + ry * ny;
        inside = true;
      } else {
        const double qx = s < 0.0 ? wall.p0_m.x : wall.p1_m.x, qy = s < 0.0 ? wall.p0_m.y : wall.p1_m.y;
        dist = std::hypot(x[p] - qx, y[p] - qy);
      }
      if (std::abs(dist) <= tol) {
        if (auto* os = add()) {
          *os << "disc " << p << " at (" << x[p] << ", " << y[p] << ") m is centred on " << wname
              << (inside ? "" : " (at its end)");
        }
      } else if (dist < 0.0) {
        if (auto* os = add()) {
          *os << "disc " << p << " at (" << x[p] << ", " << y[p] << ") m is centred behind " << wname << ", "
              << -dist << " m on the side without particles (particles_on_left = "
              << (wall.particles_on_left ? "true" : "false") << ")";
        }
      } else if (r[p] - dist > limit * 2.0 * r[p]) {
        if (auto* os = add()) {
          *os << "disc " << p << " overlaps " << wname << " by " << (r[p] - dist) / (2.0 * r[p])
              << " of its diameter, above guards.max_overlap_over_diameter = " << limit;
        }
      }
    }
  }
  if (problems == 0) return;
  std::ostringstream os;
  os << "the initial discs cannot start a run (" << problems << (problems == 1 ? " problem" : " problems")
     << "; disc ids are indices into the discs): " << list.str();
  if (problems > kListed) os << "; and " << problems - kListed << " more";
  fail(field, os.str());
}

}  // namespace demla::dem

// Random disc generation: radii drawn uniform in [r_min, r_max]; placed largest first by
// random sequential addition without overlap, overlap tests over a cell grid (cell side =
// largest placement diameter, so only the 3 x 3 neighbouring cells are searched).
#include "demla/dem/generate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace demla::dem {

namespace {

// Uniform deviate in [0, 1) from the top 53 bits (portable, unlike std:: distributions).
inline double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

double porosity(const std::vector<double>& radius_m, const Box& box) {
  double solid = 0.0;
  for (double r : radius_m) solid += std::numbers::pi * r * r;
  return 1.0 - solid / ((box.x_max_m - box.x_min_m) * (box.y_max_m - box.y_min_m));
}

Discs generate_discs(const Generation& g) {
  // The spec is checked by validate(Scene); repeat the few checks this needs on its own.
  if (!(g.r_min_m > 0.0) || !(g.r_max_m >= g.r_min_m)) {
    throw std::invalid_argument("scene field 'particles.generate.r_max_m': radii must satisfy 0 < r_min_m <= r_max_m");
  }
  if (!(g.box.x_max_m > g.box.x_min_m) || !(g.box.y_max_m > g.box.y_min_m)) {
    throw std::invalid_argument("scene field 'particles.generate.box': empty box");
  }
  if (g.count.has_value() == g.porosity.has_value()) {
    throw std::invalid_argument("scene field 'particles.generate': give exactly one of count and porosity");
  }
  std::mt19937_64 rng(g.seed);
  const double area = (g.box.x_max_m - g.box.x_min_m) * (g.box.y_max_m - g.box.y_min_m);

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
      if (radius.size() > (1u << 31)) throw std::invalid_argument("scene field 'particles.generate.porosity': too many discs");
    }
  }
  const std::size_t n = radius.size();
  const double f = g.method == GenerationMethod::expansion ? g.expansion_factor : 1.0;

  // 2. Placement order: largest first (ties by draw index), which raises the reachable density.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return radius[a] > radius[b]; });

  const double rp_max = f * g.r_max_m;
  const double h = 2.0 * rp_max;
  const double x0 = g.box.x_min_m, y0 = g.box.y_min_m;
  const auto nx = static_cast<std::uint32_t>(std::max(1.0, std::floor((g.box.x_max_m - x0) / h)));
  const auto ny = static_cast<std::uint32_t>(std::max(1.0, std::floor((g.box.y_max_m - y0) / h)));
  const double hx = (g.box.x_max_m - x0) / nx, hy = (g.box.y_max_m - y0) / ny;  // >= h
  std::vector<std::int32_t> head(static_cast<std::size_t>(nx) * ny, -1);
  std::vector<std::int32_t> next;
  next.reserve(n);
  Discs out;
  out.x_m.reserve(n);
  out.y_m.reserve(n);
  out.radius_m.reserve(n);
  std::vector<double> placed_r;  // placement radii
  placed_r.reserve(n);

  for (std::size_t k = 0; k < n; ++k) {
    const double r = radius[order[k]];
    const double rp = f * r;
    const double wx = g.box.x_max_m - g.box.x_min_m - 2.0 * rp, wy = g.box.y_max_m - g.box.y_min_m - 2.0 * rp;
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
            const double rr = placed_r[static_cast<std::size_t>(q)] + rp;
            if (dx * dx + dy * dy < rr * rr) {
              ok = false;
              break;
            }
          }
        }
      }
    }
    if (!ok) {
      std::ostringstream os;
      os << "particle generation failed: disc " << k + 1 << " of " << n << " (radius " << r
         << " m) could not be placed without overlap in " << g.max_attempts_per_disc
         << " attempts (solid fraction too high for random placement; lower the count, raise the porosity or "
            "use method = expansion)";
      throw std::runtime_error(os.str());
    }
    const auto cx = std::min(nx - 1, static_cast<std::uint32_t>((px - x0) / hx));
    const auto cy = std::min(ny - 1, static_cast<std::uint32_t>((py - y0) / hy));
    const std::size_t cell = static_cast<std::size_t>(cy) * nx + cx;
    next.push_back(head[cell]);
    head[cell] = static_cast<std::int32_t>(out.x_m.size());
    out.x_m.push_back(px);
    out.y_m.push_back(py);
    out.radius_m.push_back(r);  // the grown radius (== placement radius unless expansion)
    placed_r.push_back(rp);
  }
  return out;
}

}  // namespace demla::dem

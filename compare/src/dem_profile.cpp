// The DEM cliff's surface as a limit-analysis profile, the LA bound on it, and the log spiral
// fitted to an onset's velocity field (dem_profile.hpp).
#include "demla/compare/dem_profile.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

namespace demla::compare {

namespace {

using la::Vec2;

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// Per disc: counts as material under the rule (header comment, 1).
std::vector<std::uint8_t> material_mask(const dem::State& s, SurfaceMaterial m) {
  const std::uint32_t n = s.particles.size();
  const dem::ContactStore& C = s.contacts;
  if (m == SurfaceMaterial::all || C.bond.empty()) return std::vector<std::uint8_t>(n, 1);
  std::vector<std::uint8_t> out(n, 0);
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] == static_cast<std::uint8_t>(dem::BondState::intact)) out[C.i[c]] = out[C.j[c]] = 1;
  }
  return out;
}

// Douglas-Peucker: the indices kept of pts[first..last] (both ends kept), iteratively.
std::vector<Vec2> simplify(const std::vector<Vec2>& pts, double tol) {
  if (pts.size() <= 2 || !(tol > 0.0)) return pts;
  std::vector<std::uint8_t> keep(pts.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, pts.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Vec2 d = pts[b] - pts[a];
    const double len = d.norm();
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec2 e = pts[i] - pts[a];
      const double dist = len > 0.0 ? std::abs(la::cross(d, e)) / len : e.norm();
      if (dist > worst) worst = dist, at = i;
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (keep[i]) out.push_back(pts[i]);
  }
  return out;
}

// The room the LA search needs behind the crest (H units), as la::run_failure_sequence.
double top_room_over_H(const la::SearchOptions& o) { return o.max_exit_offset_over_depth * (1.0 + o.max_front_offset_over_H) + 1.0; }

// Clockwise angle of d from +x (la::LogSpiral's convention), in (-pi, pi].
double cw_angle(const Vec2& d) { return std::atan2(-d.y(), d.x()); }

// Wraps a onto (ref - pi, ref + pi].
double unwrap(double a, double ref) {
  const double two_pi = 2.0 * std::numbers::pi;
  while (a - ref > std::numbers::pi) a -= two_pi;
  while (a - ref <= -std::numbers::pi) a += two_pi;
  return a;
}

}  // namespace

double DemSurface::height_at(double x) const {
  const auto& e = envelope_over_H;
  if (e.empty() || !(x >= e.front().x() && x <= e.back().x())) return std::numeric_limits<double>::quiet_NaN();
  const auto it = std::lower_bound(e.begin(), e.end(), x, [](const Vec2& p, double v) { return p.x() < v; });
  if (it == e.begin()) return it->y();
  const Vec2& b = *it;
  const Vec2& a = *(it - 1);
  const double t = b.x() > a.x() ? (x - a.x()) / (b.x() - a.x()) : 1.0;
  return a.y() + t * (b.y() - a.y());
}

// ---- The surface -----------------------------------------------------------------------------

DemSurface dem_surface(const dem::CliffSpec& spec, const dem::State& state, const SurfaceOptions& o) {
  const dem::CliffDerived d = dem::derive(spec);
  if (!(o.sample_over_r_min > 0.0) || !(o.simplify_over_r_max >= 0.0) || !(o.top_band_over_r_max > 0.0) ||
      !(o.ground_band_over_r_max > 0.0) || !(o.closing_over_r_max >= 0.0))
    throw std::invalid_argument("SurfaceOptions: sample_over_r_min, top_band_over_r_max, ground_band_over_r_max > 0, "
                                "simplify_over_r_max >= 0");
  DemSurface out;
  const double H = spec.height_m;
  const dem::ParticleStore& P = state.particles;
  const std::vector<std::uint8_t> mat = material_mask(state, o.material);
  // 2. The upper envelope of the material discs, sampled on a regular grid of x over [0, W]
  // and at every disc's two extreme abscissae x_c -+ r and just outside them (delta): a face
  // is a jump of the envelope at a disc's edge, which the extra samples keep vertical.
  const double dx = o.sample_over_r_min * d.r_min_m;
  const double delta = 1e-4 * d.r_min_m;
  std::vector<double> xs;
  const std::size_t ns = static_cast<std::size_t>(std::ceil(d.width_m / dx)) + 1;
  for (std::size_t k = 0; k < ns; ++k) xs.push_back(std::min(d.width_m, double(k) * dx));
  std::vector<std::uint32_t> used;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!mat[p]) continue;
    const double xc = P.x_m[p], yc = P.y_m[p], r = P.radius_m[p];
    if (!std::isfinite(xc) || !std::isfinite(yc) || !(r > 0.0)) continue;
    used.push_back(p);
    for (double x : {xc - r - delta, xc - r, xc, xc + r, xc + r + delta}) {
      if (x >= 0.0 && x <= d.width_m) xs.push_back(x);
    }
  }
  out.discs_used = static_cast<std::uint32_t>(used.size());
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::vector<double> top(xs.size(), -std::numeric_limits<double>::infinity());
  for (std::uint32_t p : used) {
    const double xc = P.x_m[p], yc = P.y_m[p], r = P.radius_m[p];
    auto k = std::lower_bound(xs.begin(), xs.end(), xc - r);
    for (; k != xs.end() && *k <= xc + r; ++k) {
      const double u = *k - xc;
      double& t = top[std::size_t(k - xs.begin())];
      t = std::max(t, yc + std::sqrt(std::max(0.0, r * r - u * u)));
    }
  }
  std::vector<Vec2> raw;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (std::isfinite(top[k])) raw.emplace_back((xs[k] - d.x_face_m) / H, (top[k] - d.y_ground_m) / H);
  }
  // 2b. A flat closing of width closing_over_r_max r_max on each side: y(x) = the lower of the
  // highest envelope points within that distance on the left and on the right. It fills the
  // pores between neighbouring discs (V-shaped dips up to r deep) and keeps every step of the
  // envelope where it is: a face stays vertical, a crest and a toe stay sharp.
  const double w = o.closing_over_r_max * d.r_max_m / H;
  out.envelope_over_H.resize(raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    double left = raw[k].y(), right = raw[k].y();
    for (std::size_t j = k; j-- > 0 && raw[k].x() - raw[j].x() <= w;) left = std::max(left, raw[j].y());
    for (std::size_t j = k + 1; j < raw.size() && raw[j].x() - raw[k].x() <= w; ++j) right = std::max(right, raw[j].y());
    out.envelope_over_H[k] = Vec2(raw[k].x(), std::min(left, right));
  }
  const auto& env = out.envelope_over_H;
  if (env.empty()) {
    out.message = "no disc counts as material (" + std::string(o.material == SurfaceMaterial::bonded ? "bonded" : "all") +
                  "): no surface";
    return out;
  }
  // 3. The top level: mean over strips of 2 r_max in the last H of the highest envelope point.
  const double back_x = (d.width_m - d.x_face_m) / H;
  const double strip = 2.0 * d.r_max_m / H;
  {
    const std::size_t nstrip = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(1.0 / strip)));
    std::vector<double> best(nstrip, -std::numeric_limits<double>::infinity());
    for (const Vec2& e : env) {
      if (e.x() < back_x - 1.0) continue;
      const std::size_t k = std::min(nstrip - 1, static_cast<std::size_t>((e.x() - (back_x - 1.0)) / strip));
      best[k] = std::max(best[k], e.y());
    }
    double sum = 0.0;
    int n = 0;
    for (double b : best) {
      if (std::isfinite(b)) sum += b, ++n;
    }
    if (n == 0) {
      out.message = "no material in the last H before the back wall: no top level";
      return out;
    }
    out.top_level_over_H = sum / n;
  }
  const double y_top = out.top_level_over_H;
  if (!(y_top > o.ground_band_over_r_max * d.r_max_m / H)) {
    out.message = "the top level " + num(y_top) + " H is at the front ground's: no cliff left";
    return out;
  }
  // 4. Crest: every sample behind it above y_top - band; toe: every sample before it below band.
  const double top_band = o.top_band_over_r_max * d.r_max_m / H;
  const double ground_band = o.ground_band_over_r_max * d.r_max_m / H;
  std::size_t crest = env.size();
  for (std::size_t k = env.size(); k-- > 0;) {
    if (env[k].y() < y_top - top_band) break;
    crest = k;
  }
  if (crest == env.size()) {
    out.message = "the last sample before the back wall is below the top level: no crest";
    return out;
  }
  std::size_t toe = 0;
  bool any_ground = false;
  for (std::size_t k = 0; k < crest; ++k) {
    if (env[k].y() > ground_band) break;
    toe = k;
    any_ground = true;
  }
  if (!any_ground) {
    out.message = "the first sample in front of the face is above the front ground level: no toe";
    return out;
  }
  // 5. The face, clamped to the top level and simplified.
  std::vector<Vec2> face;
  face.emplace_back(env[toe].x(), 0.0);
  for (std::size_t k = toe + 1; k < crest; ++k) face.emplace_back(env[k].x(), std::min(env[k].y(), y_top));
  face.emplace_back(env[crest].x(), y_top);
  face = simplify(face, o.simplify_over_r_max * d.r_max_m / H);
  const double front_x = -d.x_face_m / H;
  out.polyline_over_H.emplace_back(std::min(front_x, face.front().x() - strip), 0.0);
  out.toe_index = 1;
  for (const Vec2& f : face) out.polyline_over_H.push_back(f);
  out.crest_index = out.polyline_over_H.size() - 1;
  out.polyline_over_H.emplace_back(std::max(back_x, face.back().x() + strip), y_top);
  out.ok = true;
  return out;
}

// ---- The LA profile and the bound ------------------------------------------------------------

la::Profile dem_profile(const DemSurface& s, const la::SearchOptions& o) {
  if (!s.ok) throw std::invalid_argument("dem_profile: no surface: " + s.message);
  const auto& pl = s.polyline_over_H;
  const Vec2 toe = pl[s.toe_index];
  const Vec2 crest = pl[s.crest_index];
  std::vector<la::Piece> pieces;
  pieces.push_back(la::Piece::segment(Vec2(toe.x() - (o.max_front_offset_over_H + 2.0), 0.0), toe));
  for (std::size_t i = s.toe_index; i < s.crest_index; ++i) {
    if ((pl[i + 1] - pl[i]).norm() > 0.0) pieces.push_back(la::Piece::segment(pl[i], pl[i + 1]));
  }
  // A face of no length (the toe on the crest) is not a profile.
  if (pieces.size() < 2) throw std::invalid_argument("dem_profile: the face has no length");
  pieces.push_back(la::Piece::segment(crest, Vec2(crest.x() + 2.0 * top_room_over_H(o), crest.y())));
  return la::Profile(std::move(pieces), 1);
}

DemBound bound_on_dem_profile(const dem::CliffSpec& spec, const dem::State& state, const la::SearchOptions& o,
                              const SurfaceOptions& so) {
  const auto t0 = std::chrono::steady_clock::now();
  DemBound out;
  auto done = [&]() {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  out.surface = dem_surface(spec, state, so);
  if (!out.surface.ok) {
    out.message = "no DEM profile: " + out.surface.message;
    return done();
  }
  o.validate();
  try {
    const la::Profile profile = dem_profile(out.surface, o);
    out.profile_points = profile.pieces().size() + 1;
    const double tan_phi = std::tan(spec.phi_deg * std::numbers::pi / 180.0);
    const la::CriticalResult cr = la::find_critical_mechanism(profile, tan_phi, 1.0, o);
    out.evaluations = cr.evaluations;
    if (cr.optimizer_failed()) {
      out.message = "the LA search's optimiser reported an error";
      return done();
    }
    if (!cr.found) {
      out.message = "the LA search gave up: no admissible mechanism found (widened " + std::to_string(cr.widenings) +
                    " times, " + std::to_string(cr.evaluations) + " evaluations)";
      return done();
    }
    if (!std::isfinite(cr.c_over_gammaH) || !std::isfinite(cr.mechanism.upper_exit.point_m.x())) {
      out.message = "the LA search returned a non-finite mechanism";
      return done();
    }
    out.found = true;
    out.c_over_gammaH = cr.c_over_gammaH;
    out.mechanism = cr.mechanism;
    out.L_over_H = cr.mechanism.upper_exit.point_m.x() - 0.0;  // the original face is x = 0
    out.pass = cr.pass;
    out.at_search_bound = cr.at_search_bound;
  } catch (const std::exception& e) {
    out.found = false;
    out.message = std::string("the DEM profile is not a valid LA profile: ") + e.what();
  }
  return done();
}

SpiralFields spiral_fields(const la::Mechanism& m, double unit) {
  SpiralFields f;
  f.centre_over_H = m.spiral.centre_m / unit;
  f.r0_over_H = m.spiral.r0_m / unit;
  f.theta0_rad = m.theta0_rad;
  f.thetah_rad = m.thetah_rad;
  f.tan_phi = m.spiral.tan_phi;
  return f;
}

// ---- The spiral fit --------------------------------------------------------------------------

SpiralFit fit_log_spiral(const dem::CliffSpec& spec, const dem::State& s, double tan_phi, const SpiralFitOptions& o) {
  SpiralFit out;
  out.tan_phi = tan_phi;
  auto fail = [&](std::string msg) {
    SpiralFit f;
    f.tan_phi = tan_phi;
    f.message = std::move(msg);
    f.moving_particles = out.moving_particles;
    f.points = out.points;
    return f;
  };
  if (!(tan_phi >= 0.0) || !std::isfinite(tan_phi)) return fail("tan_phi = " + num(tan_phi) + ": must be finite and >= 0");
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m;
  const dem::ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (n == 0) return fail("the state has no disc");
  // 1. Moving discs (LA frame positions, velocities in H per second).
  std::vector<Vec2> pos(n), vel(n);
  double vmax = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    pos[p] = Vec2((P.x_m[p] - d.x_face_m) / H, (P.y_m[p] - d.y_ground_m) / H);
    vel[p] = Vec2(P.vx_m_per_s[p], P.vy_m_per_s[p]) / H;
    const double v = vel[p].norm();
    if (std::isfinite(v)) vmax = std::max(vmax, v);
  }
  if (!(vmax > 0.0)) return fail("no disc moves: no velocity field to fit");
  std::vector<std::uint8_t> moving(n, 0);
  for (std::uint32_t p = 0; p < n; ++p) moving[p] = vel[p].norm() > o.moving_fraction * vmax && pos[p].allFinite();
  // 2. Rigid rotation: vx = -y w + b, vy = x w - a (a = w cx, b = w cy), least squares.
  double w = 0.0;
  Vec2 c(0.0, 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::uint32_t m = 0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      ++m;
      const Eigen::Vector3d gx(-pos[p].y(), 0.0, 1.0), gy(pos[p].x(), -1.0, 0.0);  // unknowns (w, a, b)
      A += gx * gx.transpose() + gy * gy.transpose();
      rhs += gx * vel[p].x() + gy * vel[p].y();
    }
    out.moving_particles = m;
    if (m < o.min_moving)
      return fail(std::to_string(m) + " moving discs (speed above " + num(o.moving_fraction) +
                  " of the largest): fewer than " + std::to_string(o.min_moving));
    const Eigen::Vector3d sol = A.ldlt().solve(rhs);
    w = sol(0);
    // A translation (or a rotation about a centre far beyond the moving discs) has no centre.
    double extent = 0.0, vrms = 0.0;
    Vec2 mean(0.0, 0.0);
    for (std::uint32_t p = 0; p < n; ++p) {
      if (moving[p]) mean += pos[p] / m, vrms += vel[p].squaredNorm() / m;
    }
    for (std::uint32_t p = 0; p < n; ++p) {
      if (moving[p]) extent = std::max(extent, (pos[p] - mean).norm());
    }
    vrms = std::sqrt(vrms);
    if (!sol.allFinite() || !(std::abs(w) * std::max(extent, 1e-6) > 1e-3 * vrms) ||
        !(std::abs(w) * 100.0 > vrms))  // the centre within 100 H of the moving discs
      return fail("the moving discs translate (omega = " + num(sol(0)) + " rad/s): no centre of rotation");
    c = Vec2(sol(1) / w, sol(2) / w);
    double res = 0.0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      const Vec2 r = pos[p] - c;
      const Vec2 vf(-w * r.y(), w * r.x());
      res += (vel[p] - vf).squaredNorm() / m;
      if (pass == 0 && (vel[p] - vf).norm() > o.outlier_fraction * vel[p].norm()) moving[p] = 0;
    }
    out.rotation_rms_rel = std::sqrt(res) / vrms;
  }
  out.omega_rad_per_s = w;
  out.centre_over_H = c;
  // 3. Boundary points per angular bin about the centre.
  double mean_r = 0.0, mean_theta_x = 0.0, mean_theta_y = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!moving[p]) continue;
    const Vec2 r = pos[p] - c;
    mean_r += r.norm() / out.moving_particles;
    mean_theta_x += r.x() / r.norm(), mean_theta_y += r.y() / r.norm();
  }
  const double ref = cw_angle(Vec2(mean_theta_x, mean_theta_y));
  // The LA's angles of a failure block below its centre lie in (0, pi): keep ref there.
  const double width = std::max(1e-6, 2.0 * d.r_max_m / H / std::max(mean_r, 1e-12));
  struct Bin {
    double r_move = -1.0, t_move = 0.0;
    double r_still = std::numeric_limits<double>::infinity(), t_still = 0.0;
  };
  const int nbins = static_cast<int>(std::ceil(2.0 * std::numbers::pi / width));
  std::vector<Bin> bins(static_cast<std::size_t>(nbins));
  auto bin_of = [&](double t) {
    const int k = static_cast<int>(std::floor((t - (ref - std::numbers::pi)) / width));
    return std::clamp(k, 0, nbins - 1);
  };
  std::vector<double> rad(n), ang(n);
  for (std::uint32_t p = 0; p < n; ++p) {
    const Vec2 r = pos[p] - c;
    rad[p] = r.norm();
    ang[p] = unwrap(cw_angle(r), ref);
    if (!moving[p]) continue;
    Bin& b = bins[std::size_t(bin_of(ang[p]))];
    if (rad[p] > b.r_move) b.r_move = rad[p], b.t_move = ang[p];
  }
  const double v_still = o.moving_fraction * vmax;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (moving[p] || !pos[p].allFinite() || vel[p].norm() > v_still) continue;  // outliers are neither
    Bin& b = bins[std::size_t(bin_of(ang[p]))];
    if (b.r_move > 0.0 && rad[p] > b.r_move && rad[p] < b.r_still) b.r_still = rad[p], b.t_still = ang[p];
  }
  std::vector<std::pair<double, double>> pts;  // (theta, r)
  for (const Bin& b : bins) {
    if (b.r_move > 0.0 && std::isfinite(b.r_still)) pts.emplace_back(0.5 * (b.t_move + b.t_still), 0.5 * (b.r_move + b.r_still));
  }
  out.points = static_cast<std::uint32_t>(pts.size());
  if (pts.size() < o.min_points)
    return fail(std::to_string(pts.size()) + " boundary points between moving and still discs: fewer than " +
                std::to_string(o.min_points));
  // 4. ln r = ln A + theta tan_phi with the slope fixed.
  double lnA = 0.0;
  for (const auto& [t, r] : pts) lnA += (std::log(r) - t * tan_phi) / double(pts.size());
  const auto radius = [&](double t) { return std::exp(lnA + t * tan_phi); };
  double rms = 0.0;
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  for (const auto& [t, r] : pts) {
    rms += (r - radius(t)) * (r - radius(t)) / double(pts.size());
    t_lo = std::min(t_lo, t);
    t_hi = std::max(t_hi, t);
  }
  out.rms_over_H = std::sqrt(rms);
  for (const auto& [t, r] : pts) out.boundary_over_H.push_back(c + r * Vec2(std::cos(t), -std::sin(t)));
  // 5. The exits: where the spiral leaves the soil of the onset state's envelope.
  const DemSurface surf = dem_surface(spec, s, o.surface);
  if (surf.envelope_over_H.empty()) return fail("no surface to find the exits on: " + surf.message);
  const auto point = [&](double t) { return Vec2(c + radius(t) * Vec2(std::cos(t), -std::sin(t))); };
  // The block ends at the toe level unless the DEM block itself reaches below it (a failure
  // under the toe): the spiral through the toe runs on into the foundation, which is soil but
  // does not move. Floor: the lowest moving disc's bottom (or the toe level), less r_max.
  double y_low = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (moving[p]) y_low = std::min(y_low, pos[p].y() - P.radius_m[p] / H);
  }
  const double floor_y = y_low - d.r_max_m / H;
  const auto in_soil = [&](double t) {
    const Vec2 q = point(t);
    const double y = surf.height_at(q.x());
    return std::isfinite(y) && q.y() < y && q.y() >= floor_y;
  };
  const auto exit_from = [&](double t_start, double dir, double& t_exit) {
    if (!in_soil(t_start)) return false;
    const double step = 1e-3;
    double a = t_start;  // in the soil
    for (int i = 1; i <= int(std::numbers::pi / step); ++i) {
      double b = t_start + dir * step * i;
      if (!in_soil(b)) {  // bisect between a (soil) and b (air)
        for (int j = 0; j < 40; ++j) {
          const double m = 0.5 * (a + b);
          (in_soil(m) ? a : b) = m;
        }
        t_exit = 0.5 * (a + b);
        return true;
      }
      a = b;
    }
    return false;
  };
  // Start from the mean boundary angle when an extreme boundary point's spiral point is in the air.
  double t_mid = 0.0;
  for (const auto& pt : pts) t_mid += pt.first / double(pts.size());
  double th0 = 0.0, thh = 0.0;
  const double s0 = in_soil(t_lo) ? t_lo : t_mid, s1 = in_soil(t_hi) ? t_hi : t_mid;
  if (!exit_from(s0, -1.0, th0) || !exit_from(s1, +1.0, thh))
    return fail("the fitted spiral does not run from the top to the face inside the soil (no exit found)");
  out.theta0_rad = th0;
  out.thetah_rad = thh;
  out.r0_over_H = radius(th0);
  if (!std::isfinite(out.r0_over_H) || !out.centre_over_H.allFinite()) return fail("non-finite spiral");
  out.ok = true;
  return out;
}

}  // namespace demla::compare

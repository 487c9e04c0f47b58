// Scene validation: every field checked once, before anything runs; a bad value throws
// std::invalid_argument naming the field, the value and the allowed range.
#include "demla/dem/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "demla/dem/generate.hpp"
#include "demla/text/number.hpp"

namespace demla::dem {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("scene field '" + field + "': " + what);
}

void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field, "value " + text::number(v) + " is not a finite number");
}

void positive(const std::string& field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(field, "value " + text::number(v) + " must be > 0 and finite");
}

void non_negative(const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) fail(field, "value " + text::number(v) + " must be >= 0 and finite");
}

// v in [lo, hi) or [lo, hi] (closed_hi).
void in_range(const std::string& field, double v, double lo, double hi, bool open_lo, bool closed_hi) {
  const bool lo_ok = open_lo ? v > lo : v >= lo;
  const bool hi_ok = closed_hi ? v <= hi : v < hi;
  if (!(lo_ok && hi_ok) || !std::isfinite(v)) {
    fail(field, "value " + text::number(v) + " must be in " + (open_lo ? "(" : "[") + text::number(lo) + ", " +
                    text::number(hi) + (closed_hi ? "]" : ")"));
  }
}

// Two walls whose segments are parallel (cross product of the directions within 1e-9 of the
// product of their lengths): a strain or strain rate between them measures one gap.
bool parallel_walls(const Wall& a, const Wall& b) {
  const double ax = a.p1_m.x - a.p0_m.x, ay = a.p1_m.y - a.p0_m.y;
  const double bx = b.p1_m.x - b.p0_m.x, by = b.p1_m.y - b.p0_m.y;
  return std::abs(ax * by - ay * bx) <= 1e-9 * std::hypot(ax, ay) * std::hypot(bx, by);
}

void check_box(const std::string& field, const Box& b) {
  finite(field + ".x_min_m", b.x_min_m);
  finite(field + ".y_min_m", b.y_min_m);
  finite(field + ".x_max_m", b.x_max_m);
  finite(field + ".y_max_m", b.y_max_m);
  if (!(b.x_max_m > b.x_min_m)) fail(field, "x_max_m " + text::number(b.x_max_m) + " must be > x_min_m " + text::number(b.x_min_m));
  if (!(b.y_max_m > b.y_min_m)) fail(field, "y_max_m " + text::number(b.y_max_m) + " must be > y_min_m " + text::number(b.y_min_m));
}

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

std::string wall_field(std::size_t w, const Wall& wall) {
  std::string f = "walls[" + std::to_string(w) + "]";
  if (!wall.name.empty()) f += " ('" + wall.name + "')";
  return f;
}

void check_walls(const Scene& s) {
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const Wall& wall = s.walls[w];
    const std::string f = wall_field(w, wall);
    finite(f + ".p0_m.x", wall.p0_m.x);
    finite(f + ".p0_m.y", wall.p0_m.y);
    finite(f + ".p1_m.x", wall.p1_m.x);
    finite(f + ".p1_m.y", wall.p1_m.y);
    const double len = std::hypot(wall.p1_m.x - wall.p0_m.x, wall.p1_m.y - wall.p0_m.y);
    if (!(len > 0.0)) fail(f + ".p1_m", "the wall has zero length (p0 == p1)");
    if (wall.k_normal_N_per_m) positive(f + ".k_normal_N_per_m", *wall.k_normal_N_per_m);
    finite(f + ".velocity_m_per_s.x", wall.velocity_m_per_s.x);
    finite(f + ".velocity_m_per_s.y", wall.velocity_m_per_s.y);
    if (wall.motion == WallMotion::servo) {
      non_negative(f + ".servo.target_stress_Pa", wall.servo.target_stress_Pa);
      in_range(f + ".servo.gain_alpha", wall.servo.gain_alpha, 0.0, 1.0, true, true);
      if (wall.servo.max_speed_m_per_s) positive(f + ".servo.max_speed_m_per_s", *wall.servo.max_speed_m_per_s);
    }
    if (static_cast<unsigned>(wall.motion) > 2u) fail(f + ".motion", "unknown wall motion");
    // Loaded length (the stress and servo gain divide by it).
    if (static_cast<unsigned>(wall.loaded_length) > 2u) fail(f + ".loaded_length", "unknown loaded length");
    if (wall.loaded_length == LoadedLength::given) positive(f + ".loaded_length_m", wall.loaded_length_m);
  }
  // Opposite walls exist and are apart (checked once every wall's geometry is known good).
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    if (s.walls[w].loaded_length != LoadedLength::opposite_walls) continue;
    const auto ab = opposite_walls_of(s, w);
    const Wall& me = s.walls[w];
    const double len = std::hypot(me.p1_m.x - me.p0_m.x, me.p1_m.y - me.p0_m.y);
    const Vec2 u{(me.p1_m.x - me.p0_m.x) / len, (me.p1_m.y - me.p0_m.y) / len};
    const Wall& A = s.walls[ab[0]];
    const Wall& B = s.walls[ab[1]];
    const double d = std::abs(u.x * (A.p0_m.x - B.p0_m.x) + u.y * (A.p0_m.y - B.p0_m.y));
    if (!(d > 0.0)) {
      fail(wall_field(w, me) + ".loaded_length", "its opposite walls " + wall_field(ab[0], A) + " and " +
                                                     wall_field(ab[1], B) + " are at distance 0");
    }
  }
  // Overlapping walls: two collinear segments sharing a stretch of positive length.
  for (std::size_t a = 0; a < s.walls.size(); ++a) {
    for (std::size_t b = a + 1; b < s.walls.size(); ++b) {
      const Wall& A = s.walls[a];
      const Wall& B = s.walls[b];
      const Vec2 da{A.p1_m.x - A.p0_m.x, A.p1_m.y - A.p0_m.y};
      const double la = std::hypot(da.x, da.y);
      const Vec2 u{da.x / la, da.y / la};
      const double tol = 1e-9 * std::max(la, 1.0);
      const double d0 = cross(u, {B.p0_m.x - A.p0_m.x, B.p0_m.y - A.p0_m.y});
      const double d1 = cross(u, {B.p1_m.x - A.p0_m.x, B.p1_m.y - A.p0_m.y});
      if (std::abs(d0) > tol || std::abs(d1) > tol) continue;  // not collinear
      const double s0 = u.x * (B.p0_m.x - A.p0_m.x) + u.y * (B.p0_m.y - A.p0_m.y);
      const double s1 = u.x * (B.p1_m.x - A.p0_m.x) + u.y * (B.p1_m.y - A.p0_m.y);
      const double lo = std::max(0.0, std::min(s0, s1));
      const double hi = std::min(la, std::max(s0, s1));
      if (hi - lo > tol) {
        fail(wall_field(b, B), "overlaps " + wall_field(a, A) + " (collinear segments sharing a length of " +
                                   text::significant(hi - lo) + " m)");
      }
    }
  }
}

// Unit tangent of a wall of positive length.
Vec2 tangent(const Wall& w) {
  const double ex = w.p1_m.x - w.p0_m.x, ey = w.p1_m.y - w.p0_m.y;
  const double len = std::hypot(ex, ey);
  return {ex / len, ey / len};
}

// Perpendicular to within a cosine of 1e-9 (box walls given by exact coordinates are exactly).
bool perpendicular(const Wall& a, const Wall& b) {
  const Vec2 ua = tangent(a), ub = tangent(b);
  return std::abs(ua.x * ub.x + ua.y * ub.y) <= 1e-9;
}

void check_particles(const Scene& s) {
  const ParticleInit& p = s.particles;
  const bool given = !p.x_m.empty() || !p.y_m.empty() || !p.radius_m.empty();
  if (p.generate && given) fail("particles", "give either the arrays x_m/y_m/radius_m or generate, not both");
  if (!p.generate && !given) fail("particles", "no discs: give the arrays x_m/y_m/radius_m or a generate spec");
  if (p.generate) {
    const Generation& g = *p.generate;
    check_box("particles.generate.box", g.box);
    positive("particles.generate.r_min_m", g.r_min_m);
    positive("particles.generate.r_max_m", g.r_max_m);
    if (g.r_max_m < g.r_min_m) {
      fail("particles.generate.r_max_m", "value " + text::number(g.r_max_m) + " must be >= r_min_m = " + text::number(g.r_min_m) +
                                             " (radius ratio r_max / r_min must be >= 1)");
    }
    const double w = g.box.x_max_m - g.box.x_min_m;
    const double h = g.box.y_max_m - g.box.y_min_m;
    if (2.0 * g.r_max_m > std::min(w, h)) {
      fail("particles.generate.r_max_m", "value " + text::number(g.r_max_m) + " must be <= half the smaller box side " +
                                             text::significant(0.5 * std::min(w, h)));
    }
    if (g.count.has_value() == g.porosity.has_value()) {
      fail("particles.generate", "give exactly one of count and porosity");
    }
    if (g.count && *g.count == 0) fail("particles.generate.count", "value 0 must be >= 1");
    if (g.count && *g.count > std::numeric_limits<std::uint32_t>::max() / 2) {
      fail("particles.generate.count", "value " + std::to_string(*g.count) + " must be < 2^31");
    }
    if (g.porosity) in_range("particles.generate.porosity", *g.porosity, 0.0, 1.0, true, false);
    if (g.method == GenerationMethod::expansion) {
      const double disc_area = std::numbers::pi * (g.r_min_m * g.r_min_m + g.r_min_m * g.r_max_m + g.r_max_m * g.r_max_m) / 3.0;
      const double n = g.porosity ? *g.porosity : 1.0 - static_cast<double>(*g.count) * disc_area / (w * h);
      if (n < kExpansionPorosityMin) {
        const std::string what =
            g.porosity ? "value " + text::number(n) : "the count's porosity " + text::significant(n) + " in the box";
        fail(g.porosity ? "particles.generate.porosity" : "particles.generate.count",
             what + " is below what the expansion reaches without crushing the discs (they jam near 0.15-0.17 and "
                    "pack denser only by overlap): allowed porosity [" + text::number(kExpansionPorosityMin) + ", 1)");
      }
    }
    in_range("particles.generate.expansion_factor", g.expansion_factor, 0.0, 1.0, true, true);
    if (g.max_attempts_per_disc == 0) fail("particles.generate.max_attempts_per_disc", "value 0 must be >= 1");
    if (static_cast<unsigned>(g.method) > 1u) fail("particles.generate.method", "unknown generation method");
    if (g.expansion_stages > 10000) {
      fail("particles.generate.expansion_stages", "value " + std::to_string(g.expansion_stages) + " must be in [0, 10000]");
    }
    in_range("particles.generate.expansion_stage_ratio", g.expansion_stage_ratio, 0.0, 1.0, true, false);
    in_range("particles.generate.expansion_final_ratio", g.expansion_final_ratio, 0.0, 1.0, true, false);
    in_range("particles.generate.expansion_damping", g.expansion_damping, 0.0, 1.0, false, false);
    if (g.expansion_max_steps_per_stage == 0) fail("particles.generate.expansion_max_steps_per_stage", "value 0 must be >= 1");
    check_generation_memory(g);  // a huge count: refused with the memory it would need
    return;
  }
  const std::size_t n = p.x_m.size();
  if (p.y_m.size() != n || p.radius_m.size() != n) {
    fail("particles", "x_m, y_m and radius_m must have the same length (" + std::to_string(n) + ", " +
                          std::to_string(p.y_m.size()) + ", " + std::to_string(p.radius_m.size()) + ")");
  }
  if (n > std::numeric_limits<std::uint32_t>::max() / 2) fail("particles", "too many discs (must be < 2^31)");
  if (!p.vx_m_per_s.empty() && p.vx_m_per_s.size() != n) fail("particles.vx_m_per_s", "length must be 0 or " + std::to_string(n));
  if (!p.vy_m_per_s.empty() && p.vy_m_per_s.size() != n) fail("particles.vy_m_per_s", "length must be 0 or " + std::to_string(n));
  if (!p.fixed.empty() && p.fixed.size() != n) fail("particles.fixed", "length must be 0 or " + std::to_string(n));
  // Checked without building strings per disc (1e6 discs); the message is built on failure.
  auto idx = [](const char* field, std::size_t k) {
    std::string f(field);
    f.append("[").append(std::to_string(k)).append("]");
    return f;
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(p.x_m[k])) finite(idx("particles.x_m", k), p.x_m[k]);
    if (!std::isfinite(p.y_m[k])) finite(idx("particles.y_m", k), p.y_m[k]);
    if (!(p.radius_m[k] > 0.0 && std::isfinite(p.radius_m[k]))) positive(idx("particles.radius_m", k), p.radius_m[k]);
    if (!p.vx_m_per_s.empty() && !std::isfinite(p.vx_m_per_s[k])) finite(idx("particles.vx_m_per_s", k), p.vx_m_per_s[k]);
    if (!p.vy_m_per_s.empty() && !std::isfinite(p.vy_m_per_s[k])) finite(idx("particles.vy_m_per_s", k), p.vy_m_per_s[k]);
    if (!p.fixed.empty() && p.fixed[k] > 1) fail(idx("particles.fixed", k), "value must be 0 or 1");
  }
}

}  // namespace

std::array<std::size_t, 2> opposite_walls_of(const Scene& scene, std::size_t w) {
  // Called by every wall read-out: no allocation unless it fails.
  const Wall& me = scene.walls.at(w);
  auto bad = [&](const std::string& what) { fail(wall_field(w, me) + ".loaded_length", what); };
  const std::array<std::string, 2>& names = me.opposite_walls;
  std::array<std::size_t, 2> out{};
  if (names[0].empty() && names[1].empty()) {
    // The only two walls perpendicular to this one.
    std::size_t count = 0;
    for (std::size_t o = 0; o < scene.walls.size(); ++o) {
      if (o == w || !perpendicular(me, scene.walls[o])) continue;
      if (count < 2) out[count] = o;
      ++count;
    }
    if (count != 2) {
      std::string list;
      for (std::size_t o = 0; o < scene.walls.size(); ++o) {
        if (o != w && perpendicular(me, scene.walls[o])) list += (list.empty() ? "" : ", ") + wall_field(o, scene.walls[o]);
      }
      bad("\"opposite_walls\" needs exactly two walls perpendicular to this one, found " + std::to_string(count) +
          (list.empty() ? std::string() : " (" + list + ")") +
          "; name the two (Wall::opposite_walls in C++, loaded_length = [\"a\", \"b\"] in a scene file)");
    }
    return out;
  }
  for (int k = 0; k < 2; ++k) {
    const std::string& name = names[k];
    if (name.empty()) bad("names one opposite wall, give both");
    std::size_t found = scene.walls.size(), count = 0;
    for (std::size_t o = 0; o < scene.walls.size(); ++o) {
      if (scene.walls[o].name == name) {
        found = o;
        ++count;
      }
    }
    if (count == 0) bad("no wall named '" + name + "'");
    if (count > 1) bad("the wall name '" + name + "' is not unique (" + std::to_string(count) + " walls)");
    if (found == w) bad("names the wall itself ('" + name + "') as an opposite wall");
    if (!perpendicular(me, scene.walls[found])) bad("the opposite wall '" + name + "' is not perpendicular to this one");
    out[k] = found;
  }
  if (out[0] == out[1]) bad("names the same wall '" + names[0] + "' twice");
  return out;
}

double tensile_strength_N(double c_mu_N_per_m, double tan_phi_mu) {
  if (tan_phi_mu <= 0.0) return std::numeric_limits<double>::infinity();
  return c_mu_N_per_m / tan_phi_mu;
}

void validate(const Scene& s) {
  positive("material.density_kg_per_m3", s.material.density_kg_per_m3);
  positive("material.k_normal_N_per_m", s.material.k_normal_N_per_m);
  positive("material.k_shear_N_per_m", s.material.k_shear_N_per_m);
  non_negative("material.tan_phi_mu", s.material.tan_phi_mu);

  if (s.bonds) {
    non_negative("bonds.c_mu_N_per_m", s.bonds->c_mu_N_per_m);
    if (std::ranges::find(kAllBondModels, s.bonds->model) == std::end(kAllBondModels))
      fail("bonds.model", "unknown bond model (allowed: " + bond_model_names() + ")");
  }
  if (s.gravity_m_per_s2) {
    finite("gravity_m_per_s2.x", s.gravity_m_per_s2->x);
    finite("gravity_m_per_s2.y", s.gravity_m_per_s2->y);
  }
  if (s.damping) in_range("damping.alpha", s.damping->alpha, 0.0, 1.0, false, false);

  check_walls(s);
  check_particles(s);

  in_range("time_step.safety", s.time_step.safety, 0.0, 1.0, true, false);
  if (s.time_step.dt_s) positive("time_step.dt_s", *s.time_step.dt_s);
  if (s.neighbour.skin_m) positive("neighbour.skin_m", *s.neighbour.skin_m);
  if (s.threads < 1 || s.threads > 1024) fail("threads", "value " + std::to_string(s.threads) + " must be in [1, 1024]");

  for (std::size_t k = 0; k < s.output.snapshot_fields.size(); ++k) {
    const std::string& name = s.output.snapshot_fields[k];
    if (std::find(kSnapshotFields.begin(), kSnapshotFields.end(), name) == kSnapshotFields.end()) {
      std::string allowed;
      for (auto f : kSnapshotFields) {
        if (!allowed.empty()) allowed.append(", ");
        allowed.append(f);
      }
      fail("output.snapshot_fields[" + std::to_string(k) + "]", "unknown field '" + name + "' (allowed: " + allowed + ")");
    }
  }

  if (s.stop.end_time_s) non_negative("stop.end_time_s", *s.stop.end_time_s);
  if (s.stop.check_every_steps == 0) fail("stop.check_every_steps", "value 0 must be >= 1");
  if (s.stop.monitor) {
    const MonitorStop& m = *s.stop.monitor;
    if (static_cast<unsigned>(m.monitor) > 7u) fail("stop.monitor.monitor", "unknown monitor");
    finite("stop.monitor.value", m.value);
    if (m.monitor == MonitorId::wall_stress_Pa && m.wall >= s.walls.size()) {
      fail("stop.monitor.wall", "index " + std::to_string(m.wall) + " must be < the number of walls " +
                                    std::to_string(s.walls.size()));
    }
  }

  if (s.guards.domain) check_box("guards.domain", *s.guards.domain);
  positive("guards.max_overlap_over_diameter", s.guards.max_overlap_over_diameter);
  if (s.guards.max_energy_growth_rel) positive("guards.max_energy_growth_rel", *s.guards.max_energy_growth_rel);
  if (s.guards.check_every_steps == 0) fail("guards.check_every_steps", "value 0 must be >= 1");

  // Stages (stages.hpp): each action and stop checked here, fields named stages[k].*.
  if (!s.stages.empty() && (s.stop.end_time_s || s.stop.end_step || s.stop.monitor)) {
    fail("stop", "a scene with stages stops by its stages' until; leave [stop] end_time_s, end_step and monitor unset");
  }
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    const Stage& st = s.stages[k];
    const std::string f = "stages[" + std::to_string(k) + "]";
    const StageActions& a = st.actions;
    if (a.tan_phi_mu) non_negative(f + ".tan_phi_mu", *a.tan_phi_mu);
    if (a.gravity_m_per_s2) {
      finite(f + ".gravity_m_per_s2", a.gravity_m_per_s2->x);
      finite(f + ".gravity_m_per_s2", a.gravity_m_per_s2->y);
    }
    if (a.damping_alpha && !(*a.damping_alpha >= 0.0 && *a.damping_alpha < 1.0)) {
      fail(f + ".damping_alpha", "value " + text::number(*a.damping_alpha) + " must be in [0, 1)");
    }
    for (std::size_t w = 0; w < a.walls.size(); ++w) {
      const StageWallAction& wa = a.walls[w];
      const std::string fw = f + ".walls";
      if (wa.wall >= s.walls.size()) {
        fail(fw, "wall index " + std::to_string(wa.wall) + " must be < the number of walls " + std::to_string(s.walls.size()));
      }
      for (std::size_t o = 0; o < w; ++o) {
        if (a.walls[o].wall == wa.wall) fail(fw, "wall " + std::to_string(wa.wall) + " is given twice");
      }
      if (static_cast<unsigned>(wa.motion) > 2u) fail(fw, "unknown wall motion");
      finite(fw + ".velocity_m_per_s", wa.velocity_m_per_s.x);
      finite(fw + ".velocity_m_per_s", wa.velocity_m_per_s.y);
      if (wa.target_stress_Pa) {
        if (wa.motion != WallMotion::servo) fail(fw, "a servo target needs motion = servo");
        non_negative(fw + ".target_stress_Pa", *wa.target_stress_Pa);
      }
      if (wa.strain_rate_per_s) {
        if (wa.motion != WallMotion::velocity) fail(fw + ".strain_rate_per_s", "a strain rate needs motion = velocity");
        finite(fw + ".strain_rate_per_s", *wa.strain_rate_per_s);
        if (wa.velocity_m_per_s.x != 0.0 || wa.velocity_m_per_s.y != 0.0) {
          fail(fw + ".strain_rate_per_s", "give either velocity_m_per_s or strain_rate_per_s, not both");
        }
        if (wa.strain_rate_towards >= s.walls.size() || wa.strain_rate_towards == wa.wall) {
          fail(fw + ".strain_rate_towards", "must name another wall (index " + std::to_string(wa.strain_rate_towards) +
                                                ", " + std::to_string(s.walls.size()) + " walls)");
        }
        if (!parallel_walls(s.walls[wa.wall], s.walls[wa.strain_rate_towards])) {
          fail(fw + ".strain_rate_towards", "the wall it moves towards must be parallel to it");
        }
      }
    }
    if (a.remove_in_box) check_box(f + ".remove_in_box_m", *a.remove_in_box);
    if (a.scale_radii) positive(f + ".scale_radii", *a.scale_radii);
    if (!a.bond && (a.bond_in_box || a.bond_c_mu_N_per_m)) fail(f + ".bond", "bond_in_box / bond_cohesion need bond");
    if (a.bond_in_box) check_box(f + ".bond_in_box_m", *a.bond_in_box);
    if (a.bond_c_mu_N_per_m) non_negative(f + ".bond_c_mu_N_per_m", *a.bond_c_mu_N_per_m);
    if (a.set_c_mu_N_per_m) non_negative(f + ".set_c_mu_N_per_m", *a.set_c_mu_N_per_m);
    if (a.scale_cohesion) non_negative(f + ".scale_cohesion", *a.scale_cohesion);
    if (!s.bonds && (a.bond || a.set_c_mu_N_per_m || a.scale_cohesion)) {
      fail(f + ".bond", "bonding or changing cohesion needs the [bonds] component");
    }
    const StageStop& u = st.until;
    const std::string fu = f + ".until";
    if (u.steps && *u.steps == 0) fail(fu + ".steps", "value 0 must be >= 1");
    if (u.time_s) positive(fu + ".time_s", *u.time_s);
    if (u.max_steps && *u.max_steps == 0) fail(fu + ".max_steps", "value 0 must be >= 1");
    if (u.check_every_steps == 0) fail(fu + ".check_every_steps", "value 0 must be >= 1");
    if (u.monitor) {
      const MonitorStop& m = *u.monitor;
      if (static_cast<unsigned>(m.monitor) > 7u) fail(fu + ".monitor.monitor", "unknown monitor");
      finite(fu + ".monitor.value", m.value);
      if (m.monitor == MonitorId::wall_stress_Pa && m.wall >= s.walls.size()) {
        fail(fu + ".monitor.wall", "index " + std::to_string(m.wall) + " must be < the number of walls " +
                                       std::to_string(s.walls.size()));
      }
    }
    if (u.equilibrium) {
      if (static_cast<unsigned>(u.equilibrium->criterion) > 1u) fail(fu + ".equilibrium", "unknown criterion");
      positive(fu + ".equilibrium_value", u.equilibrium->value);
      if (u.equilibrium->servo_stress_tolerance_rel) {
        non_negative(fu + ".servo_stress_tolerance_rel", *u.equilibrium->servo_stress_tolerance_rel);
      }
      if (u.equilibrium->servo_stress_tolerance_Pa) {
        non_negative(fu + ".servo_stress_tolerance_Pa", *u.equilibrium->servo_stress_tolerance_Pa);
      }
    }
    if (u.strain) {
      const StrainStop& e = *u.strain;
      finite(fu + ".strain.value", e.value);
      if (static_cast<unsigned>(e.crossing) > 1u) fail(fu + ".strain.crossing", "unknown crossing");
      auto check_pair = [&](const std::array<std::uint32_t, 2>& p, const std::string& key) {
        for (std::uint32_t w : p) {
          if (w >= s.walls.size()) {
            fail(fu + ".strain." + key, "wall index " + std::to_string(w) + " must be < the number of walls " +
                                            std::to_string(s.walls.size()));
          }
        }
        if (p[0] == p[1]) fail(fu + ".strain." + key, "needs two different walls");
        if (!parallel_walls(s.walls[p[0]], s.walls[p[1]])) fail(fu + ".strain." + key, "the two walls must be parallel");
      };
      check_pair(e.walls, "walls");
      if (e.minus_walls) check_pair(*e.minus_walls, "minus_walls");
    }
    const bool waits = u.monitor || u.equilibrium || u.strain;
    if (!u.steps && !u.time_s && !waits) fail(fu, "sets none of steps, time_s, monitor, equilibrium, strain");
    if (waits && !u.steps && !u.time_s && !u.max_steps) {
      fail(fu + ".max_steps", "a stage waiting for a monitor, equilibrium or strain needs max_steps (or steps / time_s)");
    }
    if (u.max_steps && !waits) fail(fu + ".max_steps", "caps a monitor, equilibrium or strain; this stage has none");
  }
}

}  // namespace demla::dem

#pragma once
// Hand-built DEM cliff states for the compare tests: discs on a square lattice filling a known
// soil region, so that every expected value is independent of the DEM.
#include <cmath>
#include <functional>
#include <vector>

#include "demla/experiments/cliff.hpp"
#include "demla/dem/state.hpp"
#include "demla/la/geometry.hpp"
#include "demla/la/sequence.hpp"

namespace demla::test {

using la::Vec2;

inline dem::CliffSpec spec_at(double lambda) {
  dem::CliffSpec s;  // H = 40 m, phi = 34 deg, front H, behind 3H, foundation H
  s.lambda = lambda;
  return s;
}

// A state of discs of radius r at the given DEM-frame centres, velocities v(p) (m/s).
inline dem::State discs_state(const std::vector<Vec2>& centres, double r,
                       const std::function<Vec2(const Vec2&)>& v = {}) {
  dem::State s;
  dem::ParticleStore& P = s.particles;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const Vec2 vel = v ? v(centres[k]) : Vec2(0.0, 0.0);
    P.x_m.push_back(centres[k].x());
    P.y_m.push_back(centres[k].y());
    P.vx_m_per_s.push_back(vel.x());
    P.vy_m_per_s.push_back(vel.y());
    P.fx_N.push_back(0.0);
    P.fy_N.push_back(0.0);
    P.radius_m.push_back(r);
    P.inv_mass_per_kg.push_back(1.0);
    P.id.push_back(static_cast<std::uint32_t>(k));
  }
  return s;
}

// Centres of a square lattice of spacing 2r aligned on the original toe (x_face, y_ground),
// over the whole domain [0, W] x [0, F + H], kept where soil(x_la, y_la) holds (LA frame, H).
inline std::vector<Vec2> lattice(const dem::CliffSpec& spec, double r, const std::function<bool(const Vec2&)>& soil) {
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m;
  std::vector<Vec2> out;
  const int i0 = -static_cast<int>(std::floor(d.x_face_m / (2.0 * r)));
  const int i1 = static_cast<int>(std::floor((d.width_m - d.x_face_m) / (2.0 * r)));
  const int j0 = -static_cast<int>(std::floor(d.y_ground_m / (2.0 * r)));
  const int j1 = static_cast<int>(std::floor((d.y_top_m - d.y_ground_m) / (2.0 * r)));
  for (int i = i0; i < i1; ++i) {
    for (int j = j0; j < j1; ++j) {
      const Vec2 c(d.x_face_m + r + 2.0 * r * i, d.y_ground_m + r + 2.0 * r * j);
      if (soil(Vec2((c.x() - d.x_face_m) / H, (c.y() - d.y_ground_m) / H))) out.push_back(c);
    }
  }
  return out;
}

inline bool intact_cliff(const Vec2& p) { return p.y() < 0.0 || (p.x() > 0.0 && p.y() < 1.0); }

// The pure LA sequence of the spec's cliff (vertical face), in metres.
inline la::SequenceResult la_sequence(const dem::CliffSpec& spec, int failures) {
  la::SequenceScene sc;
  sc.phi_deg = spec.phi_deg;
  sc.height_m = spec.height_m;
  sc.unit_weight_N_per_m3 = spec.unit_weight_N_per_m3;
  sc.failures = failures;
  return la::run_failure_sequence(sc);
}

// Is p (LA frame, H units) inside the block of the log spiral sp (H units) between theta0 and
// thetah, in the intact cliff? (The block seen from the centre: angles in (theta0, thetah),
// radius below the spiral's.)
inline bool in_spiral_block(const la::LogSpiral& sp, double theta0, double thetah, const Vec2& p) {
  const Vec2 q = p - sp.centre_m;
  double t = std::atan2(-q.y(), q.x());
  while (t < theta0 - 3.141592653589793) t += 2.0 * 3.141592653589793;
  return intact_cliff(p) && t > theta0 && t < thetah && q.norm() < sp.radius_m(t);
}

}  // namespace demla::test

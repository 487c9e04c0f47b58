#pragma once
// Non-uniform weathering of the cliff (Utili & Nova 2008, section 5.4, eqs. 4-7): two fronts
// move inwards from the ORIGINAL exposed surfaces at constant speeds, and every intact bond's
// cohesion follows the damage at its contact point. The same definitions as the limit
// analysis's (limit_analysis la/fronts.hpp, FrontsField; the DEM does not link it): for a point
// at the horizontal distance d_face behind the original face and the depth d_top below the
// original top, at the real time t (years),
//   Dx = clip(vD t - d_face vD / vx, 0, 1) = clip((vx t - d_face) / delta_x, 0, 1),  delta_x = vx / vD,
//   Dy = clip(vD t - d_top vD / vy, 0, 1)  = clip((vy t - d_top) / delta_y, 0, 1),   delta_y = vy / vD,
//   D = min(1, sqrt(Dx^2 + Dy^2)),  c = c_ini (1 - D)  (eq. 6);
// a zero speed makes its ramp zero everywhere; the vertical front acts only at the toe level or
// above (d_top <= H), the horizontal one only behind the original face (d_face >= 0), so the
// ground in front of and below the toe stays intact (the LA's extension of the paper).
//
// TIME. The paper writes t_sim = C t_real with C = 1e10; read literally a simulated second
// would last longer than a real one. What it does is run the weathering C times faster than
// nature: here t_real = C t_sim (both in seconds), i.e. a simulated second is C real seconds
// and the fronts move at C times their real speed in the simulation. Years are Julian
// (365.25 d). The paper warns that a too large C delays the failures (the bonds have no time
// to break): docs/measurements/cliff.md, "Weathering fronts", has the sensitivity on the small
// scene and the default's reason.
//
// The cliff file's [fronts] table (data/scenes/README.md, "Cliff files") holds these keys,
// the LA's scene keys without their "fronts_" prefix (fronts_c_ini_kPa is fronts.c_ini_kPa);
// weathering.policy = "fronts" selects this weathering.
#include <cstdint>

namespace demla::dem {

inline constexpr double kSecondsPerYear = 365.25 * 86400.0;  // Julian year

// The fronts and how the cliff runs under them: plain data with defaults (the clay of the
// paper's set (a), vx = 0.5 vy), validated once (validate_fronts).
struct FrontsSpec {
  double c_ini_Pa = 500.0e3;        // initial (intact) cohesion, > 0 (fronts.c_ini_kPa)
  double vx_m_per_yr = 0.35;        // vertical front, inwards from the original face, >= 0
  double vy_m_per_yr = 0.7;         // horizontal front, down from the original top, >= 0
  double vD_per_yr = 0.61;          // damage rate (eq. 7), > 0 (or fronts.delta_y_m / delta_x_m on load)
  double time_scale_C = 3.0e7;      // real seconds per simulated second, > 0 (the paper's C; the largest C whose retreat times stay within 2 % of C = 3e6 on the small scene)
  std::uint64_t update_every_steps = 50;  // the bonds' cohesion is set every this many steps, >= 1
  double max_years = 100.0;         // stop rule: real time reached, > 0
  std::uint32_t max_events = 200;   // stop rule: events recorded, >= 1
  double series_every_years = 0.5;  // a retreat point (t, L/H) at least this often, > 0
  // An event's kind (detached_bonds, cliff_events.hpp): "wedge" when its largest cluster of
  // discs still bonded to each other at the onset is at least this x H^2 (bulk), else "scratch".
  double wedge_min_area_over_H2 = 0.01;  // [0, 1)

  double delta_x_m() const { return vx_m_per_yr / vD_per_yr; }  // ramp width behind the vertical front
  double delta_y_m() const { return vy_m_per_yr / vD_per_yr; }  // ramp width below the horizontal front
  double years_per_sim_second() const { return time_scale_C / kSecondsPerYear; }
};

// Throws std::invalid_argument("cliff field 'fronts.<key>': ...") naming the cliff file's key.
void validate_fronts(const FrontsSpec& f);

struct FrontsDamage {
  double Dx = 0.0;  // vertical front's ramp, [0, 1]
  double Dy = 0.0;  // horizontal front's ramp, [0, 1]
  double D = 0.0;   // min(1, sqrt(Dx^2 + Dy^2))
};

// The damage (header's formulas) at d_face_m behind the original face and d_top_m below the
// original top of a cliff height_m high, at t_yr real years. No checks.
FrontsDamage fronts_damage(const FrontsSpec& f, double height_m, double d_face_m, double d_top_m, double t_yr);

// The real time at which the whole cliff body (0 <= d_face <= behind_m, 0 <= d_top <= H) is
// fully weathered (D = 1 everywhere): the earlier of the vertical front's ramp passing the back
// (vD t >= behind vD / vx + 1) and the horizontal one's passing the toe level (vD t >= H vD /
// vy + 1); infinity when neither speed is > 0.
double fronts_fully_weathered_yr(const FrontsSpec& f, double height_m, double behind_m);

}  // namespace demla::dem

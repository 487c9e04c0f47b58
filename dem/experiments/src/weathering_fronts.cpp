// The weathering fronts' damage (weathering_fronts.hpp): the formulas of the limit analysis's
// FrontsField, in the cliff's own distances.
#include "demla/experiments/weathering_fronts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla/text/number.hpp"

namespace demla::dem {

namespace {

[[noreturn]] void fail(const std::string& key, double v, const std::string& range) {
  throw std::invalid_argument("cliff field 'fronts." + key + "': value " + text::significant(v, 9) + " must be " + range);
}

double clip01(double v) { return std::clamp(v, 0.0, 1.0); }

}  // namespace

void validate_fronts(const FrontsSpec& f) {
  if (!(f.c_ini_Pa > 0.0) || !std::isfinite(f.c_ini_Pa)) fail("c_ini_kPa", f.c_ini_Pa / 1e3, "finite and > 0");
  if (!(f.vx_m_per_yr >= 0.0) || !std::isfinite(f.vx_m_per_yr)) fail("vx_m_per_yr", f.vx_m_per_yr, "finite and >= 0");
  if (!(f.vy_m_per_yr >= 0.0) || !std::isfinite(f.vy_m_per_yr)) fail("vy_m_per_yr", f.vy_m_per_yr, "finite and >= 0");
  if (!(f.vD_per_yr > 0.0) || !std::isfinite(f.vD_per_yr)) fail("vD_per_yr", f.vD_per_yr, "finite and > 0");
  if (!(f.time_scale_C > 0.0) || !std::isfinite(f.time_scale_C)) fail("time_scale_C", f.time_scale_C, "finite and > 0");
  if (f.update_every_steps < 1) fail("update_every_steps", 0.0, ">= 1");
  if (!(f.max_years > 0.0) || !std::isfinite(f.max_years)) fail("max_years", f.max_years, "finite and > 0");
  if (f.max_events < 1) fail("max_events", 0.0, ">= 1");
  if (!(f.series_every_years > 0.0) || !std::isfinite(f.series_every_years)) {
    fail("series_every_years", f.series_every_years, "finite and > 0");
  }
  if (!(f.wedge_min_area_over_H2 >= 0.0 && f.wedge_min_area_over_H2 < 1.0)) {
    fail("wedge_min_area_over_H2", f.wedge_min_area_over_H2, "in [0, 1)");
  }
}

FrontsDamage fronts_damage(const FrontsSpec& f, double height_m, double d_face_m, double d_top_m, double t_yr) {
  const double s = f.vD_per_yr * t_yr;
  FrontsDamage d;
  // a = d_face / delta_x, b = d_top / delta_y, as the LA writes them (same rounding).
  if (f.vx_m_per_yr > 0.0 && d_top_m <= height_m) d.Dx = clip01(s - d_face_m * f.vD_per_yr / f.vx_m_per_yr);
  if (f.vy_m_per_yr > 0.0 && d_face_m >= 0.0) d.Dy = clip01(s - d_top_m * f.vD_per_yr / f.vy_m_per_yr);
  d.D = std::min(1.0, std::hypot(d.Dx, d.Dy));
  return d;
}

double fronts_fully_weathered_yr(const FrontsSpec& f, double height_m, double behind_m) {
  double t = std::numeric_limits<double>::infinity();
  if (f.vx_m_per_yr > 0.0) t = std::min(t, (behind_m * f.vD_per_yr / f.vx_m_per_yr + 1.0) / f.vD_per_yr);
  if (f.vy_m_per_yr > 0.0) t = std::min(t, (height_m * f.vD_per_yr / f.vy_m_per_yr + 1.0) / f.vD_per_yr);
  return t;
}

}  // namespace demla::dem

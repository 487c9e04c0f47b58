// What one event of a weathering cliff did (cliff_events.hpp): the moved discs, the crest on
// the rest profile, the mechanism's rear, the detached and remnant areas, the kind.
#include "demla/experiments/cliff_events.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>

#include "demla/experiments/cliff.hpp"

namespace demla::dem {

std::vector<std::uint8_t> has_intact_bond(const State& s) {
  std::vector<std::uint8_t> out(s.particles.size(), 0);
  const ContactStore& C = s.contacts;
  if (C.bond.empty()) return out;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] == static_cast<std::uint8_t>(BondState::intact)) out[C.i[c]] = out[C.j[c]] = 1;
  }
  return out;
}

namespace {

bool flagged(const std::vector<std::uint8_t>& by_id, std::uint32_t id) { return id < by_id.size() && by_id[id] != 0; }

// Strip k of the crest walk: [width - (k + 1) strip, width - k strip), counted from the back
// wall; -1 behind it.
std::ptrdiff_t strip_of(double x_m, const EventGeometry& g) {
  if (x_m >= g.width_m) return -1;
  return static_cast<std::ptrdiff_t>(std::floor((g.width_m - x_m) / g.strip_m));
}

// The crest's front: in s, per strip from the back, whether it holds a top-layer disc that is
// bonded and not excluded (excluded(p) for disc index p); walked from the back until two
// strips in a row lack one. NaN when the two back strips have none.
template <class Excluded> double crest_front_x_m(const State& s, const EventGeometry& g, const Excluded& excluded) {
  const ParticleStore& P = s.particles;
  const double top = surface_height_m(s, g.width_m - g.height_m, g.width_m, g.strip_m);
  const std::vector<std::uint8_t> bonded = has_intact_bond(s);
  const std::size_t strips = static_cast<std::size_t>(std::ceil(g.width_m / g.strip_m)) + 1;
  std::vector<double> front(strips, std::numeric_limits<double>::quiet_NaN());  // per strip: smallest crest-disc x
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!bonded[p] || !(P.y_m[p] + P.radius_m[p] > top - g.band_m) || excluded(p)) continue;
    const std::ptrdiff_t k = strip_of(P.x_m[p], g);
    if (k < 0 || static_cast<std::size_t>(k) >= strips) continue;
    if (!(front[std::size_t(k)] <= P.x_m[p])) front[std::size_t(k)] = P.x_m[p];
  }
  double x = std::numeric_limits<double>::quiet_NaN();
  int misses = 0;
  for (std::size_t k = 0; k < strips; ++k) {
    if (std::isnan(front[k])) {
      if (++misses >= 2) break;
      continue;
    }
    misses = 0;
    x = front[k];
  }
  return x;
}

}  // namespace

double crest_x_m(const State& s, const std::vector<std::uint8_t>& moved_before, const EventGeometry& g) {
  return crest_front_x_m(s, g, [&](std::uint32_t p) { return flagged(moved_before, s.particles.id[p]); });
}

EventMeasure measure_event(const State& start, const State& rest, const std::vector<std::uint32_t>& removed_ids,
                           const std::vector<std::uint8_t>& moved_before, const EventGeometry& g) {
  const ParticleStore& S = start.particles;
  const ParticleStore& R = rest.particles;
  // Where each disc was at the trial's start, by id.
  std::uint32_t n_ids = 0;
  for (std::uint32_t p = 0; p < S.size(); ++p) n_ids = std::max(n_ids, S.id[p] + 1);
  for (std::uint32_t p = 0; p < R.size(); ++p) n_ids = std::max(n_ids, R.id[p] + 1);
  std::vector<std::uint32_t> at_start(n_ids, std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t p = 0; p < S.size(); ++p) at_start[S.id[p]] = p;
  std::vector<std::uint8_t> moved(n_ids, 0);
  for (std::uint32_t id : removed_ids) {
    if (id < n_ids) moved[id] = 1;
  }
  EventMeasure m;
  for (std::uint32_t p = 0; p < R.size(); ++p) {
    const std::uint32_t q = at_start[R.id[p]];
    if (q == std::numeric_limits<std::uint32_t>::max()) continue;  // not in the start state: not this event's
    if (std::hypot(R.x_m[p] - S.x_m[q], R.y_m[p] - S.y_m[q]) > g.move_m) {
      moved[R.id[p]] = 1;
      m.left_in_place_ids.push_back(R.id[p]);
    }
  }
  std::sort(m.left_in_place_ids.begin(), m.left_in_place_ids.end());
  // The detached and remnant areas, from the start state's radii.
  const double bulk = 1.0 / (1.0 - g.porosity);
  for (std::uint32_t p = 0; p < S.size(); ++p) {
    if (!moved[S.id[p]]) continue;
    ++m.moved;
    const double a = std::numbers::pi * S.radius_m[p] * S.radius_m[p] * bulk;
    m.detached_area_m2 += a;
    if (flagged(moved_before, S.id[p])) m.remnant_area_m2 += a;
  }
  // The crest at rest: what moved now or before is not crest.
  m.crest_x_m = crest_front_x_m(rest, g, [&](std::uint32_t p) {
    return flagged(moved, R.id[p]) || flagged(moved_before, R.id[p]);
  });
  // The mechanism's rear: moved top-layer discs at the start, per strip.
  const double top0 = surface_height_m(start, g.width_m - g.height_m, g.width_m, g.strip_m);
  const std::size_t strips = static_cast<std::size_t>(std::ceil(g.width_m / g.strip_m)) + 2;
  std::vector<double> rear(strips, std::numeric_limits<double>::quiet_NaN());  // per strip: largest moved x
  for (std::uint32_t p = 0; p < S.size(); ++p) {
    if (!moved[S.id[p]] || !(S.y_m[p] + S.radius_m[p] > top0 - g.band_m)) continue;
    const std::ptrdiff_t k = strip_of(S.x_m[p], g);
    if (k < 0 || static_cast<std::size_t>(k) + 1 >= strips) continue;
    if (!(rear[std::size_t(k)] >= S.x_m[p])) rear[std::size_t(k)] = S.x_m[p];
  }
  for (std::size_t k = 0; k + 1 < strips; ++k) {
    if (!std::isnan(rear[k]) && !std::isnan(rear[k + 1])) {
      m.mechanism_rear_x_m = rear[k];
      break;
    }
  }
  return m;
}

std::string event_kind_of(double detached_area_over_H2, double remnant_fraction, double crest_move_over_H,
                          double strip_over_H, const EventKindRule& rule) {
  // A failure by its fresh part (what had not moved before): a new block that carries an
  // earlier failure's debris with it is a failure of the cliff; what is left is the debris's
  // event (a remnant) when mostly debris, else a slip.
  const double fresh_over_H2 = detached_area_over_H2 * (1.0 - remnant_fraction);
  const bool crest_moved = crest_move_over_H >= strip_over_H;
  if (fresh_over_H2 >= rule.min_failure_area_over_H2 && crest_moved && detached_area_over_H2 > 0.0) return "failure";
  if (detached_area_over_H2 > 0.0 && remnant_fraction > rule.max_remnant_fraction) return "remnant";
  return "slip";
}

std::string event_kind(const EventMeasure& m, double previous_crest_x_m, const EventGeometry& g, const EventKindRule& rule) {
  const double H2 = g.height_m * g.height_m;
  const double rf = m.detached_area_m2 > 0.0 ? m.remnant_area_m2 / m.detached_area_m2 : 0.0;
  return event_kind_of(m.detached_area_m2 / H2, rf, (m.crest_x_m - previous_crest_x_m) / g.height_m,
                       g.strip_m / g.height_m, rule);
}

double surface_crest_x_m(const State& s, const EventGeometry& g) {
  const ParticleStore& P = s.particles;
  const double top = surface_height_m(s, g.width_m - g.height_m, g.width_m, g.strip_m);
  const std::size_t strips = static_cast<std::size_t>(std::ceil(g.width_m / g.strip_m)) + 1;
  std::vector<double> high(strips, -std::numeric_limits<double>::infinity());  // per strip: highest top
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const std::ptrdiff_t k = strip_of(P.x_m[p], g);
    if (k < 0 || static_cast<std::size_t>(k) >= strips) continue;
    high[std::size_t(k)] = std::max(high[std::size_t(k)], P.y_m[p] + P.radius_m[p]);
  }
  std::ptrdiff_t last = -1;
  int misses = 0;
  for (std::size_t k = 0; k < strips; ++k) {
    if (!(high[k] > top - g.band_m)) {
      if (++misses >= 2) break;
      continue;
    }
    misses = 0;
    last = static_cast<std::ptrdiff_t>(k);
  }
  if (last < 0) return std::numeric_limits<double>::quiet_NaN();
  double x = std::numeric_limits<double>::quiet_NaN();
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (strip_of(P.x_m[p], g) != last || !(P.y_m[p] + P.radius_m[p] > top - g.band_m)) continue;
    if (!(x <= P.x_m[p])) x = P.x_m[p];
  }
  return x;
}

DetachedBonds detached_bonds(const State& onset, const std::vector<std::uint32_t>& moved_ids, double porosity) {
  const ParticleStore& P = onset.particles;
  const ContactStore& C = onset.contacts;
  std::uint32_t n_ids = 0;
  for (std::uint32_t p = 0; p < P.size(); ++p) n_ids = std::max(n_ids, P.id[p] + 1);
  std::vector<std::uint8_t> moved_id(n_ids, 0);
  for (std::uint32_t id : moved_ids) {
    if (id < n_ids) moved_id[id] = 1;
  }
  // Union-find over the disc indices of the onset state.
  std::vector<std::uint32_t> parent(P.size());
  for (std::uint32_t p = 0; p < P.size(); ++p) parent[p] = p;
  auto root = [&](std::uint32_t p) {
    while (parent[p] != p) p = parent[p] = parent[parent[p]];
    return p;
  };
  std::vector<std::uint8_t> holds(P.size(), 0);
  if (!C.bond.empty()) {
    for (std::uint32_t c = 0; c < C.size(); ++c) {
      if (C.bond[c] != static_cast<std::uint8_t>(BondState::intact) || !(C.c_mu_N_per_m[c] > 0.0)) continue;
      const std::uint32_t i = C.i[c], j = C.j[c];
      if (!moved_id[P.id[i]] || !moved_id[P.id[j]]) continue;
      holds[i] = holds[j] = 1;
      const std::uint32_t a = root(i), b = root(j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  const double bulk = 1.0 / (1.0 - porosity);
  DetachedBonds out;
  double bonded_area = 0.0;
  std::vector<double> area(P.size(), 0.0);
  std::vector<std::uint32_t> discs(P.size(), 0);
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!moved_id[P.id[p]]) continue;
    const double a = std::numbers::pi * P.radius_m[p] * P.radius_m[p] * bulk;
    ++out.moved;
    out.detached_area_m2 += a;
    if (holds[p]) bonded_area += a;
    const std::uint32_t r = root(p);
    area[r] += a;
    ++discs[r];
  }
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (discs[p] > 0 && area[p] > out.largest_cluster_area_m2) {
      out.largest_cluster_area_m2 = area[p];
      out.largest_cluster_discs = discs[p];
    }
  }
  out.bonded_fraction = out.detached_area_m2 > 0.0 ? bonded_area / out.detached_area_m2 : 0.0;
  return out;
}

std::string fronts_event_kind(const DetachedBonds& b, double height_m, double wedge_min_area_over_H2, double crest_move_m,
                              double strip_m) {
  if (b.moved == 0) return "none";
  const bool big = b.largest_cluster_area_m2 >= wedge_min_area_over_H2 * height_m * height_m;
  return big && crest_move_m >= strip_m ? "wedge" : "scratch";
}

double fronts_crest_move_m(double bonded_before_m, double bonded_after_m, double surface_before_m, double surface_after_m) {
  if (std::isfinite(bonded_before_m) && std::isfinite(bonded_after_m)) return bonded_after_m - bonded_before_m;
  return surface_after_m - surface_before_m;
}

}  // namespace demla::dem

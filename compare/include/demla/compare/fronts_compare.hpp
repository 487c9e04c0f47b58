#pragma once
// The DEM under the weathering fronts against the limit analysis of the same fronts (issue
// 24; `demla compare` on a cliff file with weathering.policy = "fronts"). The DEM's events
// (cliff.json's "fronts": time in years, crest at rest, kind scratch or wedge) and its retreat
// series beside the LA's failures in time (la::run_fronts_sequence on the same H, gamma, phi,
// beta = 90 deg and fronts; strong erosion, the LA's only one) and, where the bound ends on a
// cohesionless layer, its ravelling rates.
//
//  - WEDGES are paired by mechanism, as the uniform case's failures: a DEM wedge event with the
//    LA failure whose span of crest retreat (from the crest before it to the crest after)
//    overlaps its own, one to one, the largest overlaps first (none: unpaired; a small wedge
//    inside a large LA span leaves it to the wedge that moved the crest as far). A wedge's crest
//    is where the unmoved cliff begins, its BONDED crest (L_over_H), as a uniform failure's:
//    the LA's block is what moved, and a block still lying on the top (no erosion) keeps the
//    surface's crest forward. Without a bonded crest (NaN: a fully weathered top layer,
//    cliff_fronts.hpp) the wedge's crest is the SURFACE's (L_surface_over_H), which is kept
//    beside it in each pair. Errors are signed, (DEM - LA) / LA, in time and in L/H.
//  - SCRATCH retreat is a rate: the least-squares slope of the surface crest's retreat (m)
//    against time over the series points from the first event to the last one, beside the
//    fronts' own speeds (vx, the face's front; vy) and the LA's ravelling rates when it has them
//    (CohesionlessLayer: the face's D = 1 line at vx, the crest at vx + vy cot(phi)).
// Pure functions of their inputs; the report's keys: docs/formats/records.md.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/la/fronts_sequence.hpp"

namespace demla::compare {

// The LA scene of a fronts cliff: its H, gamma, phi (phi_deg: the judging one), beta = 90 deg,
// its fronts, `failures` failures at most, times up to the DEM's horizon (fronts.max_years).
la::FrontsScene la_fronts_scene(const dem::CliffSpec& spec, double phi_deg, int failures = 10);

struct FrontsPair {
  int dem_index = 0, la_index = 0;
  double dem_time_yr = 0.0, la_time_yr = 0.0, time_error_rel = 0.0;
  double dem_L_over_H = 0.0, la_L_over_H = 0.0, L_error_rel = 0.0;  // the wedge's crest (header)
  double dem_L_surface_over_H = 0.0, L_surface_error_rel = 0.0;    // the surface's crest, beside it
  double overlap_over_H = 0.0;  // of the two retreat spans
};
// The crest a DEM event is paired by: its bonded crest's L/H when it has one (not NaN), else
// its surface crest's.
double wedge_crest_over_H(double bonded_L_over_H, double surface_L_over_H);
// The DEM wedges and LA failures paired by their retreat spans' overlap (header), by DEM index.
std::vector<FrontsPair> pair_fronts_wedges(const std::vector<dem::CliffFrontsEventEntry>& dem,
                                           const la::TimedSequenceResult& la);

struct FrontsRate {
  double crest_m_per_yr = 0.0;   // the DEM surface crest's retreat rate; NaN: fewer than 2 points
  double from_yr = 0.0, to_yr = 0.0;
  int points = 0;
};
// The DEM's crest retreat rate (header): series points with first event's time <= t <= last's.
FrontsRate dem_retreat_rate(const std::vector<dem::CliffFrontsEventEntry>& events,
                            const std::vector<dem::CliffRetreatPointEntry>& series, double height_m);

// The report's fronts blocks ("fronts", "dem_fronts", "la_fronts", "fronts_pairs",
// "fronts_rates") of a run's record and the LA's result.
nlohmann::json fronts_comparison_json(const dem::CliffSpec& spec, const dem::CliffFrontsEntry& dem,
                                      const la::FrontsScene& scene, const la::TimedSequenceResult& la);

}  // namespace demla::compare

#pragma once
// The geometry that links a DEM cliff state to limit analysis: dem_surface() (the soil
// surface as a polyline), dem_profile() (that polyline as a la::Profile), bound_on_dem_profile()
// (the critical mechanism of the DEM's own profile), fit_log_spiral() (an onset's failure
// surface as a log spiral) and spiral_fields() (a mechanism's spiral in the same fields).
// FRAME AND UNITS: the LA frame, origin at the toe of the ORIGINAL cliff (x_face, y_ground of
// dem::derive), x into the soil, y up, lengths over H (`_over_H`); angles as la::LogSpiral
// (theta clockwise from +x about the centre, r = r0 exp((theta - theta0) tan_phi), theta0 the
// upper exit, thetah > theta0 the lower). The rules in full: docs/design.md, "The DEM's own
// profile and the fitted spiral"; the report's fields: docs/formats/records.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "demla/experiments/cliff.hpp"
#include "demla/dem/state.hpp"
#include "demla/la/critical.hpp"
#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"

namespace demla::compare {

enum class SurfaceMaterial { bonded, all };

struct SurfaceOptions {
  SurfaceMaterial material = SurfaceMaterial::bonded;
  double sample_over_r_min = 1.0;     // envelope sample spacing / r_min, > 0
  double simplify_over_r_max = 1.0;   // Douglas-Peucker tolerance / r_max, >= 0 (0: none)
  double top_band_over_r_max = 2.0;   // crest: samples behind it above y_top - this r_max, > 0
  double ground_band_over_r_max = 1.0;  // toe: samples before it below this r_max, > 0
  double closing_over_r_max = 1.0;    // pore filling: flat closing half-width / r_max, >= 0
};

// The soil surface of a state in the LA frame: the upper envelope of the counted discs (by
// default those with an intact bond) sampled at every disc's edges, its pores closed over
// closing_over_r_max, the top level from the last H before the back wall, crest and toe by
// their bands, the face between simplified by Douglas-Peucker; the polyline runs from the
// left wall along y = 0 to the toe, up the face to the crest, along y_top to the back wall
// (docs/design.md, "The surface rule"). ok = false (with a message) when no disc counts, or no
// crest or toe can be found; never throws for a bad state (a bad spec throws as dem::derive).
struct DemSurface {
  bool ok = false;
  std::string message;
  std::vector<la::Vec2> polyline_over_H;  // front start, toe, face vertices, crest, back end
  std::size_t toe_index = 1;              // index of the toe in polyline_over_H
  std::size_t crest_index = 0;            // index of the crest
  std::vector<la::Vec2> envelope_over_H;  // the raw envelope samples, x increasing
  double top_level_over_H = 0.0;          // y_top
  std::uint32_t discs_used = 0;           // discs counted as material
  la::Vec2 toe_over_H() const { return polyline_over_H[toe_index]; }
  la::Vec2 crest_over_H() const { return polyline_over_H[crest_index]; }
  // Envelope height at x by linear interpolation between samples; NaN outside their range.
  double height_at(double x_over_H) const;
};
DemSurface dem_surface(const dem::CliffSpec& spec, const dem::State& state, const SurfaceOptions& options = {});

// The surface as a la::Profile in H units (height = y_top): pieces front ground (one segment,
// lengthened to max_front_offset_over_H + 2 in front of the toe), the face segments, the top
// (lengthened to 2 x the room the search needs behind the crest, as la::initial_profile and
// la::run_failure_sequence do: the LA's soil continues past the DEM's walls). Throws
// std::invalid_argument when !surface.ok (with its message).
la::Profile dem_profile(const DemSurface& surface, const la::SearchOptions& options = {});

// The critical mechanism of the DEM's own profile, by la::find_critical_mechanism(profile,
// tan(phi of the spec: the MACRO phi), reference height 1 (H units), options): the same call
// and admissibility rules as la::run_failure_sequence (a lower exit at the toe level or
// higher, Admissibility::below_toe_level). L_over_H as la::FailureRecord::L_over_H: the upper
// exit's x (the new crest) minus the original face x (0), over H. WHICH STATE: before failure
// 1, the prepared cliff; before failure k > 1, the REST checkpoint of failure k - 1; never an
// onset (the bonded rule already drops discs of the moving block there).
struct DemBound {
  bool found = false;
  std::string message;            // why not found, or empty
  double c_over_gammaH = 0.0;     // the profile's critical c / (gamma H)
  double L_over_H = 0.0;
  la::Mechanism mechanism;        // LA frame, H units
  std::string pass;               // the governing search pass ("toe", "face", "below_toe")
  bool at_search_bound = false;
  std::size_t profile_points = 0;  // vertices of the LA profile's chain (pieces + 1)
  int evaluations = 0;
  double seconds = 0.0;
  DemSurface surface;
};
DemBound bound_on_dem_profile(const dem::CliffSpec& spec, const dem::State& state,
                              const la::SearchOptions& options = {}, const SurfaceOptions& surface_options = {});

// A log spiral in the report's fields (report.json's "mechanism" / "spiral_fit").
struct SpiralFields {
  la::Vec2 centre_over_H{0.0, 0.0};
  double r0_over_H = 0.0;
  double theta0_rad = 0.0;
  double thetah_rad = 0.0;
  double tan_phi = 0.0;
};
// A mechanism's spiral with lengths divided by length_unit_m (1 for a mechanism already in H
// units, as DemBound's; H for la::FailureRecord::mechanism, which is in metres).
SpiralFields spiral_fields(const la::Mechanism& m, double length_unit_m = 1.0);

// FIT OF THE DEM FAILURE SURFACE AT AN ONSET (fit_log_spiral): the failing block is the
// connected group of moving discs (speed above moving_fraction of the largest) with the largest
// sum of r^2 v^2; a rigid rotation fitted to its velocities (outliers dropped once) gives the
// centre, unless it lies beyond max_centre_over_H (a sliding block: omega = 0); the interface
// is the contact points of moving and still discs; the spiral of growth tan_phi (the macro phi)
// is fitted to it in ln r about that centre (centre_from "rotation") or about the centre that
// fits best with half the block inside ("geometry"); theta0 and thetah where it leaves the
// soil (SurfaceMaterial::all). Steps in full: docs/design.md, "The DEM's own profile and the
// fitted spiral".
struct SpiralFitOptions {
  double moving_fraction = 0.1;
  double outlier_fraction = 0.5;
  double max_centre_over_H = 5.0;
  std::uint32_t min_moving = 5;
  std::uint32_t min_points = 5;
  SurfaceOptions surface{SurfaceMaterial::all};  // for the exits (theta0, thetah)
};
// ok = false with a message (never a throw, never NaN in the fields) when: no disc, no motion,
// fewer than min_moving moving discs in the block, fewer than min_points interface points, no
// centre keeping the block inside, or no exit found.
struct SpiralFit {
  bool ok = false;
  std::string message;
  la::Vec2 centre_over_H{0.0, 0.0};  // the spiral's centre
  double r0_over_H = 0.0;
  double theta0_rad = 0.0;
  double thetah_rad = 0.0;
  double tan_phi = 0.0;
  double rms_over_H = 0.0;
  std::uint32_t points = 0;            // interface points fitted
  std::string centre_from;             // "rotation" or "geometry" (above)
  la::Vec2 upper_exit_over_H{0.0, 0.0};  // the spiral at theta0 (on the top)
  la::Vec2 lower_exit_over_H{0.0, 0.0};  // the spiral at thetah
  double omega_rad_per_s = 0.0;        // rigid rotation rate (< 0: clockwise; 0: a translation)
  la::Vec2 rotation_centre_over_H{0.0, 0.0};  // its centre (0, 0 for a translation)
  double rotation_rms_rel = 0.0;       // rms velocity residual of the rigid fit / rms speed
  std::uint32_t moving_particles = 0;  // the block's moving discs used in the rigid fit
  std::vector<la::Vec2> boundary_over_H;  // the interface points (LA frame)
  SpiralFields fields() const { return {centre_over_H, r0_over_H, theta0_rad, thetah_rad, tan_phi}; }
};
SpiralFit fit_log_spiral(const dem::CliffSpec& spec, const dem::State& onset_state, double tan_phi,
                         const SpiralFitOptions& options = {});

// ---- The onset figure (the paper's figure 21; compare/src/dem_profile_figure.cpp) ----------
// onset_spiral_figure writes, in dir/gnuplot: <stem>_discs.dat (x y r broken, LA frame, H
// units), <stem>_arrows.dat (the velocities at velocity_arrows' fixed scale, of the discs
// not slower than its floor), <stem>_la.dat and <stem>_fit.dat (the two spirals from theta0
// to thetah), <stem>_interface.dat (the fit's interface points), <stem>.gp (the plot) and
// <stem>_render.gp, then runs gnuplot there (compare::run_program: no shell), which writes
// dir/<stem>.png and dir/<stem>.svg (and its log, dir/gnuplot/<stem>_gnuplot.log).
// The discs are coloured by bond state (intact: every bond of the disc intact or never
// bonded; broken: at least one of its bonds broken), the window is the cliff near the face.

// The velocity arrows of the cliff's figures (this onset figure and demla cliff's), at one
// scale fixed by the scene, not by the fastest disc, so a cliff at rest shows short arrows or
// none: the reference speed is the rest test's limit (cliff.hpp: at rest once no disc moved
// more than rest_move_over_r_max r_max over rest_window_crossings P-wave crossings of H),
//   v_ref = rest_move_over_r_max r_max / (rest_window_crossings H / c_p),
// drawn as an arrow of 2 r_max (a disc's diameter); a disc slower than v_ref / 10 gets none.
struct VelocityArrows {
  double reference_speed_m_per_s = 0.0;
  double reference_length_m = 0.0;  // 2 r_max
  double min_speed_m_per_s = 0.0;   // reference / 10
  // The arrow of a velocity v is v x this (s).
  double seconds() const { return reference_length_m / reference_speed_m_per_s; }
  // The legend's entry: "velocity: an arrow of 2 r_max is 0.73 m/s, the limit of the rest test".
  std::string key() const;
};
VelocityArrows velocity_arrows(const dem::CliffSpec& spec);

// la_spiral: the limit-analysis mechanism's spiral (spiral_fields(FailureRecord::mechanism,
// H), or of DemBound::mechanism); drawn when r0_over_H > 0. fit: drawn when fit.ok.
// ok = false (with a message; the data and scripts are written anyway) when gnuplot is
// missing or fails; throws std::runtime_error when dir cannot be written.
struct FigureResult {
  bool ok = false;
  std::string message;
  std::filesystem::path png, svg;
};
FigureResult onset_spiral_figure(const std::filesystem::path& dir, const std::string& stem, const std::string& title,
                                 const dem::CliffSpec& spec, const dem::State& state, const SpiralFields& la_spiral,
                                 const SpiralFit& fit);

}  // namespace demla::compare

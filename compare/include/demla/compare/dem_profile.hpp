#pragma once
// The geometry that links a DEM cliff state to limit analysis (report.json: docs/formats/records.md):
//  - dem_surface(): the current soil surface of a DEM cliff as a polyline in the LA frame;
//  - dem_profile(): that polyline as a la::Profile (front ground, face, top);
//  - bound_on_dem_profile(): the critical log-spiral mechanism of the DEM's own profile;
//  - fit_log_spiral(): the DEM failure surface of an onset's velocity field as a log spiral;
//  - spiral_fields(): a la::Mechanism's spiral in the same fields, to report both side by side.
//
// FRAME AND UNITS (COMPARE_SCHEMA.md): the LA frame, origin at the toe of the ORIGINAL cliff
// (x_face, y_ground of dem::derive), x into the soil (to the right in the DEM frame: the soil
// is behind the face at x > x_face, so no mirroring), y up, lengths over H (`_over_H`):
// x_la = (x - x_face) / H, y_la = (y - y_ground) / H. Angles as la::LogSpiral: theta measured
// CLOCKWISE from +x about the spiral's centre, point = centre + r (cos theta, -sin theta),
// r = r0 exp((theta - theta0) tan_phi); a failure spiral runs from theta0 (upper exit, on the
// top) to thetah > theta0 (lower exit, on the face, the toe or the ground).
//
// THE SURFACE RULE (dem_surface):
//  1. Material: by default (SurfaceMaterial::bonded) only discs with at least one intact bond
//     (BondState::intact). Why: the limit analysis with strong erosion models the soil left
//     after each failure as cohesive material only; a disc whose bonds all broke is debris
//     (strong erosion deletes the falling wedge, but a wedge that stops within the erosion
//     distance stays, and a loose disc may rest on the face or the front ground), and counting
//     it would give the LA a cohesive buttress the DEM does not have. A state without bond
//     arrays (contacts.bond empty: nothing was ever bonded, so nothing detached) counts every
//     disc. SurfaceMaterial::all counts every disc present.
//  2. The upper envelope of the union of those discs over the whole width [0, W]: at
//     abscissa x, the highest point y_c + sqrt(r^2 - (x - x_c)^2) of the discs covering x,
//     sampled every sample_over_r_min * r_min (lambda-scaled radii) and at every disc's centre
//     and edges x_c -+ r (and just outside them), so a face, which is a jump of the envelope
//     at a disc's edge, stays exactly vertical (a regular grid alone tilts it over one sample:
//     beta = 89.1 deg at r_min = 0.015 H cost 2.4 % of c/(gamma H) on a lattice cliff; a strip
//     rule of width 2 r_max, as surface_height_m uses, would tilt it over 2 r_max). Samples
//     covered by no disc are skipped. Then a flat closing of half-width closing_over_r_max *
//     r_max: y(x) = min(highest envelope point within that distance on the left, on the
//     right). It fills the V-shaped pores between neighbouring discs (up to r deep: left in,
//     they notch the face and the LA search rejects the mechanisms that graze them) and keeps
//     every step where it is (a face stays vertical, a crest and a toe sharp).
//     OVERHANGS: the envelope is a function y(x): material under an overhang is filled in (the
//     LA profile is then the overhang's vertical shadow). A bonded overhang of a DEM face is a
//     few discs at most; the error it makes is the overhang's size.
//  3. Levels: the top level y_top = the mean over strips of width 2 r_max in the last H before
//     the back wall of the highest envelope point per strip (the highest disc top, as
//     dem::surface_height_m; the intact cliff: the top wall). The front ground is the level
//     y_la = 0 (y_ground, the front-ground wall: the foundation's disc tops touched it).
//  4. Crest: the smallest sample x such that every sample behind it lies above y_top -
//     top_band_over_r_max * r_max (the crest of intact material within 2 r_max of the top, as
//     the cliff's L at rest). Toe: the largest sample x in front of the crest such that every
//     sample in front of it lies below ground_band_over_r_max * r_max. A pit below y = 0
//     between the toe and the crest (a failure that dug under the toe) is part of the face;
//     in front of the toe the ground is the level y = 0 whatever the discs there (the LA's
//     front ground: soil to any depth below that level).
//  5. The face = (toe, 0), the samples between, (crest, y_top); each y clamped to <= y_top
//     (a lip above the top level is cut to it); simplified by Douglas-Peucker to
//     simplify_over_r_max * r_max (the envelope's pores are r deep: they carry no information
//     at the scale of the mechanism, and each profile vertex costs the LA search time).
//  The polyline: the front-ground start (the left wall, x_la = -x_face / H, y = 0), the toe,
//  the simplified face, the crest, the back end (the back wall, y_top).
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

// The soil surface of a state in the LA frame (header comment). ok = false (with a message)
// when no disc counts, or no crest or toe can be found; never throws for a bad state (a bad
// spec throws as dem::derive does).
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
// exit's x (the new crest) minus the original face x (0), over H.
// WHICH STATE: before failure 1, the prepared cliff (the run file's last checkpoint; the first
// onset's state has nearly the same surface); before failure k > 1, the REST checkpoint of
// failure k - 1. Not an onset: there the block's bonds are breaking and the bonded rule
// already drops discs of the moving block (at the small cliff's second onset the profile
// has a notch where the block is). The DEM cliff's top settles under gravity (0.958 H at
// lambda = 400), so the bound before failure 1 is below LA's 0.1377 by about that much.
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

// A log spiral in the report's fields (COMPARE_SCHEMA.md "mechanism" / "spiral_fit").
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

// FIT OF THE DEM FAILURE SURFACE AT AN ONSET (fit_log_spiral):
//  1. Moving discs: speed above moving_fraction (10 %) of the largest (as cliff.hpp's onset);
//     of them, the failing block: the connected group (neighbours: gap below r_min) with the
//     largest sum of r^2 v^2. At an onset the bond breakage shakes discs all over the cliff
//     above 10 % of the largest speed (the small cliff's first onset: ~80 of 175 "moving"
//     discs, far behind the block); they would spoil the fit and count neither as moving nor
//     as still.
//  2. Rigid rotation v = omega z x (p - c) fitted by least squares to the block's velocities
//     (linear in omega, omega c_x, omega c_y); the discs whose velocity differs from the fit
//     by more than outlier_fraction of their own speed are dropped and the fit done again
//     once. omega < 0 is a clockwise rotation (a block leaving the face). A centre farther
//     than max_centre_over_H from the block is no centre: the block slides (a translation,
//     the limit of a rotation about a centre at infinity; the small cliff's first onset at
//     lambda = 400 is such a sliding wedge), omega = 0 is reported and the reference motion
//     of the outlier test is the mean velocity.
//  3. The interface: one point per pair (moving disc, still disc touching it: gap below
//     r_min), at their contact point. It is the failure surface (and, at the top and the toe,
//     a disc or two of the surfaces beside it).
//  4. The spiral of growth tan_phi (the macro phi: the LA's normality) about a centre C:
//     ln r = ln A + theta tan_phi, ln A the mean of ln r_i - theta_i tan_phi over the
//     interface (least squares with the slope fixed). C = the rotation centre when there is
//     one and at least half the block's discs lie inside that spiral (centre_from =
//     "rotation"); else the centre within max_centre_over_H of the interface that minimises
//     the variance of ln r_i - theta_i tan_phi with at least half the block inside (shrinking
//     grids; centre_from = "geometry"). rms_over_H = rms of r_i - r(theta_i).
//  5. theta0: where the spiral, followed from the interface's smallest angle towards smaller
//     angles, leaves the soil (the onset state's envelope, dem_surface's rule): the upper exit
//     on the top; thetah: from the largest angle towards larger ones (the face, the toe or the
//     ground in front). r0 = A exp(theta0 tan_phi). Below the toe level the foundation is
//     soil that does not move: a spiral through the toe would run on in it, so the walk also
//     stops at a floor, the lowest moving disc's bottom or the toe level, whichever is lower
//     (a DEM block reaching under the toe: its spiral is cut at its lowest moving disc).
//     The exits use SurfaceMaterial::all by default: at an onset nothing has been eroded yet,
//     and the discs of the slip surface whose bonds all broke are still soil there.
// ok = false with a message (never a throw, never NaN in the fields) when: no disc, no motion,
// fewer than min_moving moving discs in the block, fewer than min_points interface points, no
// centre keeping the block inside, or no exit found.
struct SpiralFitOptions {
  double moving_fraction = 0.1;
  double outlier_fraction = 0.5;
  double max_centre_over_H = 5.0;
  std::uint32_t min_moving = 5;
  std::uint32_t min_points = 5;
  SurfaceOptions surface{SurfaceMaterial::all};  // for the exits (step 5)
};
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
  std::string centre_from;             // "rotation" or "geometry" (step 4)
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
// la_spiral: the limit-analysis mechanism's spiral (spiral_fields(FailureRecord::mechanism,
// H), or of DemBound::mechanism); drawn when r0_over_H > 0. fit: drawn when fit.ok.
// ok = false (with a message; the data and scripts are written anyway) when gnuplot is
// missing or fails; throws std::runtime_error when dir cannot be written.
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

struct FigureResult {
  bool ok = false;
  std::string message;
  std::filesystem::path png, svg;
};
FigureResult onset_spiral_figure(const std::filesystem::path& dir, const std::string& stem, const std::string& title,
                                 const dem::CliffSpec& spec, const dem::State& state, const SpiralFields& la_spiral,
                                 const SpiralFit& fit);

}  // namespace demla::compare

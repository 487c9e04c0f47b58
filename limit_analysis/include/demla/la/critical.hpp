#pragma once
// The critical mechanism of a profile: the admissible log-spiral mechanism that needs the
// largest cohesion, c / (gamma H) = max over mechanisms of first moment / (H * integral r^2
// dtheta), found by bounded global searches ("toe", "face", "below_toe" passes over a
// log-scaled box of lower exit, upper exit and turn angle) each polished by a local one.
// Computed in units of the reference height H (results do not depend on H); mechanisms are
// returned in metres. Inadmissible mechanisms score a graded penalty <= -1; a search that
// finds none gave up (not a proof that none exists); an optimum on an outer bound of the
// largest box is flagged (at_search_bound); the supremum may lie at infinity (phi = 0, kh = 0)
// or nowhere finite (kh > tan(phi)): Extent. The search in full: docs/design.md, "The
// critical-mechanism search as built".
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "demla/la/mechanism.hpp"
#include "demla/la/optimizer.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// When to search the below-toe family (lower exit on the front ground, spiral under the toe).
enum class BelowToe { never, straight_only, always };

// A vertical crack behind every mechanism (mechanism.hpp, make_cracked_mechanism): its depth is
// given, or the most critical one is searched for (an outer search over the depth: a scan of
// depth_scan_points depths in [0, H), then Brent's method about the best); open, or against a
// tension cut-off T (tension_over_c = T / c, or tension_over_gammaH = T / (gamma H)).
enum class CrackMode { none, given_depth, free_depth };
std::string_view to_string(CrackMode m);
struct CrackSearch {
  CrackMode mode = CrackMode::none;  // none: today's search, bit for bit
  double depth_over_H = 0.0;         // given_depth: d / H, [0, 1)
  double tension_over_c = 0.0;       // T / c, >= 0 (0 and tension_over_gammaH 0: an open crack)
  double tension_over_gammaH = 0.0;  // T / (gamma H), >= 0
  int depth_scan_points = 20;        // free_depth: depths i / n H, i = 0 .. n - 1, n in [2, 1000]
};

struct SearchOptions {
  // Algorithms, tolerances, the local budget, and the global budget of the 3-parameter
  // passes (face, below-toe).
  OptimizerOptions optimizer;
  int toe_global_evaluations = 150;        // global budget of the 2-parameter toe pass, [1, 1e7]
  double min_face_fraction = 1e-4;         // closest lower exit to the crest / face length, (0, 1)
  double min_exit_offset_over_depth = 1e-3;  // upper-exit range behind the crest, relative to the
  double max_exit_offset_over_depth = 2.0;   //   lower exit's depth: 0 < min < max <= 10
  double min_front_offset_over_H = 1e-3;   // below-toe exit range in front of the toe, relative
  double max_front_offset_over_H = 5.0;    //   to H: 0 < min < max <= 10 (deep circles: 5.55 at phi = 0)
  double min_span_rad = 1e-3;              // spiral turn angle range, 0 < min < max < pi
  double max_span_rad = 3.0;              //   (deep below-toe circles turn by ~2.4 rad)
  BelowToe below_toe = BelowToe::always;
  int max_widenings = 3;                   // wider searches when nothing is found, [0, 10]
  int max_box_growths = 6;                 // tenfold growths of the outer size bounds, [0, 8]
  // Pseudo-static seismic coefficient: a horizontal body force kh * gamma per unit volume,
  // towards the face (-x), in every mechanism's work equation; [0, 1). Not a search setting
  // but a load: it is here because every evaluation of the search needs it. kh = 0 gives
  // the static results bit for bit.
  double kh = 0.0;
  // A crack behind the mechanisms (a load-free geometry option: none by default).
  CrackSearch crack;

  void validate() const;  // throws std::invalid_argument naming the field and range
};

// One search pass and its polished best.
struct PassResult {
  std::string pass;              // "toe", "face" or "below_toe"
  bool searched = false;
  bool found = false;            // an admissible mechanism was found
  OptimizeResult global;         // the global pass (over 2 or 3 coordinates)
  OptimizeResult local;          // the local polish (3 coordinates)
  Mechanism mechanism;
  double c_over_gammaH = 0.0;
  bool at_search_bound = false;  // the best point sits on a bound of the search box (an outer size
                                 //   bound: of the largest box searched)
  double box_growth = 1.0;       // the outer size bounds of the box it was found in, over the options'
  int evaluations() const { return global.evaluations() + local.evaluations(); }
};

// Where the supremum of c / (gamma H) over the admissible mechanisms lies.
enum class Extent {
  finite,         // at a mechanism of finite size: CriticalResult::mechanism
  infinite_size,  // approached only as mechanisms grow without bound (phi = 0, kh = 0, when the
                  //   deep-circle limit exceeds every finite mechanism found): c_over_gammaH is
                  //   that limit; mechanism is the best finite one found, which needs less
  unbounded,      // no finite value: kh > tan(phi), the level ground itself fails (nothing searched)
};
std::string_view to_string(Extent e);

struct CriticalResult {
  bool found = false;
  Extent extent = Extent::finite;
  Mechanism mechanism;             // the governing mechanism (see extent)
  double c_over_gammaH = 0.0;      // its critical c / (gamma H) (extent infinite_size: the limit)
  double block_area_over_H2 = 0.0;  // its block's area / H^2
  int widenings = 0;               // how many times the box was widened (0: the first box)
  std::string pass;                // which pass found it
  bool at_search_bound = false;    // the governing optimum is on an outer search bound
  PassResult toe;
  PassResult face;
  PassResult below_toe;
  int evaluations = 0;             // objective evaluations over all passes and attempts
  double box_growth = 1.0;         // the largest growth of the outer size bounds searched
  double crack_depth_over_H = 0.0;  // the governing mechanism's crack depth / H (0: none)
  int crack_depth_searches = 0;     // free_depth: searches at a given depth run (scan and Brent)
  bool crack_depth_at_bound = false;  // free_depth: the best depth is the largest searched (-> H)
  // The profile the mechanisms lie on, when the search lengthened the input's front ground or
  // top to hold a grown box (in metres; every other piece is the input's); else the input.
  std::optional<Profile> lengthened_profile;
  // No admissible mechanism found in any box tried (the search gave up; one may exist).
  bool gave_up() const { return !found && !optimizer_failed() && extent != Extent::unbounded; }
  // True when any pass's optimiser reported an error.
  bool optimizer_failed() const {
    return toe.global.failed() || toe.local.failed() || face.global.failed() || face.local.failed() ||
           below_toe.global.failed() || below_toe.local.failed();
  }
  const PassResult& governing() const { return pass == "face" ? face : pass == "below_toe" ? below_toe : toe; }
};

// reference_height_m: the H of c / (gamma H) (the original cliff height); tan_phi >= 0.
CriticalResult find_critical_mechanism(const Profile& profile, double tan_phi, double reference_height_m,
                                       const SearchOptions& options);

// The dissipation per unit reference cohesion c_ref and unit angular velocity of a cohesion that
// varies in space (fronts.hpp, field_r2_integral): called with a mechanism in units of the
// reference height H (the search's units), it returns the integral of (c / c_ref) r^2 dtheta
// along its spiral in units of H^2 (> 0 where c > 0 somewhere on the spiral).
using DissipationField = std::function<double(const Mechanism& mechanism_over_H)>;

// The same search with the dissipation of a cohesion field: c_over_gammaH is then the reference
// cohesion c_ref / (gamma H) at which the profile fails, max over mechanisms of work moment /
// (H * field dissipation), and each mechanism's c_over_gamma_m is c_ref / gamma (its
// dissipation_m2 stays the closed-form integral of r^2 dtheta). No deep-circle limit is taken
// (Extent::infinite_size is never returned); cracks are refused (search.crack.mode must be
// none: std::invalid_argument). With the dissipation of a uniform field, c_ref times the
// closed form, the result is find_critical_mechanism's above (to rounding).
CriticalResult find_critical_mechanism(const Profile& profile, double tan_phi, double reference_height_m,
                                       const SearchOptions& options, const DissipationField& dissipation);

// The supremum of c / (gamma H) over circles (phi = 0, kh = 0) growing without bound under a
// profile whose top lies height_over_H above its front ground: the work of the soil above the
// front ground level over the dissipation tends to max_a sin^2(a) / (4 a) height_over_H
// (tan a = 2 a): 0.181153 for a straight slope, gamma H / c = 5.5202 (Taylor's 5.52).
double deep_circle_c_over_gammaH(double height_over_H);

// The mechanism at a point of the first search box (for diagnostics and independent checks),
// on the profile as given (in metres: its moments grow as H^3).
MechanismTrial mechanism_at(const Profile& profile, double tan_phi, const SearchOptions& options, bool below_toe,
                            std::span<const double> x);

}  // namespace demla::la

#pragma once
// The log-spiral upper bound for practice: the factor of safety of a straight slope, its
// critical height, and stability charts (Chen's gamma H / c against beta for each phi).
// Built on the first failure of run_failure_sequence (sequence.hpp), so every answer uses
// the same search as `demla bound` and a chart point equals a single run bit for bit.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"

namespace demla::la {

// A straight slope with its strength, for the practice quantities. Plain data, validated once.
struct SlopeInput {
  double phi_deg = 34.0;                 // friction angle, [0, 90)
  double beta_deg = 90.0;                // face angle, (phi - atan(kh), 90]; for the factor of safety, (0, 90]
  double height_m = 40.0;                // H, > 0 (unused by critical_height)
  double unit_weight_N_per_m3 = 20.0e3;  // gamma, > 0
  double cohesion_Pa = 0.0;              // c, >= 0
  SearchOptions search;

  // Throws std::invalid_argument("<field> = <value>: must be <range>"), also when gamma H or
  // c / (gamma H) is not a normal number.
  void validate() const;
};

// The first failure of an intact straight slope: N = critical c / (gamma H), its mechanism
// in units of H (H = 1), the retreat L / H. extent infinite_size: found, c_over_gammaH the
// supremum (phi = 0: circles deepening without bound), no mechanism (L_over_H = 0, pass
// "deep_circle"); extent unbounded (kh > tan(phi)): not found, no value.
struct FirstFailure {
  bool found = false;
  Extent extent = Extent::finite;
  double c_over_gammaH = 0.0;
  double L_over_H = 0.0;
  Mechanism mechanism;        // in units of H
  std::string pass;           // the search pass that governs ("toe", "below_toe", ...)
  bool at_search_bound = false;
  int evaluations = 0;
  StopReason stop = StopReason::completed;
  std::string message;        // why nothing was found, when found is false
};
FirstFailure first_failure(double phi_deg, double beta_deg, const SearchOptions& search = {});

// How the factor of safety was fixed. With a horizontal seismic coefficient kh
// (SearchOptions::kh) the resultant body force is turned by psi = atan(kh), and F lies between
// two limits:
//   F >= tan(phi) / tan(beta + psi): the infinite slope, pseudo-static (a slab along the face:
//        normal force W (cos beta - kh sin beta), driving force W (sin beta + kh cos beta));
//        with c = 0, F is that value (0 when beta + psi >= 90 deg); phi_F may exceed beta;
//   F <= tan(phi) / kh: beyond it tan(phi_F) < kh and the level ground itself fails, whatever
//        its cohesion (mechanisms of unbounded size); at phi = 0 with kh > 0, F = 0.
enum class FactorLimit {
  root,            // the strength-reduction root (a mechanism of the slope is just critical)
  infinite_slope,  // c = 0: tan(phi) / tan(beta + atan(kh)), a slab along the face
  level_ground,    // kh > 0: tan(phi) / kh, where the level ground fails (mechanisms of unbounded size)
};

// Factor of safety (strength reduction, the usual definition in slope stability): the F for
// which the reduced strengths c / F and tan(phi_F) = tan(phi) / F are just critical:
//     c / (F gamma H) = N(phi_F, beta),   N = critical c / (gamma H) of the intact slope.
// The left side falls and N rises with F, so the root is unique. F > 1: stable; F < 1: the
// slope fails at its own strengths.
struct FactorOfSafetyResult {
  bool found = false;
  double factor = 0.0;                // F
  FactorLimit limit = FactorLimit::root;
  double phi_factored_deg = 0.0;      // atan(tan(phi) / F): the just-critical friction (above phi when F < 1)
  double cohesion_factored_Pa = 0.0;  // c / F: the just-critical cohesion (above c when F < 1)
  FirstFailure critical;              // the critical mechanism at the factored strengths (limit root)
  FirstFailure at_own_strength;       // the first failure at phi itself: N(phi, beta) (not searched
                                      //   when beta + atan(kh) <= phi: no cohesion is needed)
  double critical_cohesion_Pa = 0.0;  // N(phi, beta) gamma H: the cohesion at which the slope
                                      // fails with its own phi (first failure of weathering); 0
                                      // when none is needed or none suffices (at_own_strength.extent
                                      // unbounded: kh > tan(phi))
  int iterations = 0;                 // root-finding iterations (first-failure searches)
  int evaluations = 0;                // objective evaluations over all searches
  std::string message;                // one line: how F was found, or why it was not
};
FactorOfSafetyResult factor_of_safety(const SlopeInput& input);

// Critical height: H_cr = c / (gamma N(phi, beta)) (N does not depend on H: the bound is
// similar in H for a straight slope).
struct CriticalHeightResult {
  bool found = false;
  double height_m = 0.0;       // H_cr
  double gammaH_over_c = 0.0;  // the stability number 1 / N
  FirstFailure first;          // in units of H_cr
  std::string message;
};
// height_m of the input is ignored.
CriticalHeightResult critical_height(const SlopeInput& input);

// A chart: gamma H / c of the intact slope over a grid of phi and beta.
struct ChartGrid {
  std::vector<double> phi_deg;   // each in [0, 90)
  std::vector<double> beta_deg;  // each in (0, 90]
  SearchOptions search;
  int threads = 0;               // worker threads; 0 = every core
  // Called after each point with (points done, points in all), from the worker threads but
  // never two calls at once; may be empty.
  std::function<void(std::size_t, std::size_t)> progress;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct ChartPoint {
  double phi_deg = 0.0;
  double beta_deg = 0.0;
  bool applicable = false;  // beta + atan(kh) > phi (else the slope stands without cohesion: no value)
  FirstFailure first;       // when applicable (first.extent unbounded: kh > tan(phi), no value)
  double gammaH_over_c() const { return first.found ? 1.0 / first.c_over_gammaH : 0.0; }
};

struct ChartResult {
  std::vector<ChartPoint> points;  // phi-major: points[i * beta.size() + j]
  double wall_time_s = 0.0;
  int threads_used = 1;
  int evaluations = 0;
};
// Every point is computed independently (first_failure), by a pool of threads; the result
// does not depend on the thread count.
ChartResult stability_chart(const ChartGrid& grid);

}  // namespace demla::la

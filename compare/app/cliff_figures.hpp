#pragma once
// Figures of the DEM cliff (compare/app/cmd_cliff_figures.cpp), written as gnuplot scripts
// plus data files and rendered to PNG and SVG through render_gnuplot (no shell):
//  - cliff_state_figure: the discs of a state coloured by bond state (intact: every bond of the
//    disc intact or never bonded; broken: at least one of its bonds broken, the paper's figure
//    22) with velocity arrows (figures 21, 23) at the scene's fixed scale
//    (compare::velocity_arrows: a cliff at rest has short arrows or none; the key says the
//    scale), the original face marked.
//  - failure_sequence_figure: c/(gamma H) against L/H of one or more DEM failure sequences
//    beside the limit-analysis sequence (the paper's figure 24), each point numbered.
//  - CliffFigures: those of a `demla cliff` run, named as its record lists them.
// The scripts, data and gnuplot's log go to dir/gnuplot, the PNG and SVG to dir. Each returns
// false (with a line on stderr) when gnuplot is missing or fails: the data and scripts are
// written anyway.
#include <filesystem>
#include <string>
#include <vector>

#include "demla/compare/dem_profile.hpp"
#include "demla/dem/state.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_record.hpp"

namespace demla::app {

bool cliff_state_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                        const dem::State& state, double x_face_m, double y_top_m, const compare::VelocityArrows& arrows);

struct SequencePoint {
  double L_over_H = 0.0;
  double c_over_gammaH = 0.0;
};
struct SequenceCurve {
  std::string label;                 // legend, e.g. "DEM lambda = 200, strong erosion"
  std::vector<SequencePoint> points;  // failures in order
  bool joined = true;  // drawn as a line through its points (false: the points alone)
};
// Figure `name` in `dir`: every curve as points joined in order of failure; the first curve
// given is drawn with circles (the limit analysis by convention), the others with triangles
// and squares.
bool failure_sequence_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                             const std::vector<SequenceCurve>& curves);

// The weathering fronts' figures (weathering.policy = "fronts"):
//  - fronts_damage_figure: the discs of a state coloured by the damage D at their centres at
//    t_yr in the paper's bands (figure 27: 0, (0, 0.25), [0.25, 0.5), [0.5, 0.75), [0.75, 1),
//    1) with velocity arrows (figures 29-30), the original face marked;
//  - fronts_retreat_figure: L/H against time (figure 31): the surface's crest and the bonded
//    crest of the retreat series, the events as points by kind.
bool fronts_damage_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                          const dem::State& state, const dem::CliffSpec& spec, double t_yr,
                          const compare::VelocityArrows& arrows);
bool fronts_retreat_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                           const dem::CliffFrontsEntry& fronts);

// The figures of a `demla cliff` run in its folder, and the list of those made (the record's
// weathering.figures): a state figure per onset and rest (failure-K-onset, failure-K-rest)
// and the sequence against limit analysis (sequence), each only when `draw`.
class CliffFigures {
 public:
  CliffFigures(std::filesystem::path dir, const dem::CliffSpec& spec, bool draw);
  // The weathering starts: an earlier run's figures in the folder go (a shorter sequence would
  // leave stale ones) but those of the failures a resumed weathering keeps, which are listed.
  void start(int failures_kept);
  void state(const char* what, const dem::SuccessiveFailure& f, const dem::State& s);
  // From the record's failures and limit-analysis sequence.
  void sequence(const dem::CliffRecord& r);
  // The fronts: the damage figure at the first two events' onset and rest (fronts-event-K-onset,
  // -rest) and at the end (fronts-end); the retreat against time from the record (retreat).
  void fronts_state(const char* what, const dem::FrontsEvent& e, const dem::State& s);
  void fronts_end(const dem::FrontsResult& r);
  void fronts_retreat(const dem::CliffRecord& r);
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::filesystem::path dir_;
  const dem::CliffSpec& spec_;
  bool draw_;
  std::vector<std::string> files_;  // PNG names in dir_
};

}  // namespace demla::app

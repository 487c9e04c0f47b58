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
// The scripts, data and gnuplot's log go to dir/gnuplot, the PNG and SVG to dir. Each returns
// false (with a line on stderr) when gnuplot is missing or fails: the data and scripts are
// written anyway.
#include <filesystem>
#include <string>
#include <vector>

#include "demla/compare/dem_profile.hpp"
#include "demla/dem/state.hpp"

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
};
// Figure `name` in `dir`: every curve as points joined in order of failure; the first curve
// given is drawn with circles (the limit analysis by convention), the others with triangles
// and squares.
bool failure_sequence_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                             const std::vector<SequenceCurve>& curves);

}  // namespace demla::app

#pragma once
// `demla calibrate --study NAME`: the paper's side studies and the convergence checks of the
// calibration sweep (cmd_calibrate_study.cpp). Each study is a set of independent `demla
// --quiet biaxial ... --result FILE` jobs on the same job pool as the sweep (compare/jobs.hpp:
// cached by the hash of their arguments, resumable), then a table (text, JSON) and figures.
#include <string>
#include <vector>

namespace demla::app {

struct StudyOptions {
  std::string name;       // one of study_names()
  std::string out;        // the study's folder (results/, logs/, tables, figures)
  bool json = false;      // print the JSON object instead of the table
  int workers = 0;        // 0 = one per core
  std::string emit_jobs;  // write the job list to this folder instead of running
  std::string collect;    // read the results of this folder (jobs run elsewhere), run nothing
  double side_m = 0.0;    // 0: the study's specimen side (the size study: the smaller one)
  double rate_per_s = 0.0;  // 0: the study's base loading rate
  double ed_max = 0.0;    // 0: the study's ed at which loading stops
};

// "stiffness", "kp", "bond-models", "rotation", "rate", "size", "friction-stiffness".
const std::vector<std::string>& study_names();

// Runs (or emits, or collects) one study. Throws InputError / CommandError (cli_util.hpp).
void run_calibrate_study(const StudyOptions& options);

}  // namespace demla::app

#pragma once
// The progress of a DEM run on stderr (`demla dem run`, `demla cliff`): status lines under the
// command's prefix, in place on a terminal, and the hooks that print what the staged-run
// driver (demla/experiments/driver.hpp) and the cliff run (cliff_run.hpp) report: a line per
// stage start and end, a progress line with the time left (every 0.25 s on a terminal, 10 s
// otherwise), the cliff's banner, and a line per weathering onset and rest with the time left
// at the rate of this invocation's failures and each bracket's trials.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "demla/experiments/cliff_run.hpp"
#include "demla/experiments/driver.hpp"

namespace demla::compare {

// Lines on stderr, "<prefix>: <text>"; nothing at all when quiet.
class StatusLines {
 public:
  StatusLines(std::string prefix, bool quiet);
  bool tty() const { return tty_; }
  // A line of its own (replacing an in-place line showing on a terminal).
  void line(const std::string& text);
  // On a terminal the line shown in place, replaced by the next; otherwise a line.
  void in_place(const std::string& text);
  // An in-place line showing is kept (ends with a newline).
  void end_in_place();

 private:
  std::string prefix_;
  bool quiet_, tty_;
  bool showing_ = false;
};

// "stage 2/25 'expand 2/20': step 1200 40.0%  t = 0.512 s  KE = 1.2e-05 J  unbalanced 0.0123
// 850 steps/s  ETA 3 min 05 s" ("done" for the time left in a final report).
std::string progress_text(const dem::RunProgress& p, std::uint64_t step, double time_s);

// The driver's hooks printing on `out`, stage k named label(k) (dem::stage_label); the rest of
// `hooks` is kept.
void print_stages(StatusLines& out, std::function<std::string(std::size_t)> label, dem::DriverHooks& hooks);

// The years a fronts run goes to, its progress line's "of N yr" and time left: fronts.max_years,
// or the cliff's full weathering when that comes first (the run then ends with no event pending).
double fronts_horizon_yr(const dem::CliffWeatheringStart& w);

// The cliff run's hooks printing on `out` (print_stages for its preparation); a hook already
// set in `hooks` is called after the line is printed.
class CliffProgress {
 public:
  CliffProgress(StatusLines& out, std::string cliff_file) : out_(out), cliff_file_(std::move(cliff_file)) {}
  void attach(dem::CliffRunHooks& hooks);

 private:
  using Clock = std::chrono::steady_clock;
  void preparation(const dem::CliffPreparationStart& p);
  void weathering(const dem::CliffWeatheringStart& w);
  void event(const char* what, const dem::SuccessiveFailure& f, const dem::State& s);
  void trial(int index, double c_over_gammaH, bool stood, const dem::State& s);
  void fronts_event(const char* what, const dem::FrontsEvent& e, const dem::State& s);
  void fronts_series(const dem::RetreatPoint& p, const dem::State& s);
  StatusLines& out_;
  double max_years_ = 0.0;  // the fronts' horizon: max_years, or the full weathering when earlier
  Clock::time_point last_series_line_;
  std::string cliff_file_;
  const dem::Scene* scene_ = nullptr;  // the preparation's, from its start
  std::uint32_t failures_ = 0;
  int failures_kept_ = 0;
  Clock::time_point t0_, last_rest_, last_trial_line_;
  double per_failure_s_ = 0.0;  // 0: no failure done yet in this invocation
  int bracket_index_ = 0, bracket_trials_ = 0;  // the trial's number in its bracket, as printed
};

}  // namespace demla::compare

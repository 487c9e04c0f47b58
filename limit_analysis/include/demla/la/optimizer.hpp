#pragma once
// A solver-neutral bounded maximiser: a global pass over the box, polished by a local pass
// from the best point found. The back-end (NLopt) is hidden in one source file; callers name
// algorithms by string so no solver header leaks out.
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace demla::la {

struct OptimizerOptions {
  // Global pass: an NLopt global algorithm name without the "NLOPT_" prefix (GN_DIRECT_L,
  // GN_DIRECT, GN_ORIG_DIRECT_L, GN_CRS2_LM, GN_ISRES, ...), "GRID" (a regular grid of cell
  // centres, about global_max_evaluations points) or "none" (start the local pass from the
  // box centre).
  std::string global_algorithm = "GN_DIRECT_L";
  int global_max_evaluations = 300;  // >= 1
  double global_xtol_rel = 0.0;      // >= 0; 0 disables the test
  // Local pass: an NLopt local derivative-free name (LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD,
  // LN_SBPLX) or "none".
  std::string local_algorithm = "LN_BOBYQA";
  int local_max_evaluations = 300;   // >= 1
  double local_xtol_rel = 1e-7;      // > 0
  double local_ftol_rel = 1e-12;     // >= 0
  double local_initial_step = 0.02;  // first step as a fraction of each box side, in (0, 0.5]
  unsigned seed = 1;                 // for the stochastic global algorithms (reproducible)

  // Throws std::invalid_argument naming the field and its allowed range.
  void validate() const;
};

// One pass of the optimiser.
struct OptimizerPass {
  std::string algorithm;     // as requested
  int status_code = 0;       // the back-end's status (NLopt's nlopt_result) or 0 when skipped
  std::string status;        // its name, e.g. "MAXEVAL_REACHED", "XTOL_REACHED", "skipped"
  int evaluations = 0;
  double best_value = 0.0;
};

struct OptimizeResult {
  std::vector<double> x;     // best point (within the box)
  double value = 0.0;        // objective at x
  OptimizerPass global;
  OptimizerPass local;
  int evaluations() const { return global.evaluations + local.evaluations; }
  // True when a pass reported an error (NLopt: failure, invalid arguments, out of memory,
  // forced stop); ROUNDOFF_LIMITED (-4) still returns a usable point and is not an error.
  bool failed() const { return is_error(global.status_code) || is_error(local.status_code); }
  static bool is_error(int status_code) { return status_code < 0 && status_code != -4; }
};

class Optimizer {
 public:
  using Objective = std::function<double(std::span<const double>)>;
  virtual ~Optimizer() = default;
  // Maximises objective over the box [lower, upper] (same sizes, lower < upper): the global
  // pass with options.global_max_evaluations, then the local pass from its best point.
  OptimizeResult maximize(const Objective& objective, std::span<const double> lower,
                          std::span<const double> upper) const;
  // The global pass alone, with its own evaluation budget (result.local is "skipped").
  virtual OptimizeResult global_pass(const Objective& objective, std::span<const double> lower,
                                     std::span<const double> upper, int max_evaluations) const = 0;
  // The local pass alone from `start` (inside the box); result.global is "skipped". The
  // returned point is the best seen, so it is never worse than the start.
  virtual OptimizeResult local_pass(const Objective& objective, std::span<const double> lower,
                                    std::span<const double> upper, std::span<const double> start) const = 0;
  virtual const OptimizerOptions& options() const = 0;
};

// The NLopt-backed optimiser. Options are validated here (std::invalid_argument), including
// the algorithm names.
std::unique_ptr<Optimizer> make_optimizer(const OptimizerOptions& options);

}  // namespace demla::la

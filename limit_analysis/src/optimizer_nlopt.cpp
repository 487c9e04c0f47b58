// The NLopt back-end of the Optimizer interface: the only file that includes NLopt.
// Global pass (any NLopt GN_* algorithm, or a regular grid) then a local derivative-free
// polish from the best point; the best point seen over both passes is returned.
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla/la/optimizer.hpp"
#include "validate.hpp"

namespace demla::la {
namespace {

// Objective values that are not finite are mapped to this (never better than a penalty).
constexpr double non_finite_value = -1e30;

bool is_nlopt_name(const std::string& name, const char* prefix) {
  if (name.rfind(prefix, 0) != 0) return false;
  return static_cast<int>(nlopt_algorithm_from_string(name.c_str())) >= 0;
}

struct Context {
  Context(const Optimizer::Objective* f, std::span<const double> lo, std::span<const double> hi)
      : objective(f), lower(lo), upper(hi) {}
  const Optimizer::Objective* objective;
  std::span<const double> lower;
  std::span<const double> upper;
  int evaluations = 0;
  double best = -std::numeric_limits<double>::infinity();
  std::vector<double> best_x;

  double eval(const double* x, std::size_t n) {
    ++evaluations;
    double v = (*objective)(std::span<const double>(x, n));
    if (!std::isfinite(v)) v = non_finite_value;
    if (v > best || best_x.empty()) {
      best = v;
      best_x.assign(x, x + n);
    }
    return v;
  }
};

double nlopt_callback(unsigned n, const double* x, double* /*grad*/, void* data) {
  return static_cast<Context*>(data)->eval(x, n);
}

// Runs one NLopt pass; returns its status code and counts its evaluations.
OptimizerPass run_nlopt(const std::string& name, Context& ctx, std::vector<double>& x, int max_evals, double xtol_rel,
                        double ftol_rel, const std::vector<double>* initial_step, unsigned seed) {
  OptimizerPass pass;
  pass.algorithm = name;
  const auto n = static_cast<unsigned>(x.size());
  nlopt_opt opt = nlopt_create(nlopt_algorithm_from_string(name.c_str()), n);
  if (opt == nullptr) {
    pass.status_code = NLOPT_OUT_OF_MEMORY;
    pass.status = nlopt_result_to_string(NLOPT_OUT_OF_MEMORY);
    return pass;
  }
  nlopt_srand(seed);
  nlopt_set_lower_bounds(opt, ctx.lower.data());
  nlopt_set_upper_bounds(opt, ctx.upper.data());
  nlopt_set_max_objective(opt, nlopt_callback, &ctx);
  nlopt_set_maxeval(opt, max_evals);
  if (xtol_rel > 0.0) nlopt_set_xtol_rel(opt, xtol_rel);
  if (ftol_rel > 0.0) nlopt_set_ftol_rel(opt, ftol_rel);
  if (initial_step != nullptr) nlopt_set_initial_step(opt, initial_step->data());
  const int before = ctx.evaluations;
  double value = 0.0;
  const nlopt_result r = nlopt_optimize(opt, x.data(), &value);
  nlopt_destroy(opt);
  pass.status_code = static_cast<int>(r);
  pass.status = nlopt_result_to_string(r);
  pass.evaluations = ctx.evaluations - before;
  pass.best_value = ctx.best;
  return pass;
}

// Regular grid of cell centres, m points per side, m^n <= max_evals (m >= 2).
OptimizerPass run_grid(Context& ctx, int max_evals) {
  OptimizerPass pass;
  pass.algorithm = "GRID";
  const std::size_t n = ctx.lower.size();
  int m = 2;
  while (std::pow(m + 1, static_cast<double>(n)) <= max_evals) ++m;
  std::vector<int> idx(n, 0);
  std::vector<double> x(n);
  const int before = ctx.evaluations;
  for (;;) {
    for (std::size_t d = 0; d < n; ++d) {
      x[d] = ctx.lower[d] + (idx[d] + 0.5) / m * (ctx.upper[d] - ctx.lower[d]);
    }
    ctx.eval(x.data(), n);
    std::size_t d = 0;
    while (d < n && ++idx[d] == m) idx[d++] = 0;
    if (d == n) break;
  }
  pass.status_code = 0;
  pass.status = "GRID_DONE";
  pass.evaluations = ctx.evaluations - before;
  pass.best_value = ctx.best;
  return pass;
}

void check_box(std::span<const double> lower, std::span<const double> upper) {
  if (lower.size() != upper.size() || lower.empty()) throw std::invalid_argument("optimizer: bad bounds");
  for (std::size_t d = 0; d < lower.size(); ++d) {
    if (!(lower[d] < upper[d])) throw std::invalid_argument("optimizer: lower bound not below upper bound");
  }
}

OptimizerPass skipped(const std::string& name) {
  OptimizerPass p;
  p.algorithm = name;
  p.status = "skipped";
  return p;
}

class NloptOptimizer final : public Optimizer {
 public:
  explicit NloptOptimizer(const OptimizerOptions& o) : opt_(o) { opt_.validate(); }

  const OptimizerOptions& options() const override { return opt_; }

  OptimizeResult global_pass(const Objective& objective, std::span<const double> lower, std::span<const double> upper,
                             int max_evaluations) const override {
    check_box(lower, upper);
    Context ctx(&objective, lower, upper);
    OptimizeResult res;
    std::vector<double> x(lower.size());
    for (std::size_t d = 0; d < x.size(); ++d) x[d] = 0.5 * (lower[d] + upper[d]);
    if (opt_.global_algorithm == "none") {
      res.global = skipped("none");
      ctx.eval(x.data(), x.size());
      res.global.evaluations = 1;
    } else if (opt_.global_algorithm == "GRID") {
      res.global = run_grid(ctx, std::max(1, max_evaluations));
    } else {
      res.global = run_nlopt(opt_.global_algorithm, ctx, x, std::max(1, max_evaluations), opt_.global_xtol_rel, 0.0,
                             nullptr, opt_.seed);
    }
    res.global.best_value = ctx.best;
    res.local = skipped(opt_.local_algorithm);
    res.x = ctx.best_x;
    res.value = ctx.best;
    return res;
  }

  OptimizeResult local_pass(const Objective& objective, std::span<const double> lower, std::span<const double> upper,
                            std::span<const double> start) const override {
    check_box(lower, upper);
    if (start.size() != lower.size()) throw std::invalid_argument("optimizer: start point of the wrong size");
    Context ctx(&objective, lower, upper);
    OptimizeResult res;
    res.global = skipped(opt_.global_algorithm);
    std::vector<double> x(start.begin(), start.end());
    for (std::size_t d = 0; d < x.size(); ++d) x[d] = std::clamp(x[d], lower[d], upper[d]);
    ctx.eval(x.data(), x.size());  // the start is a candidate too
    if (opt_.local_algorithm == "none") {
      res.local = skipped("none");
    } else {
      std::vector<double> step(x.size());
      for (std::size_t d = 0; d < x.size(); ++d) step[d] = opt_.local_initial_step * (upper[d] - lower[d]);
      res.local = run_nlopt(opt_.local_algorithm, ctx, x, opt_.local_max_evaluations, opt_.local_xtol_rel,
                            opt_.local_ftol_rel, &step, opt_.seed);
    }
    res.local.evaluations = ctx.evaluations;
    res.local.best_value = ctx.best;
    res.x = ctx.best_x;
    res.value = ctx.best;
    return res;
  }

 private:
  OptimizerOptions opt_;
};

}  // namespace

void OptimizerOptions::validate() const {
  if (!(global_algorithm == "none" || global_algorithm == "GRID" || is_nlopt_name(global_algorithm, "GN_")))
    throw std::invalid_argument("optimizer.global_algorithm = \"" + global_algorithm +
                                "\": must be an NLopt GN_* algorithm name, \"GRID\" or \"none\"");
  if (!(local_algorithm == "none" || is_nlopt_name(local_algorithm, "LN_")))
    throw std::invalid_argument("optimizer.local_algorithm = \"" + local_algorithm +
                                "\": must be an NLopt LN_* algorithm name or \"none\"");
  if (global_max_evaluations < 1 || global_max_evaluations > 10000000)
    detail::throw_invalid("optimizer.global_max_evaluations", global_max_evaluations, "in [1, 1e7]");
  if (local_max_evaluations < 1 || local_max_evaluations > 10000000)
    detail::throw_invalid("optimizer.local_max_evaluations", local_max_evaluations, "in [1, 1e7]");
  if (!(global_xtol_rel >= 0.0 && global_xtol_rel < 1.0))
    detail::throw_invalid("optimizer.global_xtol_rel", global_xtol_rel, "in [0, 1)");
  if (!(local_xtol_rel > 0.0 && local_xtol_rel < 1.0))
    detail::throw_invalid("optimizer.local_xtol_rel", local_xtol_rel, "in (0, 1)");
  if (!(local_ftol_rel >= 0.0 && local_ftol_rel < 1.0))
    detail::throw_invalid("optimizer.local_ftol_rel", local_ftol_rel, "in [0, 1)");
  if (!(local_initial_step > 0.0 && local_initial_step <= 0.5))
    detail::throw_invalid("optimizer.local_initial_step", local_initial_step, "in (0, 0.5]");
}

OptimizeResult Optimizer::maximize(const Objective& objective, std::span<const double> lower,
                                  std::span<const double> upper) const {
  OptimizeResult g = global_pass(objective, lower, upper, options().global_max_evaluations);
  OptimizeResult l = local_pass(objective, lower, upper, g.x);
  l.global = g.global;
  if (g.value > l.value) {  // cannot happen (the start is evaluated), kept for safety
    l.x = g.x;
    l.value = g.value;
  }
  return l;
}

std::unique_ptr<Optimizer> make_optimizer(const OptimizerOptions& options) {
  return std::make_unique<NloptOptimizer>(options);
}

}  // namespace demla::la

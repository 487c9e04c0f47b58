// demla._core: the C++ side of the Python module `demla` (python/demla/__init__.py is the API
// users call; its docstrings are the reference). Each function here runs one library call of
// demla::compare or demla::experiments with the GIL released and returns the record the
// command line writes, as its JSON text: Python builds its objects from that text, so the
// names and units are the JSON's (one schema, not two).
//
// Errors: input a run cannot use raises demla.InputError (a ValueError) with the key or
// option named, carrying the command line's message; numerical trouble and files that cannot
// be written raise RuntimeError. Ctrl-C: the runs check for a signal between their chunks of
// steps (under the GIL, briefly), stop cleanly with their files written, then raise
// KeyboardInterrupt. A progress callback that raises stops the run the same way and its
// exception is raised.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/bound_report.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/compare_run.hpp"
#include "demla/dem/data_dir.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/text_files.hpp"
#include "demla/experiments/biaxial.hpp"
#include "demla/experiments/biaxial_record.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/experiments/cliff_run.hpp"
#include "demla/experiments/scene_run.hpp"
#include "demla/la/practice.hpp"
#include "demla/text/number.hpp"
#include "demla/text/ranges.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace demla;

namespace {

// ---- Errors ----------------------------------------------------------------------------------

// An input error with the key it concerns; translated into demla.errors.InputError(message, key).
struct KeyedInputError : std::invalid_argument {
  KeyedInputError(std::string key_, const std::string& message) : std::invalid_argument(message), key(std::move(key_)) {}
  std::string key;
};

void raise_input_error(const std::string& message, const std::string& key) {
  py::object cls = py::module_::import("demla.errors").attr("InputError");
  py::object err = cls(message, key);
  PyErr_SetObject(cls.ptr(), err.ptr());
}

// A sentence of `demla bound` naming other inputs by their options (--phi-deg), with the
// keywords instead (phi_deg).
std::string keyword_names(const std::string& sentence) {
  std::string out;
  for (std::size_t k = 0; k < sentence.size(); ++k) {
    if (sentence.compare(k, 2, "--") == 0 && k + 2 < sentence.size() && std::isalpha(static_cast<unsigned char>(sentence[k + 2]))) {
      k += 2;
      while (k < sentence.size() && (std::isalnum(static_cast<unsigned char>(sentence[k])) || sentence[k] == '-')) {
        out += sentence[k] == '-' ? '_' : sentence[k];
        ++k;
      }
      --k;
    } else {
      out += sentence[k];
    }
  }
  return out;
}

// The key of an engine message "scene field 'walls': ..." ("" when it names none).
std::string scene_field_key(const std::string& message) {
  const std::string lead = "scene field '";
  const std::size_t at = message.find(lead);
  if (at == std::string::npos) return {};
  const std::size_t end = message.find('\'', at + lead.size());
  return end == std::string::npos ? std::string{} : message.substr(at + lead.size(), end - at - lead.size());
}

// The number rules of `demla bound`'s options (compare/app/cli_util.cpp), with their messages
// ("value '2' is not a finite number in [0, 1)"), naming the keyword; the same convention of
// open ends as finite_in / integer_in.
void check_finite_in(const char* key, double v, double lo, bool lo_open, double hi, bool hi_open) {
  if (text::in_finite_range(v, lo, lo_open, hi, hi_open)) return;
  throw KeyedInputError(key, std::string(key) + ": value '" + text::number(v) + "' is not a finite number " +
                                 text::finite_range(lo, lo_open, hi, hi_open));
}
void check_integer_in(const char* key, std::int64_t v, std::int64_t lo, std::int64_t hi) {
  if (v >= lo && v <= hi) return;
  throw KeyedInputError(key, std::string(key) + ": value '" + std::to_string(v) + "' is not an integer " +
                                 text::integer_range(lo, hi));
}

// ---- Ctrl-C and callbacks under a released GIL -------------------------------------------

// What a run saw of Python while the GIL was released: a signal (KeyboardInterrupt) or an
// exception raised by a callback. The first is kept; the run is asked to stop; rethrow() raises
// it once the run has returned and the GIL is held again.
class PythonEvents {
 public:
  // Under the GIL: true when the run should stop (a signal arrived, or a callback raised).
  bool interrupted() {
    if (stored_) return true;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) store();
    return stored_;
  }
  // Calls fn(args...) under the GIL; an exception it raises is kept (the run stops at its
  // next check).
  template <class... Args>
  void call(const py::object& fn, Args&&... args) {
    if (fn.is_none() || stored_) return;
    py::gil_scoped_acquire gil;
    try {
      fn(std::forward<Args>(args)...);
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
      stored_ = true;
    }
  }
  // With the GIL held, after the run: raises what was kept.
  void rethrow() {
    if (error_) throw *error_;
  }
  bool any() const { return stored_; }

 private:
  void store() {
    error_ = std::make_unique<py::error_already_set>();  // fetches and clears the pending KeyboardInterrupt
    stored_ = true;
  }
  bool stored_ = false;
  std::unique_ptr<py::error_already_set> error_;
};

py::dict progress_dict(const dem::RunProgress& p) {
  py::dict d;
  d["stage"] = p.stage;
  d["stages"] = p.stages;
  d["label"] = p.label;
  d["kinetic_energy_J"] = p.kinetic_energy_J;
  d["unbalanced_force_ratio"] = p.unbalanced_force_ratio;
  d["contacts_active"] = p.contacts_active;
  d["wall_s"] = p.wall_s;
  d["steps_per_s"] = p.steps_per_s;
  d["fraction"] = p.fraction < 0 ? py::object(py::none()) : py::object(py::float_(p.fraction));
  d["eta_s"] = p.eta_s ? py::object(py::float_(*p.eta_s)) : py::object(py::none());
  d["final"] = p.final;
  return d;
}

// The hooks capture the callback by reference (it outlives the run: the caller's argument), so
// that the library may copy them without the GIL: a copy of a py::object would touch its
// reference count.
void attach_driver_hooks(dem::DriverHooks& h, PythonEvents& events, const py::object& progress, double every_s) {
  h.interrupted = [&events] { return events.interrupted(); };
  h.progress_every_s = every_s;
  if (!progress.is_none()) {
    h.on_progress = [&events, &progress](const dem::State& s, const dem::RunProgress& p) {
      if (events.any()) return;
      py::gil_scoped_acquire gil;
      py::dict d = progress_dict(p);
      d["kind"] = "progress";
      d["step"] = s.step;
      d["time_s"] = s.time_s;
      events.call(progress, d);
    };
    h.on_stage_end = [&events, &progress](const dem::State& s, const dem::StageResult& r) {
      if (events.any()) return;
      py::gil_scoped_acquire gil;
      py::dict d;
      d["kind"] = "stage_end";
      d["stage"] = r.stage;
      d["name"] = r.name;
      d["status"] = dem::to_string(r.status);
      d["reason"] = r.reason;
      d["step"] = s.step;
      events.call(progress, d);
    };
  }
}

// ---- The limit analysis ------------------------------------------------------------------

std::string bound(double phi_deg, double beta_deg, double kh, std::optional<double> cohesion_kPa,
                  std::optional<double> height_m, std::optional<double> unit_weight_kN_m3, std::optional<int> failures,
                  const std::string& solve) {
  const double inf = std::numeric_limits<double>::infinity();
  compare::BoundInputs in;
  compare::check_bound_angles({phi_deg}, "phi_deg");
  compare::check_bound_angles({beta_deg}, "beta_deg");
  check_finite_in("kh", kh, 0.0, false, 1.0, true);
  if (cohesion_kPa) check_finite_in("cohesion_kPa", *cohesion_kPa, 0.0, false, inf, true);
  if (height_m) check_finite_in("height_m", *height_m, 0.0, true, inf, true);
  if (unit_weight_kN_m3) check_finite_in("unit_weight_kN_m3", *unit_weight_kN_m3, 0.0, true, inf, true);
  if (failures) check_integer_in("failures", *failures, 1, 1000);
  in.phi_deg = phi_deg;
  in.beta_deg = beta_deg;
  in.kh = kh;
  in.cohesion_kPa = cohesion_kPa;
  in.height_m = height_m;
  in.unit_weight_kN_m3 = unit_weight_kN_m3;
  in.failures = failures.value_or(1);
  in.failures_given = failures.has_value();
  if (solve.empty()) in.solve = cohesion_kPa ? (height_m ? compare::BoundSolve::factor : compare::BoundSolve::height)
                                             : compare::BoundSolve::cohesion;
  else if (solve == "cohesion") in.solve = compare::BoundSolve::cohesion;
  else if (solve == "factor") in.solve = compare::BoundSolve::factor;
  else if (solve == "height") in.solve = compare::BoundSolve::height;
  else throw KeyedInputError("solve", "solve: '" + solve + "' is not one of cohesion, factor, height");
  std::string text;
  {
    py::gil_scoped_release nogil;
    compare::check_bound_inputs(in);
    const compare::BoundRun run = compare::run_bound(in);
    if (!run.ok()) throw std::runtime_error(run.failure);
    text = compare::bound_record_text(run);
  }
  return text;
}

std::string chart(const std::vector<double>& phi_deg, const std::vector<double>& beta_deg, double kh, int threads) {
  if (phi_deg.empty()) throw KeyedInputError("phi_deg", "phi_deg: must hold at least one value");
  if (beta_deg.empty()) throw KeyedInputError("beta_deg", "beta_deg: must hold at least one value");
  compare::check_bound_angles(phi_deg, "phi_deg");
  compare::check_bound_angles(beta_deg, "beta_deg");
  check_finite_in("kh", kh, 0.0, false, 1.0, true);
  check_integer_in("threads", threads, 0, std::int64_t{1} << 62);
  if (const std::string why = compare::chart_size_refusal(phi_deg.size(), beta_deg.size(), compare::available_memory_bytes());
      !why.empty())
    throw KeyedInputError("phi_deg", why);
  la::ChartGrid g;
  g.phi_deg = phi_deg;
  g.beta_deg = beta_deg;
  g.search.kh = kh;
  g.threads = threads;
  py::gil_scoped_release nogil;
  return compare::bound_chart_record_text(compare::run_bound_chart(g));
}

// ---- DEM: a scene file --------------------------------------------------------------------

py::dict run_scene(const fs::path& scene, const std::string& out, std::optional<std::uint64_t> steps,
                   std::optional<int> threads, const std::string& restart, bool force, const py::object& progress,
                   double progress_every_s) {
  dem::SceneRunRequest rq;
  rq.scene = scene;
  rq.out = out;
  rq.steps = steps;
  rq.threads = threads;
  rq.restart = restart;
  rq.force = force;
  PythonEvents events;
  dem::DriverHooks hooks;
  attach_driver_hooks(hooks, events, progress, progress_every_s);
  std::vector<std::string> notes, warnings;
  dem::SceneRun r;
  {
    py::gil_scoped_release nogil;
    r = dem::run_scene_file(rq, hooks, [&](const dem::SceneRunStart& st) {
      notes = st.notes;
      warnings = st.warnings;
    });
  }
  events.rethrow();
  py::dict d;
  d["outcome"] = dem::to_string(r.run.outcome);
  d["status"] = dem::to_string(r.run.run.status);
  d["message"] = r.run.run.message;
  d["run_file"] = r.run_file.string();
  d["xdmf_file"] = r.xdmf_file.string();
  d["snapshots"] = r.snapshots;
  d["checkpoints"] = r.checkpoints;
  d["step"] = r.step;
  d["time_s"] = r.time_s;
  d["notes"] = notes;
  d["warnings"] = warnings;
  py::list stages;
  for (const dem::StageResult& s : r.run.stages) {
    py::dict e;
    e["stage"] = s.stage;
    e["name"] = s.name;
    e["status"] = dem::to_string(s.status);
    e["reason"] = s.reason;
    e["start_step"] = s.start_step;
    e["end_step"] = s.end_step;
    stages.append(e);
  }
  d["stages"] = stages;
  return d;
}

// ---- Experiments --------------------------------------------------------------------------

std::string cliff(const fs::path& scene, const std::string& out_text, std::optional<double> lambda,
                  std::optional<std::uint32_t> failures, std::optional<int> threads, const std::vector<std::string>& set,
                  std::optional<std::string> erosion, bool force, bool resume, const py::object& progress,
                  double progress_every_s) {
  dem::CliffSpec spec;
  try {
    spec = dem::load_cliff_spec(scene, set);
  } catch (const dem::SceneFileError& e) {
    throw KeyedInputError(e.key, e.what());
  }
  if (lambda) {
    check_finite_in("lambda", *lambda, 0.0, true, 1e6, true);
    spec.lambda = *lambda;
  }
  if (threads) spec.threads = *threads;
  if (erosion) {
    if (*erosion != "strong" && *erosion != "none")
      throw KeyedInputError("erosion", "erosion: '" + *erosion + "' is not one of strong, none");
    spec.weathering.erosion = *erosion == "none" ? dem::Erosion::none : dem::Erosion::strong;
  }
  const fs::path out(out_text);
  dem::CliffRunOptions ro;
  ro.dir = out.empty() ? fs::path("out") / scene.stem() : out;
  ro.cliff_file = scene.string();
  ro.resume = resume;
  ro.force = force;
  ro.failures = failures.value_or(spec.weathering.failures);
  PythonEvents events;
  dem::CliffRunHooks h;
  attach_driver_hooks(h.preparation, events, progress, progress_every_s);
  h.weathering_interrupted = [&events] { return events.interrupted(); };
  if (!progress.is_none()) {
    h.on_event = [&events, &progress](const char* what, const dem::SuccessiveFailure& f, const dem::State& s) {
      py::gil_scoped_acquire gil;
      py::dict d;
      d["kind"] = std::string(what);  // "onset" or "rest"
      d["failure"] = f.index;
      d["c_over_gammaH"] = f.c_over_gammaH;
      d["step"] = s.step;
      events.call(progress, d);
    };
    h.on_trial = [&events, &progress](int index, double c_over_gammaH, bool stood, const dem::State& s) {
      py::gil_scoped_acquire gil;
      py::dict d;
      d["kind"] = "trial";
      d["failure"] = index;
      d["c_over_gammaH"] = c_over_gammaH;
      d["stood"] = stood;
      d["step"] = s.step;
      events.call(progress, d);
    };
  }
  // The limit-analysis sequence of the same cliff joins the record, as `demla cliff` adds it.
  h.complete = [&spec](dem::CliffRecord& r, const dem::SuccessiveResult* weathered) {
    if (!weathered) return;
    r.limit_analysis = compare::cliff_la_entry(compare::la_sequence_for(spec, weathered->failures.size()));
  };
  dem::CliffRun run;
  {
    py::gil_scoped_release nogil;
    try {
      run = dem::run_cliff(spec, ro, h);
    } catch (const dem::CliffRunRefused& e) {
      throw KeyedInputError("", e.what());
    }
  }
  events.rethrow();
  if (run.outcome == dem::RunOutcome::interrupted) {
    PyErr_SetString(PyExc_KeyboardInterrupt, run.message.c_str());
    throw py::error_already_set();
  }
  if (run.outcome == dem::RunOutcome::failed) throw std::runtime_error(run.message);
  return dem::cliff_record_text(*run.record);
}

std::string biaxial(const std::string& scene, double tan_phi_mu, std::optional<double> c_mu_N_per_m, double p_kPa,
                    double rate_per_s, std::uint64_t seed, double side_m, double ed_max, int threads) {
  dem::Scene sc;
  if (!scene.empty()) {
    try {
      sc = dem::load_scene(scene);
    } catch (const dem::SceneFileError& e) {
      throw KeyedInputError(e.key, e.what());
    }
    if (threads > 0) sc.threads = threads;
  } else {
    check_finite_in("tan_phi_mu", tan_phi_mu, 0.0, false, 1e3, true);
    check_finite_in("p_kPa", p_kPa, 0.0, false, 1e9, true);
    check_finite_in("side_m", side_m, 0.0, true, 1e3, true);
    check_finite_in("ed_max", ed_max, 0.0, true, 0.5, false);
    check_finite_in("rate_per_s", rate_per_s, 0.0, true, 1000.0, false);
    dem::BiaxialSpec spec;
    spec.tan_phi_mu = tan_phi_mu;
    if (c_mu_N_per_m) {
      check_finite_in("c_mu_N_per_m", *c_mu_N_per_m, 0.0, false, std::numeric_limits<double>::infinity(), true);
      dem::Bonds b;
      b.c_mu_N_per_m = *c_mu_N_per_m;
      spec.bonds = b;
    }
    spec.confining_pressure_Pa = p_kPa * 1e3;
    spec.axial_strain_rate_per_s = rate_per_s;
    spec.seed = seed;
    spec.box_side_m = side_m;
    spec.ed_max = ed_max;
    spec.threads = threads > 0 ? threads : 1;
    sc = dem::biaxial_scene(spec);
  }
  // A scene that is no staged biaxial box: refused naming the scene field at fault.
  try {
    dem::check_biaxial_scene(sc);
  } catch (const std::invalid_argument& e) {
    throw KeyedInputError(scene_field_key(e.what()), e.what());
  }
  std::string text;
  {
    py::gil_scoped_release nogil;
    const auto t0 = std::chrono::steady_clock::now();
    const dem::BiaxialTest t = dem::run_biaxial_scene(sc, dem::BiaxialSpec{});
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (const std::string failure = dem::biaxial_test_failure(t); !failure.empty()) throw std::runtime_error(failure);
    text = dem::biaxial_record_text(dem::make_biaxial_record(t, secs));
  }
  return text;
}

std::string compare_run(const fs::path& scene, const fs::path& out, const std::string& cache, std::optional<double> lambda,
                        std::optional<std::uint32_t> failures, int threads, const std::vector<std::string>& set,
                        const std::vector<fs::path>& gates, bool figures, bool ladder,
                        const std::vector<double>& ladder_lambdas, int ladder_seeds, bool ladder_settings, int packings,
                        double tension_over_cohesion, const std::string& calibration, int workers,
                        const std::string& emit_jobs, const std::string& exe, const std::string& version,
                        const py::object& progress) {
  compare::CompareRequest rq;
  rq.scene = scene;
  rq.out = out;
  rq.cache = cache;
  rq.lambda = lambda;
  rq.failures = failures;
  rq.threads = threads;
  rq.set = set;
  rq.gates = gates;
  rq.figures = figures;
  rq.ladder = ladder;
  rq.ladder_lambdas = ladder_lambdas;
  rq.ladder_seeds = ladder_seeds;
  rq.ladder_settings = ladder_settings;
  rq.packings = packings;
  rq.tension_over_cohesion = tension_over_cohesion;
  rq.calibration = calibration;
  rq.workers = workers;
  rq.emit_jobs = emit_jobs;
  rq.exe = exe;
  rq.demla_version = version;
  PythonEvents events;
  compare::CompareHooks hooks;
  if (!progress.is_none()) hooks.status = [&events, &progress](const std::string& line) { events.call(progress, line); };
  hooks.interrupted = [&events] { return events.interrupted(); };
  compare::CompareResult r;
  std::string interrupted;  // CompareInterrupted's message
  {
    py::gil_scoped_release nogil;
    try {
      const compare::CompareInputs in = compare::check_compare_inputs(rq);
      try {
        dem::prepare_output_dir(out, compare::compare_output_files());  // as `demla compare --out`
      } catch (const std::runtime_error& e) {
        throw KeyedInputError("out", std::string("out: ") + e.what());
      }
      r = compare::run_compare(rq, in, hooks);
    } catch (const compare::CompareInputError& e) {
      throw KeyedInputError("", e.what());
    } catch (const compare::CompareInterrupted& e) {
      interrupted = e.what();
    }
  }
  events.rethrow();
  if (!interrupted.empty()) {
    PyErr_SetString(PyExc_KeyboardInterrupt, interrupted.c_str());
    throw py::error_already_set();
  }
  nlohmann::json j;
  if (r.emitted) {
    j["emitted"] = *r.emitted;
    j["cache"] = r.cache.string();
    return j.dump();
  }
  j["report"] = r.report;
  j["cache"] = r.cache.string();
  j["gates"] = nlohmann::json::array();
  for (const compare::GateOutcome& g : r.outcomes) j["gates"].push_back({{"passed", g.passed}, {"message", g.message}});
  return j.dump();
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "demla's C++ core (use the functions of the package demla)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const KeyedInputError& e) {
      raise_input_error(e.what(), e.key);
    } catch (const compare::BoundInputError& e) {
      raise_input_error(keyword_names(e.key + ": " + e.what()), e.key);
    } catch (const dem::SceneRunRefused& e) {
      raise_input_error(e.what(), "");
    } catch (const dem::SceneFileError& e) {
      raise_input_error(e.what(), e.key);
    }
  });
  m.def("bound", &bound, py::arg("phi_deg"), py::arg("beta_deg"), py::arg("kh"), py::arg("cohesion_kPa"),
        py::arg("height_m"), py::arg("unit_weight_kN_m3"), py::arg("failures"), py::arg("solve"));
  m.def("chart", &chart, py::arg("phi_deg"), py::arg("beta_deg"), py::arg("kh"), py::arg("threads"));
  m.def("run_scene", &run_scene, py::arg("scene"), py::arg("out"), py::arg("steps"), py::arg("threads"),
        py::arg("restart"), py::arg("force"), py::arg("progress"), py::arg("progress_every_s"));
  m.def("cliff", &cliff, py::arg("scene"), py::arg("out"), py::arg("lambda_"), py::arg("failures"), py::arg("threads"),
        py::arg("set"), py::arg("erosion"), py::arg("force"), py::arg("resume"), py::arg("progress"),
        py::arg("progress_every_s"));
  m.def("biaxial", &biaxial, py::arg("scene"), py::arg("tan_phi_mu"), py::arg("c_mu_N_per_m"), py::arg("p_kPa"),
        py::arg("rate_per_s"), py::arg("seed"), py::arg("side_m"), py::arg("ed_max"), py::arg("threads"));
  m.def("compare", &compare_run, py::arg("scene"), py::arg("out"), py::arg("cache"), py::arg("lambda_"),
        py::arg("failures"), py::arg("threads"), py::arg("set"), py::arg("gates"), py::arg("figures"),
        py::arg("ladder"), py::arg("ladder_lambdas"), py::arg("ladder_seeds"), py::arg("ladder_settings"),
        py::arg("packings"), py::arg("tension_over_cohesion"), py::arg("calibration"), py::arg("workers"), py::arg("emit_jobs"), py::arg("exe"), py::arg("version"), py::arg("progress"));
  m.def("data_dir", [] { return dem::project_data_dir().string(); });
}

// The stability suite (stability.hpp).
#include "demla/compare/stability.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "demla/compare/jobs.hpp"
#include "demla/la/sequence.hpp"
#include "demla/text/number.hpp"

namespace demla::compare {

namespace fs = std::filesystem;
using nlohmann::json;

bool has_non_finite(const json& j) {
  if (j.is_number_float()) return !std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const json& v : j) {
      if (has_non_finite(v)) return true;
    }
  }
  return false;
}

namespace {

json la_case(const std::string& name, const la::SequenceScene& sc) {
  const auto t0 = std::chrono::steady_clock::now();
  json row = {{"side", "la"}, {"name", name}};
  try {
    const la::SequenceResult r = la::run_failure_sequence(sc);
    bool finite = true;
    for (const la::FailureRecord& f : r.failures) {
      finite = finite && std::isfinite(f.c_over_gammaH) && std::isfinite(f.L_over_H) && std::isfinite(f.block_area_over_H2);
    }
    if (!finite) {
      row["status"] = "failed";
      row["reason"] = "a non-finite value in the sequence";
    } else if (r.computed_nothing()) {
      row["status"] = "stopped";
      row["reason"] = r.stop_message;
    } else {
      row["status"] = "clean";
      row["reason"] = std::string(la::to_string(r.stop)) + ": " + r.stop_message;
    }
    row["detail"] = std::to_string(r.failures.size()) + " failures" +
                    (r.failures.empty() ? std::string()
                                        : ", first c/(gamma H) = " +
                                              text::significant(r.failures.front().c_over_gammaH, 4) + ", last " +
                                              text::significant(r.failures.back().c_over_gammaH, 4) + " at L/H " +
                                              text::significant(r.failures.back().L_over_H, 4));
  } catch (const std::exception& e) {
    row["status"] = "stopped";
    row["reason"] = std::string("refused: ") + e.what();
    row["detail"] = "";
  }
  row["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

}  // namespace

json stability_la_cases() {
  json rows = json::array();
  la::SequenceScene sc;
  sc.failures = 5;
  sc.phi_deg = 0.0;
  rows.push_back(la_case("phi = 0, beta = 90 (5 failures)", sc));
  sc.phi_deg = 89.9;
  rows.push_back(la_case("phi = 89.9, beta = 90 (5 failures)", sc));
  sc.phi_deg = 34.0;
  sc.beta_deg = 34.01;
  rows.push_back(la_case("beta just above phi: phi = 34, beta = 34.01 (5 failures)", sc));
  sc.beta_deg = 90.0;
  sc.failures = 1000;
  rows.push_back(la_case("1000 failures asked (phi = 34, beta = 90)", sc));
  return rows;
}

json stability_dem_cases(const std::string& exe, const RunSpec& run, const fs::path& dir, const StabilityOptions& o,
                         const std::function<void(const std::string&)>& log) {
  const dem::CliffSpec spec = load_run_spec(run);
  // Just inside the lambdas the cliff accepts (cliff.hpp accepted_lambda_range).
  const dem::LambdaRange range = dem::accepted_lambda_range(spec);
  const double lambda_min = 1.001 * range.min;
  const double lambda_max = 0.999 * range.max;
  struct Case {
    std::string id, name;
    std::vector<std::string> set;
    std::uint64_t budget;
  };
  const std::uint64_t B = o.dem_step_budget;
  const std::vector<Case> cases = {
      {"stiffness-5e3", "stiffness 5e3 kN/m", {"cliff.stiffness_kN_per_m=5e3"}, B},
      {"stiffness-5e6", "stiffness 5e6 kN/m", {"cliff.stiffness_kN_per_m=5e6"}, B},
      {"no-bonds", "c = 0 (no bonds)", {"cliff.bond_cohesion_factor=0"}, B},
      {"cohesion-1e6", "bonds 1e6 x the first failure's cohesion", {"cliff.bond_cohesion_factor=1e6"}, B},
      {"tan-phi-mu-0", "tan(phi_mu) = 0 (phi = K1)",
       {"cliff.phi_deg=" + text::significant(spec.calibration.K1_deg, 4)}, B},
      {"lambda-min", "smallest lambda accepted (" + text::significant(lambda_min, 4) + ")",
       {"cliff.lambda=" + text::significant(lambda_min, 4)}, 100},
      {"lambda-max", "largest lambda accepted (" + text::significant(lambda_max, 4) + ")",
       {"cliff.lambda=" + text::significant(lambda_max, 4)}, B},
  };
  std::vector<Job> jobs;
  for (const Case& c : cases) {
    RunSpec r = run;
    r.set.insert(r.set.end(), c.set.begin(), c.set.end());
    r.failures = 1;
    // The folder is named by the case and its budget: another budget is another run.
    Job j = cliff_job(exe, r, dir / (c.id + "-" + std::to_string(c.budget)), c.id);
    j.argv.push_back("--stop-at-step");
    j.argv.push_back(std::to_string(c.budget));
    jobs.push_back(j);
  }
  PoolOptions po;
  po.workers = 1;
  po.log_dir = dir / "logs";
  const PoolReport rep = run_jobs(jobs, po);
  json rows = json::array();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const JobStatus& st = rep.jobs[i];
    json row = {{"side", "dem"}, {"name", cases[i].name}, {"wall_time_s", st.wall_time_s}};
    if (st.outcome == JobOutcome::cached || st.outcome == JobOutcome::done) {
      std::ifstream in(jobs[i].result_file);
      json j;
      try {
        in >> j;
      } catch (const json::exception&) {
        j = json();
      }
      const bool complete = j.value("complete", false);
      const double ke = j.value("kinetic_energy_over_MgH", std::nan(""));
      if (j.is_null() || has_non_finite(j) || !std::isfinite(ke)) {
        row["status"] = "failed";
        row["reason"] = "a non-finite value in the result";
      } else if (!complete) {
        row["status"] = "stopped";
        row["reason"] = "step budget " + std::to_string(cases[i].budget) + " reached (--stop-at-step), clean";
      } else {
        row["status"] = "clean";
        row["reason"] = j.contains("weathering") ? j["weathering"].value("stop", std::string()) : "prepared";
      }
      std::string detail = std::to_string(j.value("particles", 0)) + " discs, step " +
                           std::to_string(j.value("step", std::uint64_t{0})) + ", KE/(MgH) " +
                           text::significant(ke, 4);
      if (j.contains("failures") && !j["failures"].empty()) {
        detail += ", failure 1 at c/(gamma H) " +
                  text::significant(j["failures"][0].value("c_over_gammaH", 0.0), 4);
      }
      row["detail"] = detail;
    } else {
      // A refusal (exit 2) or a numerical-trouble stop (exit 1) names its reason on its last
      // line; a signal (a crash) is a failure of the suite.
      const std::string why = last_log_line(st.log_file);
      const bool named = st.exit_code == 1 || st.exit_code == 2;
      row["status"] = named ? "stopped" : "failed";
      row["reason"] = why.empty() ? st.message : why;
      row["detail"] = "exit code " + std::to_string(st.exit_code);
    }
    if (log) log(std::string("dem: ") + cases[i].name + ": " + row["status"].get<std::string>() + ": " + row["reason"].get<std::string>());
    rows.push_back(row);
  }
  return rows;
}

json run_stability_suite(const std::string& exe, const RunSpec& run, const fs::path& dir,
                         const std::function<void(const std::string&)>& log, const StabilityOptions& o) {
  json cases = json::array();
  if (o.la) {
    for (json& r : stability_la_cases()) {
      if (log) log("la: " + r["name"].get<std::string>() + ": " + r["status"].get<std::string>() + ": " + r["reason"].get<std::string>());
      cases.push_back(r);
    }
  }
  if (o.dem) {
    for (json& r : stability_dem_cases(exe, run, dir, o, log)) cases.push_back(r);
  }
  int clean = 0, stopped = 0, failed = 0;
  for (const json& c : cases) {
    const std::string s = c["status"];
    clean += s == "clean";
    stopped += s == "stopped";
    failed += s == "failed";
  }
  return {{"cases", cases}, {"clean", clean}, {"stopped", stopped}, {"failed", failed}};
}

}  // namespace demla::compare

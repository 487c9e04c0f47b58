// The expansion method: placement at reduced radii, staged growth with cycles to equilibrium
// in a scene of its own (the box sides as walls), and the states and specimens made from it.
#include "demla/experiments/expansion.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("scene field '" + field + "': " + what);
}

// The four sides of a box as fixed frictionless walls, particles inside: bottom, right,
// top, left, each from one corner to the next anticlockwise.
std::vector<Wall> box_sides(const Box& b) {
  const Vec2 corner[4] = {{b.x_min_m, b.y_min_m}, {b.x_max_m, b.y_min_m}, {b.x_max_m, b.y_max_m}, {b.x_min_m, b.y_max_m}};
  const char* const side[4] = {"bottom", "right", "top", "left"};
  std::vector<Wall> walls(4);
  for (std::size_t k = 0; k < 4; ++k) {
    walls[k].name = std::string("generation box ") + side[k];
    walls[k].p0_m = corner[k];
    walls[k].p1_m = corner[(k + 1) % 4];
  }
  return walls;
}

// The staged expansion of Generation (scene.hpp): place at f r, grow in stages, cycle to
// equilibrium between them, in a scene of its own (the box sides as walls, friction 0).
Expansion grow(const Scene& scene) {
  const auto t0 = std::chrono::steady_clock::now();
  const Generation& g = *scene.particles.generate;
  const Discs placed = place_discs(g);

  Scene gs;
  gs.name = scene.name.empty() ? std::string("expansion") : scene.name + " (expansion)";
  gs.material = scene.material;
  gs.material.tan_phi_mu = 0.0;  // paper: friction 0 during generation
  gs.damping = LocalDamping{g.expansion_damping};
  gs.walls = box_sides(g.box);
  gs.particles.x_m = placed.x_m;
  gs.particles.y_m = placed.y_m;
  gs.particles.radius_m = placed.radius_m;
  gs.threads = scene.threads;
  gs.neighbour.resort_every_rebuilds = scene.neighbour.resort_every_rebuilds;
  gs.time_step.safety = 0.5;                // damped cycles to equilibrium: the transient's
  gs.time_step.recompute_every_steps = 100;  // accuracy does not matter; contacts form
  gs.guards.max_overlap_over_diameter = scene.guards.max_overlap_over_diameter;
  const double w = g.box.x_max_m - g.box.x_min_m, h = g.box.y_max_m - g.box.y_min_m;
  gs.guards.domain = Box{g.box.x_min_m - w, g.box.y_min_m - h, g.box.x_max_m + w, g.box.y_max_m + h};
  State st = make_state(gs);

  const double f = g.expansion_factor;
  const std::uint32_t stages =
      g.expansion_stages > 0 ? g.expansion_stages
                             : std::max<std::uint32_t>(1, static_cast<std::uint32_t>(std::ceil(std::log(1.0 / f) / std::log(1.02) - 1e-9)));
  const double growth = std::pow(1.0 / f, 1.0 / stages);
  Expansion out;
  ExpansionReport& rep = out.report;
  rep.stages = stages;
  rep.growth_per_stage = growth;

  // Cycles until the unbalanced-force ratio falls below `ratio` (checked every 50 cycles), at
  // most expansion_max_steps_per_stage. A guard trip is a refusal of the spec.
  auto cycle = [&](double ratio, std::uint32_t stage) {
    StopCondition stop;
    stop.end_step = st.step + g.expansion_max_steps_per_stage;
    stop.check_every_steps = 50;
    stop.monitor = MonitorStop{MonitorId::unbalanced_force_ratio, 0, Crossing::falls_below, ratio, st.step + 1};
    const RunResult r = run(gs, st, stop);
    if (is_trouble(r.status)) {
      fail("particles.generate.expansion_stages",
           "the expansion stopped in stage " + std::to_string(stage) + " of " + std::to_string(stages) + " (growth " +
               text::significant(growth) + " per stage): " + r.message + "; use more stages");
    }
    rep.stage_steps.push_back(r.steps_run);
    rep.stage_reached.push_back(r.status == RunStatus::monitor_crossed ? 1 : 0);
    return r.status == RunStatus::monitor_crossed;
  };
  for (std::uint32_t k = 1; k <= stages; ++k) {
    scale_radii(gs, st, growth);
    update_time_step(gs, st);
    // The overlaps peak right after a growth (the cycles then relax them).
    rep.max_overlap_after_growth = std::max(rep.max_overlap_after_growth, compute_monitors(gs, st).max_overlap_over_diameter);
    cycle(g.expansion_stage_ratio, k);
  }
  if (!cycle(g.expansion_final_ratio, stages) && g.expansion_final_required) {
    fail("particles.generate.expansion_max_steps_per_stage",
         "the expansion did not reach equilibrium (unbalanced-force ratio " +
             text::significant(compute_monitors(gs, st).unbalanced_force_ratio) + ", expansion_final_ratio " +
             text::significant(g.expansion_final_ratio) + ") within " + std::to_string(g.expansion_max_steps_per_stage) +
             " cycles after the last stage; allow more cycles, raise expansion_final_ratio, or set "
             "expansion_final_required = false when a later stage brings the discs to equilibrium");
  }
  const Monitors m = compute_monitors(gs, st);
  rep.steps = st.step;
  rep.unbalanced_force_ratio = m.unbalanced_force_ratio;
  rep.max_overlap_over_diameter = m.max_overlap_over_diameter;
  double sig = 0.0;
  for (double s : m.wall_stress_Pa) sig += s / static_cast<double>(m.wall_stress_Pa.size());
  rep.mean_wall_stress_Pa = sig;

  // Back in id order (the neighbour search re-sorts the discs by cell).
  const ParticleStore& P = st.particles;
  const std::uint32_t n = P.size();
  out.discs.x_m.resize(n);
  out.discs.y_m.resize(n);
  out.discs.radius_m.resize(n);
  for (std::uint32_t p = 0; p < n; ++p) {
    const std::uint32_t id = P.id[p];
    out.discs.x_m[id] = P.x_m[p];
    out.discs.y_m[id] = P.y_m[p];
    out.discs.radius_m[id] = P.radius_m[p];
  }
  rep.discs = n;
  rep.porosity = porosity(out.discs.radius_m, g.box);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

Expansion expand_discs(const Scene& scene) {
  validate(scene);
  if (!scene.particles.generate || scene.particles.generate->method != GenerationMethod::expansion) {
    fail("particles.generate.method", "the expansion needs a generate spec with method = \"expansion\"");
  }
  return grow(scene);
}

State make_initial_state(const Scene& scene, ExpansionReport* report) {
  if (!scene.particles.generate || scene.particles.generate->method != GenerationMethod::expansion) {
    return make_state(scene);
  }
  Expansion e = expand_discs(scene);
  if (report != nullptr) *report = std::move(e.report);
  return make_state(scene, std::move(e.discs));
}

Specimen generate_specimen_by_expansion(const Scene& scene) {
  Expansion e = expand_discs(scene);
  Specimen sp;
  sp.state = make_state(scene, e.discs);  // checks the discs against the scene's walls and guards
  sp.scene = scene;
  sp.scene.particles = ParticleInit{};
  sp.scene.particles.x_m = std::move(e.discs.x_m);
  sp.scene.particles.y_m = std::move(e.discs.y_m);
  sp.scene.particles.radius_m = std::move(e.discs.radius_m);
  sp.report = std::move(e.report);
  return sp;
}

}  // namespace demla::dem

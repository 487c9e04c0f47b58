#pragma once
// The expansion method (paper, section 2.1; Generation in scene.hpp for the procedure): an
// experiment over the engine that grows the discs of a generate spec in stages, running the
// engine to equilibrium between them. Its result is the settled discs and a report, which
// make_state(scene, discs) then takes (the engine's make_state never steps, so it refuses a
// scene asking for the expansion). Bit-identical for any thread count (step.hpp).
#include <cstdint>
#include <vector>

#include "demla/dem/generate.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

// What an expansion cost and reached.
struct ExpansionReport {
  std::uint32_t stages = 0;                 // growth stages run
  double growth_per_stage = 1.0;            // radius factor of each stage
  std::vector<std::uint64_t> stage_steps;   // cycles after each stage; the last entry is
                                            // the final equilibration ([stages + 1])
  std::vector<std::uint8_t> stage_reached;  // 1 = that stage reached its ratio ([stages + 1])
  std::uint64_t steps = 0;                  // cycles in all
  double seconds = 0.0;                     // wall-clock time of the whole generation, s
  std::uint32_t discs = 0;
  double porosity = 0.0;                    // of the grown discs in the box
  double unbalanced_force_ratio = 0.0;      // at the end
  double max_overlap_over_diameter = 0.0;   // at the end (discs and box walls)
  double max_overlap_after_growth = 0.0;    // largest max overlap / smaller diameter right
                                            // after a growth, where the overlaps peak
  double mean_wall_stress_Pa = 0.0;         // mean stress on the four box sides at the end
  // The final equilibration reached expansion_final_ratio (false when no expansion ran).
  bool final_reached() const { return !stage_reached.empty() && stage_reached.back() != 0; }
};

// The settled discs (id order, at rest; no contact history: friction is 0 while growing) of
// scene.particles.generate, which must ask for method = expansion, and the report. Grown in
// a scene of its own (the box sides as frictionless walls), not yet checked against the
// scene's walls and guards: make_state(scene, discs) does that. Throws std::invalid_argument
// naming the scene field when the spec is not an expansion, when the placement fails, when a
// guard trips while growing (too few stages) or when the final equilibrium is not reached
// within expansion_max_steps_per_stage cycles (unless expansion_final_required is false: then
// report.final_reached() says so).
struct Expansion {
  Discs discs;
  ExpansionReport report;
};
Expansion expand_discs(const Scene& scene);

// The state a run of `scene` starts from: make_state(scene, the expanded discs) when the
// scene asks for the expansion (`report`, if given, receives its report), make_state(scene)
// otherwise. Throws as expand_discs and make_state do.
State make_initial_state(const Scene& scene, ExpansionReport* report = nullptr);

// The expansion as a specimen: the scene with the settled discs as arrays, a State made from
// them (t = 0, the scene's own walls and components) and the report. Throws as expand_discs
// and make_state do.
struct Specimen {
  Scene scene;
  State state;
  ExpansionReport report;
};
Specimen generate_specimen_by_expansion(const Scene& scene);

}  // namespace demla::dem

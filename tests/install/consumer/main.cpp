// Uses the three installed libraries: the paper's cliff by limit analysis, a two-disc DEM
// scene, and the process runner. Prints one line; exits non-zero if a figure is off.
#include <cmath>
#include <cstdio>

#include "demla/compare/process.hpp"
#include "demla/dem/step.hpp"
#include "demla/la/sequence.hpp"

int main() {
  demla::la::SequenceScene la_scene;  // phi 34, vertical, H 40 m, gamma 20 kN/m3
  la_scene.failures = 1;
  const demla::la::SequenceResult la = demla::la::run_failure_sequence(la_scene);
  if (la.failures.empty()) return 1;
  const double n = la.failures[0].c_over_gammaH;

  demla::dem::Scene s;
  s.particles.x_m = {0.0, 0.0019};
  s.particles.y_m = {0.0, 0.0};
  s.particles.radius_m = {0.001, 0.001};
  demla::dem::State st = demla::dem::make_state(s);
  for (int i = 0; i < 100; ++i) demla::dem::step(s, st);
  const bool sh = demla::compare::find_program("sh").has_value();

  std::printf("consumer: c/(gamma H) = %.6f, discs %zu after %llu steps, sh found %d\n", n, st.particles.size(),
              static_cast<unsigned long long>(st.step), sh ? 1 : 0);
  return std::abs(n - 0.137659) < 1e-5 && st.step == 100 && sh ? 0 : 1;
}

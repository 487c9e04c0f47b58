#pragma once
// Every per-disc array of a State ([n], indexed like the discs) with its checkpoint name: the
// particle store's fields and the skin reference positions. The passes that reorder or drop
// discs (permute_particles, remove_particles) and the checkpoint (output.cpp) all walk this
// one list, so a field added here is carried by all of them. Arrays of components a scene
// leaves out are empty; callers skip or keep them empty.
#include "demla/dem/state.hpp"

namespace demla::dem::detail {

template <class St, class F>
void for_each_disc_array(St& s, F&& f) {
  auto& p = s.particles;
  f("particles/x_m", p.x_m);
  f("particles/y_m", p.y_m);
  f("particles/vx_m_per_s", p.vx_m_per_s);
  f("particles/vy_m_per_s", p.vy_m_per_s);
  f("particles/fx_N", p.fx_N);
  f("particles/fy_N", p.fy_N);
  f("particles/radius_m", p.radius_m);
  f("particles/inv_mass_per_kg", p.inv_mass_per_kg);
  f("particles/omega_rad_per_s", p.omega_rad_per_s);
  f("particles/torque_N_m", p.torque_N_m);
  f("particles/theta_rad", p.theta_rad);
  f("particles/id", p.id);
  f("particles/bonds_broken", p.bonds_broken);
  f("neighbour/x_ref_m", s.neighbour.x_ref_m);
  f("neighbour/y_ref_m", s.neighbour.y_ref_m);
}

}  // namespace demla::dem::detail

#pragma once
// Shared fixtures for the DEM tests: small scenes with known analytic behaviour, and a
// bitwise comparison of two States.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "demla/experiments/biaxial.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/threads.hpp"

namespace demla::test {

// For one scope: the passes keep every thread even after one is seen preempted. A test
// comparing thread counts uses it: on a loaded machine the back-off (demla/dem/threads.hpp)
// would run the passes on one thread, and the test would compare one thread with itself.
struct KeepEveryThread {
  dem::ThreadWait saved = dem::thread_wait();
  KeepEveryThread() {
    dem::ThreadWait w = saved;
    w.back_off = false;
    dem::set_thread_wait(w);
  }
  ~KeepEveryThread() { dem::set_thread_wait(saved); }
  KeepEveryThread(const KeepEveryThread&) = delete;
  KeepEveryThread& operator=(const KeepEveryThread&) = delete;
};

// Mass of a disc (1 m thick), kg.
inline double disc_mass(double density, double r) { return density * std::numbers::pi * r * r; }

// A scene of given discs (no walls, no gravity, frictionless unless set), with a user dt.
inline dem::Scene discs_scene(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& r,
                              double k = 1.0e6, double dt = 0.0) {
  dem::Scene s;
  s.material.density_kg_per_m3 = 1000.0;
  s.material.k_normal_N_per_m = k;
  s.material.k_shear_N_per_m = k;
  s.particles.x_m = x;
  s.particles.y_m = y;
  s.particles.radius_m = r;
  if (dt > 0.0) s.time_step.dt_s = dt;
  return s;
}

// A horizontal floor wall y = 0 from x = -L to x = L (particles above).
inline dem::Wall floor_wall(double half_length = 1.0) {
  dem::Wall w;
  w.name = "floor";
  w.p0_m = {-half_length, 0.0};
  w.p1_m = {half_length, 0.0};
  return w;
}

// A box of four fixed walls [0, w] x [0, h] (bottom, right, top, left), particles inside;
// walls extend by `ext` past the corners so moving walls keep closing the box.
inline std::vector<dem::Wall> box_walls(double w, double h, double ext = 0.0) { return dem::box_walls(w, h, ext); }

// A square lattice of equal discs (rows x cols), centre spacing 2 r (1 - overlap_frac),
// lower-left centre at (r, r).
inline void square_lattice(int rows, int cols, double r, double overlap_frac, std::vector<double>& x,
                           std::vector<double>& y, std::vector<double>& rad) {
  const double a = 2.0 * r * (1.0 - overlap_frac);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      x.push_back(r + j * a);
      y.push_back(r + i * a);
      rad.push_back(r);
    }
  }
}

// Bitwise equality of two vectors of doubles (distinguishes -0.0 and NaN payloads).
template <class T>
inline ::testing::AssertionResult bits_equal(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  if (a.size() != b.size()) {
    return ::testing::AssertionFailure() << what << ": sizes " << a.size() << " vs " << b.size();
  }
  if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) != 0) {
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (std::memcmp(&a[k], &b[k], sizeof(T)) != 0) {
        return ::testing::AssertionFailure() << what << ": first difference at index " << k;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Every primary array and scalar of two States is bitwise equal.
inline ::testing::AssertionResult states_bit_identical(const dem::State& a, const dem::State& b) {
  const auto& P = a.particles;
  const auto& Q = b.particles;
  for (auto r : {bits_equal(P.x_m, Q.x_m, "x_m"), bits_equal(P.y_m, Q.y_m, "y_m"),
                 bits_equal(P.vx_m_per_s, Q.vx_m_per_s, "vx"), bits_equal(P.vy_m_per_s, Q.vy_m_per_s, "vy"),
                 bits_equal(P.fx_N, Q.fx_N, "fx"), bits_equal(P.fy_N, Q.fy_N, "fy"),
                 bits_equal(P.radius_m, Q.radius_m, "radius"), bits_equal(P.inv_mass_per_kg, Q.inv_mass_per_kg, "inv_mass"),
                 bits_equal(P.omega_rad_per_s, Q.omega_rad_per_s, "omega"), bits_equal(P.torque_N_m, Q.torque_N_m, "torque"),
                 bits_equal(P.theta_rad, Q.theta_rad, "theta"), bits_equal(a.contacts.fs_N, b.contacts.fs_N, "fs"),
                 bits_equal(a.contacts.c_mu_N_per_m, b.contacts.c_mu_N_per_m, "cohesion"),
                 bits_equal(a.neighbour.x_ref_m, b.neighbour.x_ref_m, "x_ref"),
                 bits_equal(a.neighbour.y_ref_m, b.neighbour.y_ref_m, "y_ref")}) {
    if (!r) return r;
  }
  for (auto r : {bits_equal(P.id, Q.id, "id"), bits_equal(a.contacts.i, b.contacts.i, "contact i"),
                 bits_equal(a.contacts.j, b.contacts.j, "contact j"),
                 bits_equal(a.wall_contacts.particle, b.wall_contacts.particle, "wall contact particle")}) {
    if (!r) return r;
  }
  if (auto r = bits_equal(a.contacts.bond, b.contacts.bond, "bond"); !r) return r;
  if (auto r = bits_equal(P.bonds_broken, Q.bonds_broken, "bonds_broken"); !r) return r;
  if (a.step != b.step || std::memcmp(&a.time_s, &b.time_s, sizeof(double)) != 0 ||
      std::memcmp(&a.dt_s, &b.dt_s, sizeof(double)) != 0) {
    return ::testing::AssertionFailure() << "step / time / dt differ";
  }
  if (a.walls.size() != b.walls.size()) return ::testing::AssertionFailure() << "wall count differs";
  for (std::size_t w = 0; w < a.walls.size(); ++w) {
    if (std::memcmp(&a.walls[w].p0_m, &b.walls[w].p0_m, sizeof(dem::Vec2)) != 0 ||
        std::memcmp(&a.walls[w].velocity_m_per_s, &b.walls[w].velocity_m_per_s, sizeof(dem::Vec2)) != 0) {
      return ::testing::AssertionFailure() << "wall " << w << " differs";
    }
  }
  if (a.counters.bonds_broken_tension != b.counters.bonds_broken_tension ||
      a.counters.bonds_broken_shear != b.counters.bonds_broken_shear || a.neighbour.rebuilds != b.neighbour.rebuilds) {
    return ::testing::AssertionFailure() << "counters differ";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace demla::test

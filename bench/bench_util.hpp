#pragma once
// Clocks, /proc read-outs and the settled-bed cache the DEM benchmarks share (Linux only).
#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "demla/dem/protocols.hpp"

namespace demla::bench {

// Wall clock (steady), s.
inline double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the whole process (all threads), s: on a shared machine it shows how much of
// the wall time the process actually ran.
inline double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A field of /proc/self/status in kB ("VmHWM:", "VmRSS:"), -1 if absent.
inline long status_kb(const char* key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(f, line)) {
    if (line.compare(0, len, key) == 0) return std::atol(line.c_str() + len + 1);
  }
  return -1;
}

// The three load averages of /proc/loadavg, as printed there.
inline std::string loadavg() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

// ---- The settled bed (make_settled_bed), cached on disk: settling takes minutes.
// The peer benchmark's bed (bench/peer_demla.cpp; bench/threads.cpp uses it too).
inline demla::dem::BedSpec peer_bed_spec(std::uint32_t n) {
  demla::dem::BedSpec spec;
  spec.count = n;
  spec.r_min_m = 1.0e-3;  // radii uniform in [r, 3r]
  spec.r_max_m = 3.0e-3;
  spec.density_kg_per_m3 = 2650.0;
  spec.k_normal_N_per_m = 1.0e6;
  spec.k_shear_N_per_m = 1.0e6;  // kn = kt
  spec.tan_phi_mu = 0.5;
  spec.gravity_m_per_s2 = 9.81;
  // Settled WITH free rotation, so that both the locked (base) and the free-rotation
  // variants start from a configuration in equilibrium (bench/dem_step.cpp does the same).
  spec.free_rotation = true;
  spec.settle_ratio = 3.0e-3;
  spec.threads = 1;  // a one-off (cached); one thread is robust on a shared machine
  return spec;
}

inline constexpr std::uint64_t kBedCacheMagic = 0x31646562616c6d64ULL;  // "dmlabed1"

inline std::string bed_cache_path(const std::string& dir, const demla::dem::BedSpec& s) {
  return dir + "/bed_n" + std::to_string(s.count) + "_seed" + std::to_string(s.seed) + ".bin";
}

// Cache: magic, the spec fields that define the bed, width, wall top, then x, y, r.
inline void write_bed_cache(const std::string& path, const demla::dem::BedSpec& s, const demla::dem::Scene& sc) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    const std::uint32_t n = static_cast<std::uint32_t>(sc.particles.x_m.size());
    const double hdr[] = {s.r_min_m, s.r_max_m, s.density_kg_per_m3, s.k_normal_N_per_m, s.k_shear_N_per_m,
                          s.tan_phi_mu, s.gravity_m_per_s2, s.settle_ratio, s.free_rotation ? 1.0 : 0.0,
                          sc.walls[0].p1_m.x, sc.walls[1].p0_m.y};
    f.write(reinterpret_cast<const char*>(&kBedCacheMagic), sizeof kBedCacheMagic);
    f.write(reinterpret_cast<const char*>(&n), sizeof n);
    f.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    for (const auto* v : {&sc.particles.x_m, &sc.particles.y_m, &sc.particles.radius_m}) {
      f.write(reinterpret_cast<const char*>(v->data()), static_cast<std::streamsize>(n * sizeof(double)));
    }
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp);
}

// The bed's scene (bed_scene() of the spec, no damping, the cached discs at rest); false if
// the cache is absent or was written for another spec.
inline bool read_bed_cache(const std::string& path, const demla::dem::BedSpec& s, demla::dem::Scene& sc) {
  std::ifstream f(path, std::ios::binary);
  std::uint64_t magic = 0;
  std::uint32_t n = 0;
  double hdr[11] = {};
  f.read(reinterpret_cast<char*>(&magic), sizeof magic);
  f.read(reinterpret_cast<char*>(&n), sizeof n);
  f.read(reinterpret_cast<char*>(hdr), sizeof hdr);
  if (!f || magic != kBedCacheMagic || n != s.count) return false;
  const double want[] = {s.r_min_m, s.r_max_m, s.density_kg_per_m3, s.k_normal_N_per_m, s.k_shear_N_per_m,
                         s.tan_phi_mu, s.gravity_m_per_s2, s.settle_ratio, s.free_rotation ? 1.0 : 0.0};
  for (std::size_t k = 0; k < std::size(want); ++k) {
    if (hdr[k] != want[k]) return false;
  }
  sc = demla::dem::bed_scene(s, hdr[9], hdr[10]);
  for (auto* v : {&sc.particles.x_m, &sc.particles.y_m, &sc.particles.radius_m}) {
    v->resize(n);
    f.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(double)));
  }
  return static_cast<bool>(f);
}

}  // namespace demla::bench

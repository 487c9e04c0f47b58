#pragma once
// OpenMP kept behind this header: the engine compiles and gives the same results without it
// (DEMLA_HAVE_OPENMP undefined = serial). Loops that run in parallel only write
// per-element outputs (or exact max / integer reductions), so their results do not depend
// on the thread count.
#if defined(DEMLA_HAVE_OPENMP)
#include <omp.h>
#define DEMLA_PRAGMA(x) _Pragma(#x)
#define DEMLA_OMP(x) DEMLA_PRAGMA(omp x)
#else
#define DEMLA_OMP(x)
#endif

#include <algorithm>
#include <cstdint>
#include <vector>

namespace demla::dem::detail {

// Inside a parallel region: this thread's number and the team size (0 and 1 without OpenMP).
#if defined(DEMLA_HAVE_OPENMP)
inline unsigned thread_num() { return static_cast<unsigned>(omp_get_thread_num()); }
inline unsigned team_size() { return static_cast<unsigned>(omp_get_num_threads()); }
#else
inline unsigned thread_num() { return 0u; }
inline unsigned team_size() { return 1u; }
#endif

// Wall-clock seconds, for the step's load balance (ThreadSplit) only.
#if defined(DEMLA_HAVE_OPENMP)
inline double wtime() { return omp_get_wtime(); }
#else
inline double wtime() { return 0.0; }
#endif

// The discs cut into nb contiguous blocks, one per thread, block b = [lo(b), lo(b + 1)): at
// the fractions of State::split (the step's load balance) when those cut into nb blocks,
// else evenly, [n b / nb, n (b + 1) / nb). Every pass that uses it computes the same values
// for any cut; the step and the neighbour rebuild share it, so that each thread reads and
// writes the discs whose cache lines it already holds (a line moved between the two cores of
// the test machine costs ~230 ns).
struct DiscCut {
  const std::vector<double>* cut = nullptr;  // State::split.cut ([nb + 1] fractions), or null
  std::uint32_t n = 0, nb = 1;
  std::uint32_t lo(std::uint32_t b) const {
    if (b >= nb) return n;
    if (cut != nullptr && cut->size() == nb + 1u) return std::min(n, static_cast<std::uint32_t>((*cut)[b] * n));
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(n) * b / nb);
  }
};

// Threads a loop of `work` items should use: 1 for small loops (fork/join would cost more).
inline int threads_for(int requested, long work, long min_per_thread = 2048) {
  if (requested <= 1 || work < 2 * min_per_thread) return 1;
  const long cap = work / min_per_thread;
  return static_cast<int>(cap < requested ? cap : requested);
}

}  // namespace demla::dem::detail

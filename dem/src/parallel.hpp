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

// Threads a loop of `work` items should use: 1 for small loops (fork/join would cost more).
inline int threads_for(int requested, long work, long min_per_thread = 2048) {
  if (requested <= 1 || work < 2 * min_per_thread) return 1;
  const long cap = work / min_per_thread;
  return static_cast<int>(cap < requested ? cap : requested);
}

}  // namespace demla::dem::detail

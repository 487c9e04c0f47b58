#pragma once
// The engine's threads kept behind this header: it compiles and gives the same results
// without them (DEMLA_HAVE_THREADS undefined = serial). Loops that run in parallel only write
// per-element outputs (or per-block partial results combined in block order), so their
// results do not depend on the thread count.
//
// A parallel pass is parallel_blocks(nb, body): body(b) for the nb blocks at once, block 0 on
// the calling thread and block b on worker b of the calling thread's team (started on first
// use and kept; parallel.cpp). A thread waiting for the others (for work, at a barrier, at the
// end of a pass) spins for at most the spin time (demla/dem/threads.hpp), then sleeps until
// woken; once a thread of a pass is seen preempted (a shared core), the passes run on one
// thread for a while: on an idle machine a hand-over costs a cache line, and on a shared one
// no pass waits for another job's time slice.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace demla::dem::detail {

// Monotonic wall-clock seconds, for the step's load balance (ThreadSplit) only.
inline double wtime() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using BlockFn = void (*)(void* ctx, std::uint32_t b);

// fn(ctx, b) for b in [0, nb) on nb threads (the caller runs b = 0); returns when all are done.
// nb >= 2. A body must not throw (as an OpenMP region: the program terminates).
void run_blocks(std::uint32_t nb, BlockFn fn, void* ctx);

// Inside a body of parallel_blocks: returns once every block of the pass has reached it.
// Outside one (or in a pass of one block): returns at once.
void team_barrier();

// True for a while (ThreadWait::back_off_ms) after a thread of a pass was seen preempted:
// its core is shared, and a pass would wait for its time slice. Passes then run on one
// thread (the same results).
bool backing_off();

template <class F>
void parallel_blocks(std::uint32_t nb, F&& body) {
  using Body = std::remove_reference_t<F>;
  if (nb <= 1) {
    if (nb == 1) body(0u);
    return;
  }
  run_blocks(
      nb, [](void* ctx, std::uint32_t b) { (*static_cast<Body*>(ctx))(b); },
      const_cast<void*>(static_cast<const void*>(&body)));
}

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

// Threads a loop of `work` items should use: 1 for small loops (the hand-overs would cost
// more), while backing off, and always in a build without threads (DEMLA_HAVE_THREADS).
int threads_for(int requested, long work, long min_per_thread = 2048);

}  // namespace demla::dem::detail

#pragma once
// How the DEM engine's threads wait for each other (Scene::threads > 1). Scheduling only:
// results never depend on it (nor on how many threads a pass runs on).
//
// A thread waiting for work, at a barrier or for the end of a pass spins for at most the
// spin time, then sleeps until woken. With back_off (the default) each thread of a pass
// measures its work and its waits; once the threads are seen not running at once (a spinning
// thread finding a gap of 0.5 ms in its clock; a wait of 0.5 ms, longer than the work before
// it; or, over 10 ms of passes, waits above half the work), the passes run on one thread for
// back_off_ms (twice as long, up to 16 x, when it happens again within 0.1 s of the end of the
// last back-off), then on all of them again: on a shared machine about one thread's speed, on
// an idle one the full speed-up. Why, and the figures: docs/measurements/benchmarks.md,
// "Threads" (bench/threads.cpp measures the choices).
namespace demla::dem {

struct ThreadWait {
  double spin_us = 20.0;       // spin at most this long, microseconds (>= 0; infinity = never sleep)
  bool back_off = true;        // passes on one thread for back_off_ms when threads do not run at once
  double back_off_ms = 200.0;  // >= 0
};

// Process-wide; takes effect at the next wait (and clears a back-off under way). Throws
// std::invalid_argument on a negative or NaN time.
void set_thread_wait(const ThreadWait& wait);
ThreadWait thread_wait();

}  // namespace demla::dem

// The engine's teams of threads (dem/src/parallel.cpp): every block once on its own thread,
// barriers, hand-overs under each wait policy, the back-off after a preempted thread.
#include "parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "demla/dem/threads.hpp"
#include "demla_test/dem_fixtures.hpp"

using namespace demla::dem;
using detail::parallel_blocks;

namespace {

// For one test: this wait policy, then the one before.
struct WaitPolicy {
  ThreadWait saved = thread_wait();
  explicit WaitPolicy(const ThreadWait& w) { set_thread_wait(w); }
  ~WaitPolicy() { set_thread_wait(saved); }
  WaitPolicy(const WaitPolicy&) = delete;
  WaitPolicy& operator=(const WaitPolicy&) = delete;
};

ThreadWait policy(double spin_us, bool back_off, double back_off_ms = 200.0) {
  ThreadWait w;
  w.spin_us = spin_us;
  w.back_off = back_off;
  w.back_off_ms = back_off_ms;
  return w;
}

// A pass of two blocks in which block 1 sleeps `ms` (as a thread preempted for a time slice).
void pass_with_a_late_block(int ms) {
  parallel_blocks(2u, [&](std::uint32_t b) {
    if (b == 1) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  });
}

}  // namespace

#if defined(DEMLA_HAVE_THREADS)

TEST(Parallel, EveryBlockRunsOnceOnItsOwnThreadBlockZeroOnTheCaller) {
  const WaitPolicy wp(policy(20.0, false));
  for (std::uint32_t nb : {2u, 3u, 5u, 2u}) {
    std::vector<std::atomic<int>> calls(nb);
    std::vector<std::thread::id> who(nb);
    parallel_blocks(nb, [&](std::uint32_t b) {
      calls[b].fetch_add(1);
      who[b] = std::this_thread::get_id();
    });
    const std::set<std::thread::id> distinct(who.begin(), who.end());
    EXPECT_EQ(distinct.size(), nb);
    EXPECT_EQ(who[0], std::this_thread::get_id());
    for (std::uint32_t b = 0; b < nb; ++b) EXPECT_EQ(calls[b].load(), 1) << "block " << b << " of " << nb;
  }
}

TEST(Parallel, BarrierSeparatesTheHalvesOfAPassUnderEveryWaitPolicy) {
  // Each block writes its slot, waits, then reads every slot: a barrier that let a block
  // through early would show a stale slot. Many passes, so that the hand-overs race (a lost
  // wake-up hangs the test: ctest's timeout).
  const double spins[] = {0.0, 2.0, 20.0, INFINITY};
  for (double spin : spins) {
    const WaitPolicy wp(policy(spin, false));
    const std::uint32_t nb = 3;
    std::vector<std::uint64_t> slot(nb * 16, 0);  // a cache line per block
    std::vector<std::uint64_t> seen(nb, 0);
    // Never sleeping, 3 threads on a 2-core machine wait for time slices: few passes.
    const int passes = std::isinf(spin) ? 30 : 2000;
    std::uint64_t bad = 0;
    for (int k = 1; k <= passes; ++k) {
      parallel_blocks(nb, [&](std::uint32_t b) {
        slot[b * 16] = static_cast<std::uint64_t>(k) * (b + 1);
        detail::team_barrier();
        std::uint64_t sum = 0;
        for (std::uint32_t e = 0; e < nb; ++e) sum += slot[e * 16];
        detail::team_barrier();  // nobody writes the next pass's value before all have read
        seen[b] = sum;
      });
      for (std::uint32_t b = 0; b < nb; ++b) bad += seen[b] != static_cast<std::uint64_t>(k) * 6u;
    }
    EXPECT_EQ(bad, 0u) << "spin " << spin << " us";
  }
}

TEST(Parallel, APreemptedThreadSendsThePassesToOneThreadForTheBackOff) {
  // Block 1 late by 20 ms (> 0.1 ms, and longer than block 0 took): the caller waited for a
  // thread that did not run, as for one preempted by another job on its core.
  {
    const WaitPolicy wp(policy(20.0, true, 60'000.0));
    EXPECT_FALSE(detail::backing_off());
    EXPECT_EQ(detail::threads_for(2, 1'000'000), 2);
    pass_with_a_late_block(20);
    EXPECT_TRUE(detail::backing_off());
    EXPECT_EQ(detail::threads_for(2, 1'000'000), 1);
    set_thread_wait(policy(20.0, true, 60'000.0));  // a new policy clears the back-off
    EXPECT_FALSE(detail::backing_off());
  }
  {
    // The back-off ends after back_off_ms.
    const WaitPolicy wp(policy(20.0, true, 5.0));
    pass_with_a_late_block(20);
    EXPECT_TRUE(detail::backing_off());
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    EXPECT_FALSE(detail::backing_off());
    EXPECT_EQ(detail::threads_for(2, 1'000'000), 2);
  }
  {
    // Without back-off the passes keep every thread.
    const WaitPolicy wp(policy(20.0, false));
    pass_with_a_late_block(20);
    EXPECT_FALSE(detail::backing_off());
    EXPECT_EQ(detail::threads_for(2, 1'000'000), 2);
  }
}

#endif  // DEMLA_HAVE_THREADS

TEST(Parallel, ThreadsForCapsByWork) {
  const demla::test::KeepEveryThread keep;
  EXPECT_EQ(detail::threads_for(1, 1'000'000), 1);
  EXPECT_EQ(detail::threads_for(4, 4095), 1);  // below 2 x 2048 items: one thread
#if defined(DEMLA_HAVE_THREADS)
  EXPECT_EQ(detail::threads_for(4, 4096), 2);
  EXPECT_EQ(detail::threads_for(4, 1'000'000), 4);
#else
  EXPECT_EQ(detail::threads_for(4, 1'000'000), 1);
#endif
}

TEST(ThreadWait, NegativeOrNaNTimesAreRefusedWithTheFieldNamed) {
  const ThreadWait before = thread_wait();
  auto message = [](const ThreadWait& w) {
    try {
      set_thread_wait(w);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(policy(-1.0, true)).find("spin_us"), std::string::npos);
  EXPECT_NE(message(policy(NAN, true)).find("spin_us"), std::string::npos);
  EXPECT_NE(message(policy(20.0, true, -5.0)).find("back_off_ms"), std::string::npos);
  // A refused policy leaves the one in force.
  EXPECT_EQ(thread_wait().spin_us, before.spin_us);
  EXPECT_EQ(thread_wait().back_off, before.back_off);
  EXPECT_EQ(thread_wait().back_off_ms, before.back_off_ms);
  // Infinity (never sleep) is a valid spin time and reads back as such.
  {
    const WaitPolicy wp(policy(INFINITY, false));
    EXPECT_TRUE(std::isinf(thread_wait().spin_us));
  }
  EXPECT_EQ(thread_wait().spin_us, before.spin_us);
}

// The engine's teams of threads (parallel.hpp) and their wait policy (demla/dem/threads.hpp).
//
// Each thread that starts a parallel pass has its own team: workers 1 .. k, started on first
// use and kept until that thread exits. A pass publishes (fn, ctx, nb) and bumps the team's
// `go` word; every worker runs its block if it has one (b < nb) and counts itself off
// `pending`; the caller runs block 0, then waits for pending = 0. A barrier is a counter and a
// generation word. Every wait is wait_for_change(): spin for at most the spin time, then
// sleep on the word (a futex on Linux) until the thread that changes it wakes the sleepers.
// A thread of a pass seen preempted (its core is shared: see kPreemptedNs) makes the passes
// run on one thread for the back-off time (ThreadWait; threads_for() asks backing_off()).
#include "parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "demla/dem/threads.hpp"

#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace demla::dem {

namespace {

// The wait policy (ThreadWait), read at every wait. INT64_MAX = spin without end.
std::atomic<std::int64_t> g_spin_ns{static_cast<std::int64_t>(ThreadWait{}.spin_us * 1e3)};
std::atomic<bool> g_back_off{ThreadWait{}.back_off};
std::atomic<std::int64_t> g_back_off_ns{static_cast<std::int64_t>(ThreadWait{}.back_off_ms * 1e6)};
std::atomic<std::int64_t> g_one_thread_until_ns{0};  // steady clock: passes on one thread until then

// A thread of a pass counts as preempted (its core is shared: another job's time slice, a
// millisecond or more; interrupts take microseconds) when a spinning thread sees this gap
// between two looks at the clock, or when a thread waits this long for the others at a
// barrier or at the end of a pass, and longer than its own share of the pass took.
constexpr std::int64_t kPreemptedNs = 100'000;

inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// A thread of a pass was preempted at t: with back-off, passes run on one thread for a while.
void note_preemption(std::int64_t t) {
  if (g_back_off.load(std::memory_order_relaxed)) {
    g_one_thread_until_ns.store(t + g_back_off_ns.load(std::memory_order_relaxed), std::memory_order_relaxed);
  }
}

// A wait of a thread of a pass (at a barrier, at its end) from `arrived` to now, after its own
// share of the pass took arrived - started.
void check_wait(std::int64_t started, std::int64_t arrived) {
  const std::int64_t t = now_ns();
  if (t - arrived > std::max(kPreemptedNs, arrived - started)) note_preemption(t);
}

thread_local std::int64_t tl_block_start_ns = 0;  // when this thread began its block of the pass

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// A word threads wait on until it changes, with the count of those asleep on it (so that the
// thread changing it makes the wake-up call only when someone sleeps).
struct alignas(64) WaitWord {
  std::atomic<std::uint32_t> value{0};
  std::atomic<std::uint32_t> sleepers{0};
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));

  // Returns once value != old: spins for at most the spin time, then sleeps. t0: now_ns().
  void wait_for_change(std::uint32_t old, std::int64_t t0) {
    if (value.load(std::memory_order_acquire) != old) return;
    std::int64_t last = t0;
    for (std::uint32_t k = 1;; ++k) {
      cpu_relax();
      if (value.load(std::memory_order_acquire) != old) return;
      if ((k & 15u) != 0) continue;
      const std::int64_t t = now_ns();
      if (t - last > kPreemptedNs) note_preemption(t);
      if (t - t0 >= g_spin_ns.load(std::memory_order_relaxed)) break;
      last = t;
    }
    // Sleep. The seq_cst increment before the re-check pairs with the seq_cst change and
    // sleeper check in wake(): either this thread sees the change or wake() sees a sleeper.
    for (;;) {
      sleepers.fetch_add(1, std::memory_order_seq_cst);
      if (value.load(std::memory_order_seq_cst) == old) sleep_while(old);
      sleepers.fetch_sub(1, std::memory_order_relaxed);
      if (value.load(std::memory_order_acquire) != old) return;
    }
  }

  // After a change of value: wakes the threads asleep on it.
  void wake() {
    if (sleepers.load(std::memory_order_seq_cst) == 0) return;
#if defined(__linux__)
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&value), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
#else
    value.notify_all();
#endif
  }

 private:
  void sleep_while(std::uint32_t old) {
#if defined(__linux__)
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&value), FUTEX_WAIT_PRIVATE, old, nullptr, nullptr, 0);
#else
    value.wait(old, std::memory_order_seq_cst);
#endif
  }
};

class Team;
thread_local Team* tl_team = nullptr;  // the team whose pass this thread is running, if any

inline void call_block(detail::BlockFn fn, void* ctx, std::uint32_t b) noexcept { fn(ctx, b); }

class Team {
 public:
  Team() = default;
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() {
    stop_.store(true, std::memory_order_relaxed);
    go_.value.fetch_add(1, std::memory_order_seq_cst);
    go_.wake();
    for (std::thread& t : workers_) t.join();
  }

  void run(std::uint32_t nb, detail::BlockFn fn, void* ctx) {
    grow(nb - 1);
    fn_ = fn;
    ctx_ = ctx;
    nb_ = nb;
    const std::uint32_t nw = static_cast<std::uint32_t>(workers_.size());
    pending_.value.store(nw, std::memory_order_relaxed);
    go_.value.fetch_add(1, std::memory_order_seq_cst);  // publishes the pass (release)
    go_.wake();
    Team* const outer = tl_team;
    const std::int64_t outer_start = tl_block_start_ns;
    tl_team = this;
    tl_block_start_ns = now_ns();
    call_block(fn, ctx, 0);
    tl_team = outer;
    std::uint32_t v = pending_.value.load(std::memory_order_acquire);
    if (v != 0) {
      const std::int64_t arrived = now_ns();
      do {
        pending_.wait_for_change(v, now_ns());
      } while ((v = pending_.value.load(std::memory_order_acquire)) != 0);
      check_wait(tl_block_start_ns, arrived);
    }
    tl_block_start_ns = outer_start;
  }

  void barrier() {
    const std::uint32_t gen = barrier_.value.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == nb_) {
      arrived_.store(0, std::memory_order_relaxed);
      barrier_.value.fetch_add(1, std::memory_order_seq_cst);
      barrier_.wake();
    } else {
      const std::int64_t arrived = now_ns();
      barrier_.wait_for_change(gen, arrived);
      check_wait(tl_block_start_ns, arrived);
    }
  }

 private:
  // At least k workers (between passes: every worker is waiting on go_).
  void grow(std::uint32_t k) {
    while (workers_.size() < k) {
      const std::uint32_t id = static_cast<std::uint32_t>(workers_.size()) + 1;
      workers_.emplace_back(&Team::work, this, id, go_.value.load(std::memory_order_relaxed));
    }
  }

  void work(std::uint32_t id, std::uint32_t seen) {
    for (;;) {
      go_.wait_for_change(seen, now_ns());
      seen = go_.value.load(std::memory_order_acquire);
      if (stop_.load(std::memory_order_relaxed)) return;
      if (id < nb_) {
        tl_team = this;
        tl_block_start_ns = now_ns();
        call_block(fn_, ctx_, id);
        tl_team = nullptr;
      }
      if (pending_.value.fetch_sub(1, std::memory_order_seq_cst) == 1) pending_.wake();
    }
  }

  std::vector<std::thread> workers_;
  detail::BlockFn fn_ = nullptr;  // the pass: written before go_ changes, read after
  void* ctx_ = nullptr;
  std::uint32_t nb_ = 0;
  std::atomic<bool> stop_{false};
  WaitWord go_;       // bumped once per pass (and at the end)
  WaitWord pending_;  // workers still in the pass
  WaitWord barrier_;  // bumped once per barrier
  alignas(64) std::atomic<std::uint32_t> arrived_{0};
};

}  // namespace

void set_thread_wait(const ThreadWait& wait) {
  auto check = [](const char* what, double v) {
    if (!(v >= 0.0)) throw std::invalid_argument(std::string("thread wait: ") + what + " = " + std::to_string(v) + " must be >= 0");
  };
  check("spin_us", wait.spin_us);
  check("back_off_ms", wait.back_off_ms);
  auto to_ns = [](double v) { return v >= 9.0e18 ? INT64_MAX : static_cast<std::int64_t>(v); };
  g_spin_ns.store(to_ns(wait.spin_us * 1e3), std::memory_order_relaxed);
  g_back_off_ns.store(to_ns(wait.back_off_ms * 1e6), std::memory_order_relaxed);
  g_back_off.store(wait.back_off, std::memory_order_relaxed);
  g_one_thread_until_ns.store(0, std::memory_order_relaxed);
}

ThreadWait thread_wait() {
  auto from_ns = [](std::int64_t ns, double per) {
    return ns == INT64_MAX ? std::numeric_limits<double>::infinity() : static_cast<double>(ns) / per;
  };
  ThreadWait w;
  w.spin_us = from_ns(g_spin_ns.load(std::memory_order_relaxed), 1e3);
  w.back_off = g_back_off.load(std::memory_order_relaxed);
  w.back_off_ms = from_ns(g_back_off_ns.load(std::memory_order_relaxed), 1e6);
  return w;
}

namespace detail {

void run_blocks(std::uint32_t nb, BlockFn fn, void* ctx) {
  static thread_local Team team;
  team.run(nb, fn, ctx);
}

void team_barrier() {
  if (tl_team != nullptr) tl_team->barrier();
}

bool backing_off() {
  const std::int64_t until = g_one_thread_until_ns.load(std::memory_order_relaxed);
  return until != 0 && now_ns() < until;
}

int threads_for(int requested, long work, long min_per_thread) {
#if defined(DEMLA_HAVE_THREADS)
  if (requested <= 1 || work < 2 * min_per_thread || backing_off()) return 1;
  const long cap = work / min_per_thread;
  return static_cast<int>(cap < requested ? cap : requested);
#else
  (void)requested;
  (void)work;
  (void)min_per_thread;
  return 1;
#endif
}

}  // namespace detail

}  // namespace demla::dem

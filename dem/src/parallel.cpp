// The engine's teams of threads (parallel.hpp) and their wait policy (demla/dem/threads.hpp).
//
// Each thread that starts a parallel pass has its own team: workers 1 .. k, started on first
// use and kept until that thread exits. A pass publishes (fn, ctx, nb) and bumps the team's
// `go` word; every worker runs its block if it has one (b < nb) and counts itself off
// `pending`; the caller runs block 0, then waits for pending = 0. A barrier is a counter and a
// generation word. Every wait is wait_for_change(): spin for at most the spin time, then
// sleep on the word (a futex on Linux) until the thread that changes it wakes the sleepers.
// When the threads of a pass are seen not running at once (a shared core: note_preemption),
// the passes run on one thread for the back-off time (ThreadWait; threads_for() asks
// backing_off()).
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
std::atomic<int> g_back_off_level{0};                 // the back-off lasts back_off_ns << level

// Whether a pass's threads run at once. Each thread of a pass measures its work and its waits
// (at barriers, and the caller at the end of the pass). They do not (a shared core: another
// job's time slices, a millisecond or more; or two threads of the pass on one core), and the
// passes run on one thread for a while, when:
//  - a spinning thread sees a gap of kPreemptedNs between two looks at the clock (it was
//    preempted; interrupts take microseconds);
//  - a thread waits kPreemptedNs at once, and longer than it worked since its last wait;
//  - over kWindowNs of a thread's passes it waited more than half as long as it worked: two
//    threads would then beat one by less than 1.33 (they lose to it once waits exceed work).
// On an idle machine the waits are the imbalance and the hand-overs, a few per cent of the work.
constexpr std::int64_t kPreemptedNs = 500'000;
constexpr std::int64_t kWindowNs = 10'000'000;
// A back-off that follows the end of the previous one within this time (the threads still do
// not run at once) lasts twice as long, up to 2^kMaxBackOffLevel times back_off_ms.
constexpr std::int64_t kQuickReturnNs = 100'000'000;
constexpr int kMaxBackOffLevel = 4;

inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The threads of a pass were seen not running at once at t: with back-off, passes run on one
// thread for a while.
void note_preemption(std::int64_t t) {
  if (!g_back_off.load(std::memory_order_relaxed)) return;
  const std::int64_t prev_until = g_one_thread_until_ns.load(std::memory_order_relaxed);
  if (t < prev_until) return;  // already backing off (a pass that started before)
  int level = g_back_off_level.load(std::memory_order_relaxed);
  level = prev_until != 0 && t - prev_until < kQuickReturnNs ? std::min(level + 1, kMaxBackOffLevel) : 0;
  g_back_off_level.store(level, std::memory_order_relaxed);
  const std::int64_t base = g_back_off_ns.load(std::memory_order_relaxed);  // INT64_MAX: for ever
  const std::int64_t d = base > (INT64_MAX >> kMaxBackOffLevel) ? INT64_MAX : base << level;
  g_one_thread_until_ns.store(t > INT64_MAX - d ? INT64_MAX : t + d, std::memory_order_relaxed);
}

// This thread's clock of its passes' work and waits (see note_preemption).
struct PassClock {
  std::int64_t since = 0;   // start of the current stretch of work
  std::int64_t work = 0;    // over the current window
  std::int64_t waited = 0;

  void start(std::int64_t t) { since = t; }
  // Work up to t (the end of this thread's block).
  void worked_until(std::int64_t t) {
    work += t - since;
    since = t;
    close_window(t);
  }
  // Work up to `arrived`, then a wait until `done`.
  void waited_from(std::int64_t arrived, std::int64_t done) {
    const std::int64_t stretch = arrived - since, wait = done - arrived;
    work += stretch;
    waited += wait;
    since = done;
    if (wait > std::max(kPreemptedNs, stretch)) note_preemption(done);
    close_window(done);
  }
  void close_window(std::int64_t t) {
    if (work + waited < kWindowNs) return;
    if (2 * waited > work) note_preemption(t);
    work = waited = 0;
  }
};
thread_local PassClock tl_clock;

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
    for (std::uint32_t k = 1; g_spin_ns.load(std::memory_order_relaxed) > 0; ++k) {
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
    tl_team = this;
    tl_clock.start(now_ns());
    call_block(fn, ctx, 0);
    tl_team = outer;
    const std::int64_t arrived = now_ns();
    std::uint32_t v = pending_.value.load(std::memory_order_acquire);
    if (v == 0) {
      tl_clock.worked_until(arrived);
      return;
    }
    do {
      pending_.wait_for_change(v, now_ns());
    } while ((v = pending_.value.load(std::memory_order_acquire)) != 0);
    tl_clock.waited_from(arrived, now_ns());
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
      tl_clock.waited_from(arrived, now_ns());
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
        tl_clock.start(now_ns());
        call_block(fn_, ctx_, id);
        tl_team = nullptr;
        tl_clock.worked_until(now_ns());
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
  g_back_off_level.store(0, std::memory_order_relaxed);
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

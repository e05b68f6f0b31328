#pragma once
// The deadline watchdog's solver side: the optimizer runs on its own thread; the control
// thread hands it a job and takes its answer only if it is ready by the deadline.
//
//   control thread                         worker thread
//   post(job)  -- job slot, seq+1, wake -->  solve(job) ... answer slot, done=seq, wake
//   wait_answer(deadline) <-- ready? ------  (or still solving: the control thread gives up at
//                                             the deadline, uses its fallback, counts a miss)
//
// One job is in flight at a time. While the worker is still busy with an old job (overrun or a
// hung solver), post() refuses the new one and the tick falls back at once; the loop never
// waits for the worker beyond its deadline, so a solver that never returns cannot stop it.
// A late answer is recognised by its sequence number and discarded.
//
// Control-thread cost: post() is one copy and one FUTEX_WAKE; wait_answer() is a FUTEX_WAIT
// with an absolute CLOCK_MONOTONIC timeout. No allocation, no locks.
//
// On destruction the worker is asked to stop and joined if it stops within `join_timeout`;
// a hung worker is detached (its shared state stays alive with it).
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <type_traits>

#include "stickslip/runtime/clock.hpp"
#include "stickslip/runtime/futex.hpp"

namespace stickslip::daemon::supervisor {

// Passed to the solver: the absolute deadline of this job and a cancel flag (set when the
// deadline has passed or the worker is stopping) for solvers that can stop early.
struct SolveContext {
  int64_t deadline_ns = 0;
  const std::atomic<bool>* cancel = nullptr;
  bool cancelled() const noexcept { return cancel->load(std::memory_order_relaxed); }
};

// What the worker runs: a concrete solver type (the call is direct, no virtual dispatch) with
// its Job and Answer types and
//   void solve(const Job&, Answer&, const SolveContext&) noexcept   (on the worker thread)
template <class S>
concept DeadlineSolver = requires(S& s, const typename S::Job& job, typename S::Answer& out,
                                  const SolveContext& ctx) {
  { s.solve(job, out, ctx) } noexcept;
};

template <DeadlineSolver Solver>
class DeadlineWorker {
 public:
  using Job = typename Solver::Job;
  using Answer = typename Solver::Answer;
  static_assert(std::is_trivially_copyable_v<Job> && std::is_trivially_copyable_v<Answer>);
  enum class Post : uint8_t { Posted, Busy };

  // `solver` must outlive the worker thread (keep it in a shared_ptr if the solver may hang).
  explicit DeadlineWorker(std::shared_ptr<Solver> solver)
      : s_(std::make_shared<Shared>()) {
    s_->solver = std::move(solver);
    std::thread([s = s_] { run(*s); }).swap(thread_);
  }
  ~DeadlineWorker() { stop(std::chrono::milliseconds(500)); }
  DeadlineWorker(const DeadlineWorker&) = delete;
  DeadlineWorker& operator=(const DeadlineWorker&) = delete;

  // Control thread: hands over a job due by deadline_ns; Busy if the previous one is unfinished.
  Post post(const Job& job, int64_t deadline_ns) noexcept {
    Shared& s = *s_;
    const uint32_t seq = s.posted.load(std::memory_order_relaxed);
    if (s.done.load(std::memory_order_acquire) != seq) {
      ++busy_refusals_;
      return Post::Busy;
    }
    s.job = job;
    s.deadline_ns = deadline_ns;
    s.cancel.store(false, std::memory_order_relaxed);
    s.posted.store(seq + 1, std::memory_order_release);
    runtime::futex_wake_all(s.posted);
    return Post::Posted;
  }

  // Control thread: waits until the posted job is answered or deadline_ns passes. True with the
  // answer copied to `out`; false on a miss (the job is told to cancel and its answer, if it ever
  // comes, is discarded).
  bool wait_answer(int64_t deadline_ns, Answer& out) noexcept {
    Shared& s = *s_;
    const uint32_t seq = s.posted.load(std::memory_order_relaxed);
    for (;;) {
      const uint32_t d = s.done.load(std::memory_order_acquire);
      if (d == seq) {
        out = s.answer;
        return true;
      }
      if (runtime::now_ns() >= deadline_ns) break;
      runtime::futex_wait_until(s.done, d, deadline_ns);
    }
    s.cancel.store(true, std::memory_order_relaxed);
    return false;
  }

  // True while a job is unfinished (e.g. a hung solve).
  bool busy() const noexcept {
    return s_->done.load(std::memory_order_acquire) != s_->posted.load(std::memory_order_relaxed);
  }
  uint64_t busy_refusals() const noexcept { return busy_refusals_; }
  uint64_t late_answers() const noexcept { return s_->late.load(std::memory_order_relaxed); }

  // Stops the worker; joins it if it stops in time, else detaches it. Returns true if joined.
  template <class Dur>
  bool stop(Dur join_timeout) {
    if (!thread_.joinable()) return true;
    Shared& s = *s_;
    s.stop.store(true, std::memory_order_release);
    s.cancel.store(true, std::memory_order_relaxed);
    s.posted.fetch_add(1, std::memory_order_release);  // wakes an idle worker
    runtime::futex_wake_all(s.posted);
    const int64_t until =
        runtime::now_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(join_timeout).count();
    while (!s.exited.load(std::memory_order_acquire) && runtime::now_ns() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (s.exited.load(std::memory_order_acquire)) {
      thread_.join();
      return true;
    }
    thread_.detach();  // hung inside solve(): it keeps `s_` alive; the process exits without it
    return false;
  }

 private:
  struct Shared {
    std::shared_ptr<Solver> solver;
    alignas(64) std::atomic<uint32_t> posted{0};
    alignas(64) std::atomic<uint32_t> done{0};
    std::atomic<bool> cancel{false};
    std::atomic<bool> stop{false};
    std::atomic<bool> exited{false};
    std::atomic<uint64_t> late{0};
    Job job{};
    int64_t deadline_ns = 0;
    Answer answer{};
  };

  static void run(Shared& s) {
    uint32_t handled = 0;
    for (;;) {
      uint32_t p = s.posted.load(std::memory_order_acquire);
      while (p == handled && !s.stop.load(std::memory_order_acquire)) {
        runtime::futex_wait_until(s.posted, p, 0);
        p = s.posted.load(std::memory_order_acquire);
      }
      if (s.stop.load(std::memory_order_acquire)) break;
      handled = p;
      const Job job = s.job;
      SolveContext ctx{s.deadline_ns, &s.cancel};
      Answer a{};
      s.solver->solve(job, a, ctx);
      if (runtime::now_ns() > ctx.deadline_ns) s.late.fetch_add(1, std::memory_order_relaxed);
      s.answer = a;
      s.done.store(p, std::memory_order_release);
      runtime::futex_wake_all(s.done);
    }
    s.exited.store(true, std::memory_order_release);
  }

  std::shared_ptr<Shared> s_;
  std::thread thread_;
  uint64_t busy_refusals_ = 0;
};

}  // namespace stickslip::daemon::supervisor

#include "worker_team.hpp"

#include <stdexcept>

namespace vibrheo::dem {

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

WorkerTeam::WorkerTeam(int n_threads) : n_(n_threads) {
  if (n_threads < 1) throw std::invalid_argument("threads must be >= 1");
  for (int t = 1; t < n_; ++t) threads_.emplace_back([this, t] { worker_loop(t); });
}

WorkerTeam::~WorkerTeam() {
  stop_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  generation_.notify_all();
  for (auto& th : threads_) th.join();
}

void WorkerTeam::wait_while_equal(const std::atomic<std::uint64_t>& a, std::uint64_t value) {
  // About 50 microseconds of spinning (pause is ~65 cycles on Zen), then yield the core between looks.
  for (int k = 0; a.load(std::memory_order_acquire) == value; ++k) {
    if (k < 2000)
      cpu_relax();
    else
      std::this_thread::yield();
  }
}

void WorkerTeam::wait_for_work(std::uint64_t seen) {
  // Between steps a worker spins (the next step comes within microseconds); a team left idle (the caller
  // writing a checkpoint, or another simulation running meanwhile) must not burn a core, which also slows
  // the caller's core on these machines: after ~1 ms of spinning and yielding the worker sleeps on the
  // generation counter (a futex; run() wakes it).
  for (int k = 0; generation_.load(std::memory_order_acquire) == seen; ++k) {
    if (k < 2000) {
      cpu_relax();
    } else if (k < 2000 + idle_yields) {
      std::this_thread::yield();
    } else {
      // seq_cst on both sides (here and in run()): either run() sees the sleeper and notifies, or the
      // wait sees the new generation and returns at once.
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      generation_.wait(seen, std::memory_order_seq_cst);
      sleepers_.fetch_sub(1, std::memory_order_seq_cst);
    }
  }
}

void WorkerTeam::worker_loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    wait_for_work(seen);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    try {
      (*work_)(t);
    } catch (...) {
      if (!failed_.exchange(true)) error_ = std::current_exception();
    }
    finished_.fetch_add(1, std::memory_order_acq_rel);
  }
}

void WorkerTeam::run(const std::function<void(int)>& work) {
  if (n_ == 1) {
    work(0);
    return;
  }
  work_ = &work;
  finished_.store(0, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
  try {
    work(0);
  } catch (...) {
    if (!failed_.exchange(true)) error_ = std::current_exception();
  }
  for (int k = 0; finished_.load(std::memory_order_acquire) != n_ - 1; ++k) {
    if (k < 2000)
      cpu_relax();
    else
      std::this_thread::yield();
  }
  if (failed_.exchange(false)) {
    auto e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

void WorkerTeam::barrier() {
  if (n_ == 1) return;
  const std::uint64_t phase = phase_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == n_ - 1) {
    arrived_.store(0, std::memory_order_relaxed);
    phase_.fetch_add(1, std::memory_order_acq_rel);
  } else {
    wait_while_equal(phase_, phase);
  }
}

}  // namespace vibrheo::dem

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

void WorkerTeam::worker_loop(int t) {
  std::uint64_t seen = 0;
  for (;;) {
    wait_while_equal(generation_, seen);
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
  generation_.fetch_add(1, std::memory_order_acq_rel);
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

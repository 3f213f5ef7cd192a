#pragma once
// A fixed team of threads for the phases of one time step: the caller is thread 0, the others wait
// for work between calls. Synchronisation is by spinning on atomics (a step is tens to hundreds of
// microseconds; a futex wake costs several), falling back to yielding after a while, and an idle worker
// sleeps (std::atomic::wait, a futex) after ~1 ms, so that an idle or oversubscribed team does not burn a
// core.

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace vibrheo::dem {

class WorkerTeam {
public:
  /// A team of `n_threads` (>= 1): n_threads - 1 worker threads are started.
  explicit WorkerTeam(int n_threads);
  ~WorkerTeam();
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return n_; }
  /// Runs work(t) on every thread t of the team (t = 0 on the caller) and returns when all are done.
  /// An exception thrown by any thread is rethrown here (the first one).
  void run(const std::function<void(int)>& work);
  /// Inside run(): waits until every thread of the team has arrived.
  void barrier();

private:
  void worker_loop(int t);
  static void wait_while_equal(const std::atomic<std::uint64_t>& a, std::uint64_t value);
  void wait_for_work(std::uint64_t seen);
  static constexpr int idle_yields = 2000;  // ~1 ms of yields before an idle worker sleeps

  int n_;
  std::vector<std::thread> threads_;
  const std::function<void(int)>* work_ = nullptr;
  alignas(64) std::atomic<std::uint64_t> generation_{0};  // bumped to start a run
  std::atomic<int> sleepers_{0};                          // workers asleep on generation_ (to be notified)
  alignas(64) std::atomic<int> finished_{0};              // threads done with the current run
  alignas(64) std::atomic<int> arrived_{0};               // barrier: arrivals in this phase
  alignas(64) std::atomic<std::uint64_t> phase_{0};       // barrier: completed phases
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
};

}  // namespace vibrheo::dem

#pragma once
// ParallelFor: a small fixed pool that runs task(0) … task(n − 1) on the
// calling thread and `threads − 1` helper threads, and returns when all are
// done (the simulator agent renders its robots' frames with it). Which thread runs which index is not fixed, so a task must
// depend only on its index for the result to be deterministic.
//
// Run is not reentrant and must be called from one thread at a time (the
// owner's). An exception thrown by a task is rethrown by Run on the calling
// thread once every task has finished (the first one, if several throw).

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace omniform::sim {

class ParallelFor {
 public:
  /// threads ≥ 1 (1: every task on the calling thread, no helper).
  explicit ParallelFor(int threads);
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  void Run(int n, const std::function<void(int)>& task);

 private:
  void Helper();
  // Takes the next index of the current batch and runs it; false when none is left.
  bool RunOne(std::unique_lock<std::mutex>& lock);

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable work_;  // a batch started, or stopping
  std::condition_variable done_;  // the batch's last task finished
  const std::function<void(int)>* task_ = nullptr;
  int count_ = 0;
  int next_ = 0;
  int finished_ = 0;
  uint64_t batch_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace omniform::sim

#include "omniform/sim/parallel_for.h"

#include <stdexcept>
#include <string>

namespace omniform::sim {

ParallelFor::ParallelFor(int threads) {
  if (threads < 1) throw std::invalid_argument("ParallelFor: threads must be >= 1, got " + std::to_string(threads));
  for (int i = 1; i < threads; ++i) helpers_.emplace_back([this] { Helper(); });
}

ParallelFor::~ParallelFor() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  for (std::thread& helper : helpers_) helper.join();
}

bool ParallelFor::RunOne(std::unique_lock<std::mutex>& lock) {
  if (task_ == nullptr || next_ >= count_) return false;
  const int index = next_++;
  const std::function<void(int)>& task = *task_;
  lock.unlock();
  std::exception_ptr error;
  try {
    task(index);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  if (error && !error_) error_ = error;
  if (++finished_ == count_) done_.notify_all();
  return true;
}

void ParallelFor::Helper() {
  std::unique_lock lock(mutex_);
  uint64_t seen = batch_;
  for (;;) {
    work_.wait(lock, [&] { return stopping_ || batch_ != seen; });
    if (stopping_) return;
    seen = batch_;
    while (RunOne(lock)) {
    }
  }
}

void ParallelFor::Run(int n, const std::function<void(int)>& task) {
  if (n <= 0) return;
  if (helpers_.empty() || n == 1) {
    for (int i = 0; i < n; ++i) task(i);
    return;
  }
  std::unique_lock lock(mutex_);
  task_ = &task;
  count_ = n;
  next_ = 0;
  finished_ = 0;
  error_ = nullptr;
  ++batch_;
  work_.notify_all();
  while (RunOne(lock)) {
  }
  done_.wait(lock, [&] { return finished_ == count_; });
  task_ = nullptr;
  const std::exception_ptr error = error_;
  error_ = nullptr;
  lock.unlock();
  if (error) std::rethrow_exception(error);
}

}  // namespace omniform::sim

// The simulator's render pool: every index once, on more than one thread,
// errors back to the caller.
#include "omniform/sim/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace omniform::sim {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceBatchAfterBatch) {
  ParallelFor pool(2);
  EXPECT_EQ(2, pool.threads());
  for (int batch = 0; batch < 200; ++batch) {
    const int n = 1 + batch % 7;
    std::vector<std::atomic<int>> runs(static_cast<size_t>(n));
    pool.Run(n, [&](int i) { runs[static_cast<size_t>(i)].fetch_add(1); });
    for (int i = 0; i < n; ++i) ASSERT_EQ(1, runs[static_cast<size_t>(i)].load()) << batch << " " << i;
  }
  pool.Run(0, [](int) { FAIL() << "no index in an empty batch"; });
}

TEST(ParallelFor, TwoThreadsShareTheWork) {
  ParallelFor pool(2);
  std::mutex mutex;
  std::set<std::thread::id> threads;
  // Each task waits until both have started: only two threads finish it.
  for (int attempt = 0; attempt < 5 && threads.size() < 2; ++attempt) {
    std::atomic<int> started{0};
    pool.Run(2, [&](int) {
      started.fetch_add(1);
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(2);
      while (started.load() < 2 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
      std::lock_guard lock(mutex);
      threads.insert(std::this_thread::get_id());
    });
  }
  EXPECT_EQ(2u, threads.size());
}

TEST(ParallelFor, AnErrorReachesTheCallerAfterEveryTask) {
  ParallelFor pool(2);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.Run(6,
                        [&](int i) {
                          finished.fetch_add(1);
                          if (i == 3) throw std::runtime_error("task 3");
                        }),
               std::runtime_error);
  EXPECT_EQ(6, finished.load());
  pool.Run(3, [&](int) { finished.fetch_add(1); });  // still usable
  EXPECT_EQ(9, finished.load());
  EXPECT_THROW(ParallelFor(0), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::sim

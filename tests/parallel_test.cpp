// The process's one pool: every index once, nesting without deadlock or
// extra threads, the first exception rethrown after all indices ran.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "nomoto/core/parallel.hpp"

TEST(Parallel, EveryIndexRunsOnce) {
  std::vector<std::atomic<int>> hits(1000);
  nomoto::parallel_for(hits.size(), [&](size_t i) { ++hits[i]; });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(Parallel, NestedLoopsFinishOnNoMoreThreadsThanCores) {
  // three levels (the ladder's candidates, their held-out fits, a fit's files)
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> busy{0}, most{0}, leaves{0};
  nomoto::parallel_for(5, [&](size_t) {
    nomoto::parallel_for(4, [&](size_t) {
      nomoto::parallel_for(7, [&](size_t) {
        const int now = ++busy;
        for (int seen = most.load(); now > seen && !most.compare_exchange_weak(seen, now);) {
        }
        {
          std::lock_guard<std::mutex> lock(m);
          ids.insert(std::this_thread::get_id());
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
        --busy;
        ++leaves;
      });
    });
  });
  EXPECT_EQ(leaves.load(), 5 * 4 * 7);
  EXPECT_LE(static_cast<size_t>(most.load()), nomoto::parallel_width());
  EXPECT_LE(ids.size(), nomoto::parallel_width());
}

TEST(Parallel, ItUsesMoreThanOneCoreWhereThereAreSeveral) {
  if (nomoto::parallel_width() < 2) GTEST_SKIP() << "one core";
  // two indices that each wait until the other has started: only a pool
  // that runs them at once returns (the waits give up after 10 s)
  std::atomic<int> started{0};
  std::atomic<bool> both{true};
  nomoto::parallel_for(2, [&](size_t) {
    ++started;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2)
      if (std::chrono::steady_clock::now() > until) {
        both = false;
        return;
      }
  });
  EXPECT_TRUE(both.load());
}

TEST(Parallel, TheFirstExceptionIsRethrownAfterEveryIndexRan) {
  std::atomic<int> ran{0};
  EXPECT_THROW(nomoto::parallel_for(50,
                                    [&](size_t i) {
                                      ++ran;
                                      if (i % 10 == 3) throw std::runtime_error("index " + std::to_string(i));
                                    }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 50);
}

// core/parallel.h: every part runs exactly once, on more than one thread when asked, errors
// come back to the caller, nesting and concurrent callers do not deadlock.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "core/parallel.h"

namespace anisofit {
namespace {

TEST(ParallelFor, EveryPartRunsExactlyOnce) {
  for (int threads : {1, 2, 4}) {
    for (int parts : {0, 1, 3, 17, 1000}) {
      std::vector<std::atomic<int>> hits(parts);
      parallel_for(parts, threads, [&](int p) { ++hits[p]; });
      for (int p = 0; p < parts; ++p) EXPECT_EQ(hits[p].load(), 1) << threads << " " << parts;
    }
  }
}

// With two threads asked for, parts run on two distinct threads when a part waits for another.
TEST(ParallelFor, UsesMoreThanOneThread) {
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> arrived{0};
  parallel_for(2, 2, [&](int) {
    {
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    }
    ++arrived;
    // Each part waits (bounded) for the other: only possible if they run at the same time.
    for (int i = 0; i < 2000 && arrived.load() < 2; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  EXPECT_EQ(ids.size(), 2u);
}

TEST(ParallelFor, RethrowsTheErrorOfAPart) {
  EXPECT_THROW(parallel_for(50, 2,
                            [](int p) {
                              if (p == 7) throw std::runtime_error("part 7");
                            }),
               std::runtime_error);
  // The pool is still usable afterwards.
  std::atomic<int> sum{0};
  parallel_for(10, 2, [&](int p) { sum += p; });
  EXPECT_EQ(sum.load(), 45);
}

TEST(ParallelFor, NestedAndConcurrentCallsFinish) {
  std::atomic<int> count{0};
  parallel_for(4, 2, [&](int) { parallel_for(5, 2, [&](int) { ++count; }); });
  EXPECT_EQ(count.load(), 20);
  std::atomic<int> total{0};
  std::vector<std::thread> callers;
  for (int t = 0; t < 3; ++t) {
    callers.emplace_back([&] {
      for (int r = 0; r < 50; ++r) parallel_for(8, 2, [&](int) { ++total; });
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(total.load(), 3 * 50 * 8);
}

// Property: parallel_ranges covers [0, n) exactly once, in parts of kRangePart (the last one
// shorter, one empty part for n = 0), and the parts are the same whatever the thread count.
TEST(ParallelRanges, FixedPartsCoverEveryIndexOnce) {
  for (std::size_t n :
       {std::size_t{0}, std::size_t{1}, kRangePart, kRangePart + 1, 5 * kRangePart + 7}) {
    for (int threads : {1, 2, 4}) {
      std::vector<int> seen(n, 0);
      std::vector<std::pair<std::size_t, std::size_t>> parts(range_parts(n));
      parallel_ranges(n, threads, [&](int part, std::size_t begin, std::size_t end) {
        parts[part] = {begin, end};
        for (std::size_t i = begin; i < end; ++i) ++seen[i];
      });
      for (int v : seen) ASSERT_EQ(v, 1) << n << " samples, " << threads << " threads";
      for (std::size_t k = 0; k < parts.size(); ++k) {
        EXPECT_EQ(parts[k].first, k * kRangePart);
        EXPECT_EQ(parts[k].second, std::min(n, (k + 1) * kRangePart));
      }
      EXPECT_EQ(range_parts(n), n == 0 ? 1 : static_cast<int>((n + kRangePart - 1) / kRangePart));
    }
  }
}

}  // namespace
}  // namespace anisofit

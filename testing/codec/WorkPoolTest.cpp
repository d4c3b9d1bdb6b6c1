// WorkPool: every index runs exactly once on any thread count and split,
// under Split::ByThread each thread runs its own share first, exceptions
// reach the caller, a dropped speculation never runs, a caller may run a
// queued one itself, nested loops (on a worker: inline) finish at any
// depth instead of deadlocking, and two outside callers can share a pool.
// WorkShelf: loans held at once never share buffers, and a returned one
// (its buffers grown) serves the next entry.
#include "parallel/WorkPool.h"
#include "parallel/WorkShelf.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

namespace awc {
namespace {

TEST(WorkPool, EveryIndexRunsOnceForAnyGrainAndThreadCount) {
  for (int threads : {1, 2, 4}) {
    WorkPool pool(threads);
    for (WorkPool::Split split : {WorkPool::Split::FirstCome, WorkPool::Split::ByThread})
      for (int64_t n : {0, 1, 7, 1000, 4097})
        for (int64_t grain : {1, 3, 64, 5000}) {
          std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
          for (auto& h : hits) h = 0;
          pool.parallelFor(
              n, grain,
              [&](int64_t b, int64_t e) {
                ASSERT_LE(e - b, grain);
                for (int64_t i = b; i < e; ++i) hits[size_t(i)]++;
              },
              split);
          for (int64_t i = 0; i < n; ++i) ASSERT_EQ(hits[size_t(i)], 1) << threads << " " << n << " " << grain;
        }
  }
}

TEST(WorkPool, ManyShortLoopsInARowFinish) {
  // What the synthesis does: one loop per level, thousands of times.
  WorkPool pool(3);
  int64_t total = 0;
  for (int round = 0; round < 3000; ++round) {
    std::atomic<int64_t> sum{0};
    pool.parallelFor(64, 8, [&](int64_t b, int64_t e) { sum += e - b; });
    total += sum;
  }
  EXPECT_EQ(total, 3000 * 64);
}

// Two outside threads on one pool at once (the writer codes a frame on its
// own thread while the pipeline's thread reads the next step, which may be
// an AWC reader decoding): each caller's loops, nested ones too, run every
// index once and return.
TEST(WorkPool, TwoCallersShareThePool) {
  for (int threads : {2, 3}) {
    WorkPool pool(threads);
    auto caller = [&pool](int64_t n, int rounds, int64_t* bad) {
      for (int r = 0; r < rounds; ++r) {
        std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
        for (auto& h : hits) h = 0;
        pool.parallelFor(
            4, 1,
            [&](int64_t b, int64_t e) {
              for (int64_t t = b; t < e; ++t)
                pool.parallelFor(n / 4, 16, [&](int64_t i0, int64_t i1) {
                  for (int64_t i = i0; i < i1; ++i) hits[size_t(t * (n / 4) + i)]++;
                });
            });
        pool.parallelFor(
            n, 64, [&](int64_t b, int64_t e) {
              for (int64_t i = b; i < e; ++i) hits[size_t(i)]++;
            },
            WorkPool::Split::ByThread);
        for (int64_t i = 0; i < n; ++i) *bad += hits[size_t(i)] != 2;
      }
    };
    int64_t bad1 = 0, bad2 = 0;
    std::thread a(caller, int64_t(4096), 300, &bad1), b(caller, int64_t(2048), 500, &bad2);
    a.join();
    b.join();
    EXPECT_EQ(bad1, 0) << threads << " threads";
    EXPECT_EQ(bad2, 0) << threads << " threads";
  }
}

TEST(WorkPool, AnExceptionReachesTheCallerAfterEveryChunkRan) {
  WorkPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.parallelFor(100, 1,
                                [&](int64_t b, int64_t) {
                                  ++ran;
                                  if (b == 37) throw std::runtime_error("chunk 37");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran, 100);
}

TEST(WorkPool, NestedLoopsFinishOnAnyThreadCount) {
  for (int threads : {2, 3, 4}) {
    WorkPool pool(threads);
    for (WorkPool::Split split : {WorkPool::Split::FirstCome, WorkPool::Split::ByThread}) {
      std::atomic<int64_t> inner{0};
      pool.parallelFor(8, 1, [&](int64_t, int64_t) {
        pool.parallelFor(
            100, 10,
            [&](int64_t b, int64_t e) {
              pool.parallelFor(e - b, 2, [&](int64_t c, int64_t d) { inner += d - c; });
            },
            split);
      });
      EXPECT_EQ(inner, 800) << threads;
    }
  }
}

TEST(WorkPool, ASpeculationEitherRanOrNeverWill) {
  WorkPool pool(2);
  int ran = 0, dropped = 0;
  for (int k = 0; k < 500; ++k) {
    std::atomic<int> count{0};
    WorkPool::Speculation s;
    pool.speculate([&] { ++count; }, s);
    if (k % 2) std::this_thread::sleep_for(std::chrono::microseconds(200));
    const bool didRun = s.finish();
    // After finish() the task has run to completion or will never run.
    std::this_thread::sleep_for(std::chrono::microseconds(k % 5 == 0 ? 100 : 0));
    ASSERT_EQ(count, didRun ? 1 : 0);
    (didRun ? ran : dropped)++;
  }
  EXPECT_GT(ran, 0);  // a free worker picks it up while the caller sleeps
  // On one thread there is nobody to run it.
  WorkPool single(1);
  WorkPool::Speculation s;
  bool touched = false;
  single.speculate([&] { touched = true; }, s);
  EXPECT_FALSE(s.finish());
  EXPECT_FALSE(touched);
}

TEST(WorkPool, ByThreadEachThreadRunsItsOwnShareFirstAndInOrder) {
  // The synthesis relies on it: a thread keeps about the same part of a
  // level from one level to the next (its writes stay in its own cache).
  // Share 0 (chunks 0..31) is the caller's, share 1 the worker's; a thread
  // runs chunks of its own share, ascending, before any of the other's.
  WorkPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  int workerRounds = 0;
  for (int round = 0; round < 100; ++round) {
    constexpr int64_t kChunks = 64;
    std::vector<std::thread::id> who(kChunks);
    std::vector<int64_t> when(kChunks);
    std::atomic<int64_t> clock{0};
    pool.parallelFor(
        kChunks, 1,
        [&](int64_t b, int64_t) {
          who[size_t(b)] = std::this_thread::get_id();
          when[size_t(b)] = clock++;
          // Long enough (10 us a chunk) for the worker to wake and take part.
          const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(10);
          while (std::chrono::steady_clock::now() < until) {
          }
        },
        WorkPool::Split::ByThread);
    for (int own = 0; own < 2; ++own) {
      // Thread `own`'s chunks in the order it ran them.
      std::vector<std::pair<int64_t, int64_t>> ran;  // (when, chunk)
      for (int64_t c = 0; c < kChunks; ++c)
        if ((who[size_t(c)] == caller) == (own == 0)) ran.push_back({when[size_t(c)], c});
      std::sort(ran.begin(), ran.end());
      bool left = false;  // took a chunk of the other share
      int64_t previous = -1;
      for (const auto& r : ran) {
        const bool ownShare = (r.second < kChunks / 2) == (own == 0);
        if (!ownShare) left = true;
        ASSERT_FALSE(ownShare && left) << "round " << round << ": thread " << own << " went back to its share";
        if (ownShare) ASSERT_GT(r.second, previous) << "round " << round << ": thread " << own << " out of order";
        if (ownShare) previous = r.second;
      }
      if (own == 1 && !ran.empty()) ++workerRounds;
    }
  }
  // (Not asserted: a loaded machine may never wake the worker in time.)
  std::printf("the worker took part in %d of 100 loops\n", workerRounds);
}

TEST(WorkPool, ACallerFinishesAloneWhenTheWorkerIsBusy) {
  // The worker is held by a speculation; the loop must not wait for it.
  WorkPool pool(2);
  std::atomic<bool> release{false}, started{false};
  WorkPool::Speculation s;
  pool.speculate(
      [&] {
        started = true;
        while (!release) std::this_thread::yield();
      },
      s);
  while (!started) std::this_thread::yield();
  std::atomic<int64_t> sum{0};
  pool.parallelFor(1000, 10, [&](int64_t b, int64_t e) { sum += e - b; });
  EXPECT_EQ(sum, 1000);
  release = true;
  EXPECT_TRUE(s.finish());
}

TEST(WorkPool, ACallerRunsAQueuedSpeculationNoWorkerStarted) {
  // The worker is held by one speculation; a second one queued behind it is
  // run by the caller (runHere), exactly once, and the worker never runs it.
  WorkPool pool(2);
  std::atomic<bool> release{false}, started{false};
  std::atomic<int> second{0};
  WorkPool::Speculation held, queued;
  pool.speculate(
      [&] {
        started = true;
        while (!release) std::this_thread::yield();
      },
      held);
  while (!started) std::this_thread::yield();
  pool.speculate([&] { ++second; }, queued);
  EXPECT_FALSE(held.done());
  EXPECT_FALSE(held.runHere());  // a worker has it
  EXPECT_FALSE(queued.done());
  EXPECT_TRUE(queued.runHere());
  EXPECT_EQ(second, 1);
  EXPECT_TRUE(queued.done());
  EXPECT_FALSE(queued.runHere());  // once only
  release = true;
  EXPECT_TRUE(held.finish());
  EXPECT_TRUE(queued.finish());  // it ran (on the caller)
  // The worker, free again, finds nothing left of it.
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(second, 1);
  // A finished or empty handle has nothing to run.
  WorkPool::Speculation none;
  EXPECT_TRUE(none.done());
  EXPECT_FALSE(none.runHere());
}

} // namespace
// The arrays of a frame decode side by side, each borrowing one entry's
// buffers: two threads must never get the same ones, and what an entry grew
// must serve the next (faulted in already) instead of a fresh allocation.
TEST(WorkShelf, LoansHeldAtOnceAreDistinctAndReturnedOnesServeAgain) {
  struct Work {
    std::vector<double> values;
  };
  WorkShelf<Work> shelf;
  const double* grown = nullptr;
  {
    WorkShelf<Work>::Loan a(&shelf), b(&shelf);
    EXPECT_NE(&*a, &*b);
    a->values.assign(1000, 1.0);
    grown = a->values.data();
  }
  // Both are back: a loan now gets one of them, never a third.
  WorkShelf<Work>::Loan c(&shelf), d(&shelf);
  EXPECT_TRUE(c->values.data() == grown || d->values.data() == grown);
  // Threads borrowing at once: each holds its own while it writes it.
  WorkPool pool(4);
  std::atomic<int> clashes{0};
  pool.parallelFor(64, 1, [&](int64_t s, int64_t) {
    WorkShelf<Work>::Loan w(&shelf);
    w->values.assign(256, double(s));
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    for (double v : w->values)
      if (v != double(s)) ++clashes;
  });
  EXPECT_EQ(clashes.load(), 0);
  // Without a shelf, a loan has buffers of its own.
  WorkShelf<Work>::Loan alone(nullptr);
  EXPECT_TRUE(alone->values.empty());
}

} // namespace awc

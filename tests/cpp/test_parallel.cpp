// The library's private parallel loop (native/src/parallel.h): every index once, and an
// exception in any chunk reaches the caller after all threads joined, instead of aborting the
// process (the Python binding and the Blender add-on turn it into an error message); and the
// threads a parallel section takes beside the library's background work.
#include "parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

using hqd::detail::parallel_for;

TEST(Parallel, EveryIndexOnce) {
  for (int n : {0, 1, 7, 1000}) {
    std::vector<int> hits(n, 0);
    parallel_for(n, 1, [&](int b, int e) {
      for (int i = b; i < e; ++i) ++hits[i];
    });
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "n " << n << " index " << i;
  }
}

TEST(Parallel, ExceptionsReachTheCaller) {
  for (int bad : {0, 999}) {  // in the calling thread's chunk, and in the last chunk
    std::atomic<int> done{0};
    auto run = [&] {
      parallel_for(1000, 1, [&](int b, int e) {
        for (int i = b; i < e; ++i) {
          if (i == bad) throw std::runtime_error("index " + std::to_string(i));
          ++done;
        }
      });
    };
    EXPECT_THROW(run(), std::runtime_error) << "bad index " << bad;
    EXPECT_GE(done.load(), 1);
  }
}

// Background work (the pipeline's speculative coarse start) keeps its cores: a parallel section
// beside it gets the rest, one on the background thread itself; marks nest without counting twice.
TEST(Parallel, ForegroundThreadsLeaveTheBackgroundItsCores) {
  using hqd::detail::BackgroundThread;
  using hqd::detail::foreground_threads;
  ASSERT_EQ(setenv("HQD_THREADS", "4", 1), 0);
  EXPECT_EQ(foreground_threads(), 4);
  std::mutex m;
  std::condition_variable cv;
  int stage = 0;  // 1: the background thread is marked; 2: it may end
  int inside = 0, nested = 0;
  std::thread bg([&] {
    BackgroundThread mark;
    inside = foreground_threads();
    {
      BackgroundThread again;
      nested = hqd::detail::background_threads().load();
    }
    std::unique_lock<std::mutex> lock(m);
    stage = 1;
    cv.notify_all();
    cv.wait(lock, [&] { return stage == 2; });
  });
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return stage == 1; });
  }
  EXPECT_EQ(inside, 1);
  EXPECT_EQ(nested, 1);
  EXPECT_EQ(foreground_threads(), 3);
  {
    std::lock_guard<std::mutex> lock(m);
    stage = 2;
  }
  cv.notify_all();
  bg.join();
  EXPECT_EQ(foreground_threads(), 4);
  ASSERT_EQ(setenv("HQD_THREADS", "1", 1), 0);
  EXPECT_EQ(foreground_threads(), 1);
  ASSERT_EQ(unsetenv("HQD_THREADS"), 0);
}

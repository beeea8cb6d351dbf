// The library's private parallel loop (native/src/parallel.h): every index once, and an
// exception in any chunk reaches the caller after all threads joined, instead of aborting the
// process (the Python binding and the Blender add-on turn it into an error message).
#include "parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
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

// Private to the library: a deterministic parallel loop.
#pragma once

#include <algorithm>
#include <system_error>
#include <thread>
#include <vector>

namespace hqd::detail {

/// Threads parallel_for uses: the hardware's, at most 8.
inline int worker_threads() {
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::min(8u, std::max(1u, hw)));
}

// Deterministic parallel loop over [0, n) in contiguous chunks (results never depend on the
// number of threads: every index writes only its own output).
template <class F>
void parallel_for(int n, int min_chunk, const F& f) {
  int nt = worker_threads();
  nt = std::min(nt, std::max(1, n / std::max(1, min_chunk)));
  if (nt <= 1) {
    f(0, n);
    return;
  }
  const int chunk = (n + nt - 1) / nt;
  std::vector<std::thread> threads;
  int started_until = chunk;  // [0, chunk) is done by this thread
  for (int t = 1; t < nt; ++t) {
    const int b = t * chunk, e = std::min(n, b + chunk);
    if (b >= e) break;
    try {
      threads.emplace_back([&f, b, e] { f(b, e); });
      started_until = e;
    } catch (const std::system_error&) {
      break;  // no more threads: the rest runs here
    }
  }
  f(0, std::min(n, chunk));
  if (started_until < n) f(started_until, n);
  for (auto& th : threads) th.join();
}

}  // namespace hqd::detail

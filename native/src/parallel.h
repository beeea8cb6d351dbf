// Private to the library: a deterministic parallel loop, and the threads the library runs in
// the background.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace hqd::detail {

/// Threads parallel_for uses: the hardware's, at most 8, or HQD_THREADS if set (>= 1; e.g. to
/// leave cores to a host application such as Blender).
inline int worker_threads() {
  if (const char* env = std::getenv("HQD_THREADS")) {
    const int n = std::atoi(env);
    if (n >= 1) return std::min(n, 64);
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::min(8u, std::max(1u, hw)));
}

/// Library threads now running work in the background (the pipeline's speculative coarse start,
/// the elimination order computed beside the diffusion).  A BackgroundThread marks the thread it
/// lives on as one of them while it exists.
inline std::atomic<int>& background_threads() {
  static std::atomic<int> n{0};
  return n;
}
inline bool& on_background_thread() {
  thread_local bool flag = false;
  return flag;
}
struct BackgroundThread {
  BackgroundThread() : was_(on_background_thread()) {
    if (!was_) ++background_threads(), on_background_thread() = true;
  }
  ~BackgroundThread() {
    if (!was_) --background_threads(), on_background_thread() = false;
  }
  BackgroundThread(const BackgroundThread&) = delete;
  BackgroundThread& operator=(const BackgroundThread&) = delete;

 private:
  bool was_;
};

/// Threads for a parallel section that would compete with the background work: one on a
/// background thread, else worker_threads() less the background threads (at least one).  So on
/// two cores a factorization beside the speculative coarse start stays on one thread: on two
/// threads there, gen:2:224's fine factorization took 1.47-1.71 s against 1.47-1.87 s on one,
/// for twice the processor time.
inline int foreground_threads() {
  if (on_background_thread()) return 1;
  return std::max(1, worker_threads() - background_threads().load());
}

/// Runs f(begin, end) over [0, n) in contiguous chunks of at least `min_chunk` indices, on up to
/// worker_threads() threads (the calling thread takes the first chunk).  Results are the same
/// for any number of threads when every index writes only its own output.  An exception thrown
/// by a chunk is rethrown here after every thread has joined (the first chunk's, by position).
template <class F>
void parallel_for(int n, int min_chunk, const F& f) {
  int nt = worker_threads();
  nt = std::min(nt, std::max(1, n / std::max(1, min_chunk)));
  if (nt <= 1) {
    f(0, n);
    return;
  }
  const int chunk = (n + nt - 1) / nt;
  std::vector<std::exception_ptr> errors(nt + 1);  // by chunk position; the last for a rest
  auto run = [&f, &errors](int slot, int b, int e) {
    try {
      f(b, e);
    } catch (...) {
      errors[slot] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  struct Joiner {
    std::vector<std::thread>& ts;
    ~Joiner() {
      for (auto& th : ts)
        if (th.joinable()) th.join();
    }
  } joiner{threads};
  int started_until = chunk;  // [0, chunk) is done by this thread
  for (int t = 1; t < nt; ++t) {
    const int b = t * chunk, e = std::min(n, b + chunk);
    if (b >= e) break;
    try {
      threads.emplace_back(run, t, b, e);
      started_until = e;
    } catch (const std::system_error&) {
      break;  // no more threads: the rest runs here
    }
  }
  run(0, 0, std::min(n, chunk));
  if (started_until < n) run(nt, started_until, n);
  for (auto& th : threads) th.join();
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
}

}  // namespace hqd::detail

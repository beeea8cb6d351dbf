// Private to the library: Eigen's SimplicialLDLT with its numeric factorization spread over
// threads, giving the same factor bit for bit.
//
// Eigen's factorization (Davis' LDL: T. A. Davis, "Algorithm 849: A concise sparse Cholesky
// factorization package", ACM TOMS 31(4), 2005) is up-looking: row k of L is a sparse
// triangular solve that reads, and appends to, only the columns of k's descendants in the
// elimination tree.  Rows in disjoint subtrees therefore touch disjoint columns and can be
// computed at once; a row waits only for its children's subtrees.  With a nested-dissection
// order (METIS) the tree splits at every separator, so the rows below the top separators run in
// parallel, then the separators' rows as their subtrees finish.  (This is the subtree
// parallelism of multifrontal solvers, e.g. Geist & Ng, "Task scheduling for parallel sparse
// Cholesky factorization", 1989, applied to the simplicial factorization as it is.)
//
// Every row runs exactly Eigen's loop, with its pattern in the same order, on a thread's own
// workspace (the dense accumulator, the pattern stack, the visit tags), so L and D are the
// same for any number of threads, and the same as Eigen's.  analyzePattern, solve and the
// ordering are Eigen's.
//
// In:  as Eigen::SimplicialLDLT<SparseMatrix<double>, Lower, Ordering>.
// Out: the same factorization; factorize() and compute() use up to set_threads(n) threads
//      (default foreground_threads(), parallel.h: the cores no background work of the library
//      holds), and one where the factor is small.
#pragma once

#include "parallel.h"

#include <Eigen/SparseCholesky>

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <mutex>
#include <queue>
#include <thread>
#include <utility>
#include <vector>

namespace hqd::detail {

template <typename Ordering>
class ParallelLdlt : public Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Ordering> {
  using Base = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Ordering>;

 public:
  using MatrixType = Eigen::SparseMatrix<double>;
  using CholMatrixType = typename Base::CholMatrixType;

  ParallelLdlt() = default;
  explicit ParallelLdlt(const MatrixType& a) { compute(a); }

  /// Threads for the numeric factorization; 0 (the default): foreground_threads().
  void set_threads(int n) { threads_ = n; }
  /// Threads the last factorization started (1: Eigen's own loop; on an elimination tree that is
  /// a chain, all but one wait).
  int threads_used() const { return threads_used_; }

  /// As Eigen's: order, analyze, factorize.
  ParallelLdlt& compute(const MatrixType& a) {
    CholMatrixType tmp(a.rows(), a.cols());
    typename Base::ConstCholMatrixPtr pmat;
    this->ordering(a, pmat, tmp);
    this->analyzePattern_preordered(*pmat, true);
    factorize_preordered_parallel(*pmat);
    return *this;
  }

  /// As Eigen's: the numeric factorization of a matrix with the analyzed pattern.
  void factorize(const MatrixType& a) {
    CholMatrixType tmp(a.rows(), a.cols());
    tmp.template selfadjointView<Eigen::Upper>() = a.template selfadjointView<Eigen::Lower>().twistedBy(this->m_P);
    factorize_preordered_parallel(tmp);
  }

 private:
  using Index = Eigen::Index;
  using StorageIndex = typename Base::StorageIndex;

  // Below this much work (sum of squared column counts, about the factorization's flops) one
  // thread does it: a thread costs tens of microseconds to start.
  static constexpr double kMinParallelWork = 2e6;

  // A thread's workspace.  y and tags come zeroed from calloc, so a thread touches the pages of
  // the nodes it visits only (fresh pages cost a fault each, and a factorization makes three
  // arrays of #rows per thread).
  struct Workspace {
    struct Free {
      void operator()(void* p) const { std::free(p); }
    };
    std::unique_ptr<double[], Free> y;             // zero between rows
    std::unique_ptr<StorageIndex[], Free> pattern;  // the row's pattern, a stack
    std::unique_ptr<StorageIndex[], Free> tags;     // 1 + the last row that visited each node, 0: none
    explicit Workspace(Index n)
        : y(static_cast<double*>(std::calloc(n, sizeof(double)))),
          pattern(static_cast<StorageIndex*>(std::malloc(n * sizeof(StorageIndex)))),
          tags(static_cast<StorageIndex*>(std::calloc(n, sizeof(StorageIndex)))) {
      if (!y || !pattern || !tags) throw std::bad_alloc();
    }
  };

  // Row k of L and D(k), exactly as Eigen's factorize_preordered<true>.  False if D(k) is 0.
  bool row(const CholMatrixType& ap, StorageIndex k, Workspace& w) {
    const StorageIndex size = static_cast<StorageIndex>(ap.rows());
    const StorageIndex* Lp = this->m_matrix.outerIndexPtr();
    StorageIndex* Li = this->m_matrix.innerIndexPtr();
    double* Lx = this->m_matrix.valuePtr();
    StorageIndex* nz = this->m_nonZerosPerCol.data();
    double* y = w.y.get();
    StorageIndex* pattern = w.pattern.get();
    StorageIndex* tags = w.tags.get();
    const StorageIndex* parent = this->m_parent.data();

    y[k] = 0.0;
    StorageIndex top = size;
    const StorageIndex mark = k + 1;
    tags[k] = mark;
    nz[k] = 0;
    for (typename CholMatrixType::InnerIterator it(ap, k); it; ++it) {
      StorageIndex i = static_cast<StorageIndex>(it.index());
      if (i <= k) {
        y[i] += it.value();
        Index len;
        for (len = 0; tags[i] != mark; i = parent[i]) {
          pattern[len++] = i;
          tags[i] = mark;
        }
        while (len > 0) pattern[--top] = pattern[--len];
      }
    }
    double d = y[k] * this->m_shiftScale + this->m_shiftOffset;
    y[k] = 0.0;
    for (; top < size; ++top) {
      const Index i = pattern[top];
      const double yi = y[i];
      y[i] = 0.0;
      const double l_ki = yi / this->m_diag[i];
      const Index p2 = Lp[i] + nz[i];
      Index p;
      for (p = Lp[i]; p < p2; ++p) y[Li[p]] -= Lx[p] * yi;
      d -= l_ki * yi;
      Li[p] = k;
      Lx[p] = l_ki;
      ++nz[i];
    }
    this->m_diag[k] = d;
    return d != 0.0;
  }

  void factorize_preordered_parallel(const CholMatrixType& ap) {
    eigen_assert(this->m_analysisIsOk && "You must first call analyzePattern()");
    eigen_assert(ap.rows() == ap.cols());
    eigen_assert(this->m_parent.size() == ap.rows());
    eigen_assert(this->m_nonZerosPerCol.size() == ap.rows());
    const Index n = ap.rows();
    const StorageIndex* Lp = this->m_matrix.outerIndexPtr();
    const StorageIndex* parent = this->m_parent.data();

    // Work per node and per subtree (a parent's index is above its children's).
    std::vector<double> sub(n, 0.0);
    double total = 0.0;
    for (Index j = 0; j < n; ++j) {
      const double c = static_cast<double>(Lp[j + 1] - Lp[j]);
      sub[j] += c * c + 1.0;
      total += c * c + 1.0;
      if (parent[j] >= 0) sub[parent[j]] += sub[j];
    }
    const int threads = threads_ > 0 ? threads_ : foreground_threads();
    threads_used_ = 1;
    if (threads <= 1 || n < 2 || total < kMinParallelWork) {
      this->template factorize_preordered<true>(ap);
      return;
    }

    // Domains: subtrees done by one task each.  The heaviest is split (its root becomes a task
    // of its own, its children domains) until none holds more than 1 / (4 threads) of the work.
    std::vector<StorageIndex> child_begin(n + 2, 0), child;  // children of j: child[child_begin[j]..[j+1])
    for (Index j = 0; j < n; ++j) ++child_begin[(parent[j] >= 0 ? parent[j] : n) + 1];
    for (Index j = 0; j <= n; ++j) child_begin[j + 1] += child_begin[j];
    child.resize(n);
    {
      std::vector<StorageIndex> fill(child_begin.begin(), child_begin.end() - 1);
      for (Index j = 0; j < n; ++j) child[fill[parent[j] >= 0 ? parent[j] : n]++] = static_cast<StorageIndex>(j);
    }
    std::vector<char> is_top(n, 0), is_root(n, 0);
    std::priority_queue<std::pair<double, StorageIndex>> heavy;
    for (StorageIndex q = child_begin[n]; q < child_begin[n + 1]; ++q) heavy.push({sub[child[q]], child[q]});  // the roots
    const double cap = total / (4.0 * threads);
    Index n_top = 0;
    while (!heavy.empty() && heavy.top().first > cap && n_top < n / 4) {
      const StorageIndex r = heavy.top().second;
      if (child_begin[r] == child_begin[r + 1]) break;
      heavy.pop();
      is_top[r] = 1;
      ++n_top;
      for (StorageIndex q = child_begin[r]; q < child_begin[r + 1]; ++q) heavy.push({sub[child[q]], child[q]});
    }
    // Tasks: one per domain (its nodes in increasing order), one per top node.
    std::vector<StorageIndex> task_of(n, -1);  // a domain root's or a top node's task
    std::vector<StorageIndex> task_node;       // its root / node
    std::vector<char> task_is_top;
    while (!heavy.empty()) {
      const StorageIndex r = heavy.top().second;
      heavy.pop();
      is_root[r] = 1;
      task_of[r] = static_cast<StorageIndex>(task_node.size());
      task_node.push_back(r);
      task_is_top.push_back(0);
    }
    const StorageIndex n_domains = static_cast<StorageIndex>(task_node.size());  // heaviest first
    for (Index j = 0; j < n; ++j)
      if (is_top[j]) {
        task_of[j] = static_cast<StorageIndex>(task_node.size());
        task_node.push_back(static_cast<StorageIndex>(j));
        task_is_top.push_back(1);
      }
    const StorageIndex n_tasks = static_cast<StorageIndex>(task_node.size());
    // Each domain's nodes, in increasing order.
    std::vector<StorageIndex> domain_of(n, -1), begin(n_domains + 1, 0), nodes;
    for (Index j = n - 1; j >= 0; --j) {
      if (is_top[j]) continue;
      domain_of[j] = is_root[j] ? task_of[j] : domain_of[parent[j]];
      ++begin[domain_of[j] + 1];
    }
    for (StorageIndex d = 0; d < n_domains; ++d) begin[d + 1] += begin[d];
    nodes.resize(begin[n_domains]);
    {
      std::vector<StorageIndex> fill(begin.begin(), begin.end() - 1);
      for (Index j = 0; j < n; ++j)
        if (domain_of[j] >= 0) nodes[fill[domain_of[j]]++] = static_cast<StorageIndex>(j);
    }
    // A task is ready when the tasks below it are done.
    std::vector<StorageIndex> waiting(n_tasks, 0), up(n_tasks, -1);
    for (StorageIndex t = 0; t < n_tasks; ++t) {
      const StorageIndex p = parent[task_node[t]];
      if (p >= 0) up[t] = task_of[p], ++waiting[task_of[p]];
    }

    this->m_diag.resize(n);
    std::mutex m;
    std::condition_variable cv;
    std::vector<StorageIndex> ready;  // the domains, a stack: the heaviest on top
    for (StorageIndex t = n_domains; t-- > 0;) ready.push_back(t);
    StorageIndex done = 0;
    std::atomic<bool> failed{false};
    std::vector<Workspace> spaces;  // made here, so that running out of memory throws here
    spaces.reserve(threads);
    for (int t = 0; t < threads; ++t) spaces.emplace_back(n);
    // A thread whose task completes its parent's children goes on with the parent itself (a
    // chain of separator rows stays on one thread, with no hand-over); the only tasks handed out
    // are the domains, so the threads wait on each other only at the end.
    auto work = [&](Workspace& w) {
      std::unique_lock<std::mutex> lock(m);
      for (;;) {
        cv.wait(lock, [&] { return !ready.empty() || done == n_tasks; });
        if (ready.empty()) return;
        StorageIndex t = ready.back();
        ready.pop_back();
        while (t >= 0) {
          lock.unlock();
          if (!failed.load(std::memory_order_relaxed)) {
            bool ok = true;
            if (task_is_top[t]) {
              ok = row(ap, task_node[t], w);
            } else {
              for (StorageIndex q = begin[t]; q < begin[t + 1] && ok; ++q) ok = row(ap, nodes[q], w);
            }
            if (!ok) failed = true;
          }
          lock.lock();
          ++done;
          const StorageIndex u = up[t];
          t = u >= 0 && --waiting[u] == 0 ? u : -1;
        }
        if (done == n_tasks) cv.notify_all();
      }
    };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (int t = 1; t < threads; ++t) {
      try {
        pool.emplace_back(work, std::ref(spaces[t]));
      } catch (...) {  // std::system_error, or std::bad_alloc for the thread's state
        break;         // no more threads: the rest runs here
      }
    }
    threads_used_ = 1 + static_cast<int>(pool.size());
    work(spaces[0]);
    for (auto& th : pool) th.join();
    this->m_info = failed ? Eigen::NumericalIssue : Eigen::Success;
    this->m_factorizationIsOk = true;
  }

  int threads_ = 0;
  int threads_used_ = 1;
};

}  // namespace hqd::detail

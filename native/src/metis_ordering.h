// Private to the library: Eigen's METIS ordering, one call at a time.
#pragma once

#ifdef HQD_HAVE_METIS
#include <Eigen/MetisSupport>

#include <mutex>

namespace hqd::detail {

/// METIS keeps its random generator in global state (GKlib's, seeded at the start of every
/// METIS_NodeND): two orderings on two threads at once can interleave their draws and give
/// orders that depend on the timing (seen: the pipeline's fine-mesh ordering beside a coarse
/// run's, test Coarsening.AStartThatEndsWithAPoleIsRedoneFromF0 no longer bit-identical).  One
/// call at a time, each reseeded, each order is a function of its graph alone.
inline std::mutex& metis_mutex() {
  static std::mutex m;
  return m;
}

/// Eigen::MetisOrdering<int> under metis_mutex(); an Eigen ordering functor.
struct SerialMetisOrdering {
  template <typename MatrixType>
  void operator()(const MatrixType& A, Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>& matperm) {
    std::lock_guard<std::mutex> lock(metis_mutex());
    Eigen::MetisOrdering<int>()(A, matperm);
  }
};

}  // namespace hqd::detail
#endif

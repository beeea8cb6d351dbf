// hqd/loop_search.h -- candidate loops found automatically, for tests, demos and benchmarks.
//
// Greedy homotopy generators (Erickson & Whittlesey, "Greedy optimal homotopy and homology
// generators", SODA 2005), which the paper cites for admissible curves (Sec. 5.7, [43]): from a
// root, a shortest-path tree T, a maximum spanning cotree of the remaining edges weighted by the
// length of the loop they close; the 2g edges in neither close 2g simple non-contractible loops.
// Several roots give several families; `greedy_admissible` picks disjoint, admissible subsets.
//
// This is the simple first step; handle/tunnel and pants systems are issue 5.
#pragma once

#include "hqd/loops.h"
#include "hqd/mesh.h"

#include <vector>

namespace hqd {

struct LoopSearchOptions {
  int roots = 6;  ///< number of roots, spread by farthest-point sampling from vertex 0
};

/// Simple, non-contractible edge loops (vertex cycles), shortest first within each root.
std::vector<std::vector<int>> candidate_loops(const TriMesh& mesh, const Connectivity& c,
                                              const LoopSearchOptions& opts = {});

/// Takes candidates in `order` and keeps each one that, added to those kept so far, still gives
/// a valid initial foliation (validate_loops and disjoint strips), until `count` are kept.
std::vector<Loop> greedy_admissible(const Connectivity& c, int genus, const std::vector<std::vector<int>>& candidates,
                                    const std::vector<int>& order, int count, double weight = 1.0);

}  // namespace hqd

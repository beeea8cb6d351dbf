// Private to the library: graph searches on the mesh's vertex-edge graph, shared by the loop
// search, the class test and the loop validation.
#pragma once

#include "hqd/mesh.h"

#include <limits>
#include <numeric>
#include <vector>

namespace hqd::detail {

/// Union-find with path halving.
struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  /// Returns false if a and b were already joined.
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent[a] = b;
    return true;
  }
};

/// Shortest closed walk, with edge costs `cost` (#E, >= 0), that starts and ends at one of
/// `roots`, uses the edges marked in `odd` (#E) an odd number of times and visits no vertex
/// marked in `blocked` (#V, may be empty).  Searched in the double cover (vertex, parity).
struct OddWalk {
  double length = 0.0;        ///< +inf if there is none
  std::vector<int> vertices;  ///< the walk without its repeated end (only if want_walk)
};
/// With `simple_only`, walks that repeat a vertex are skipped (the next root is tried).  Only
/// walks shorter than `bound` are looked for (none found: length +inf).
OddWalk shortest_odd_walk(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                          const std::vector<int>& roots, const std::vector<char>& blocked, bool want_walk,
                          bool simple_only, double bound = std::numeric_limits<double>::infinity());

/// The length alone of shortest_odd_walk(c, cost, odd, roots, {}, false, false, bound), up to
/// rounding (its sums run in another order: a few ulps), found with fewer visits: each search
/// stops at half the best length (a walk and its mirror image in the double cover meet halfway),
/// the search from roots[k] skips roots[0..k-1] (a walk through one of them was searched from
/// it), and the roots are searched in up to 8 groups in parallel (parallel.h), each with its
/// own bound; the groups do not depend on the machine, so neither does the result.
double shortest_odd_walk_length(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                                const std::vector<int>& roots, double bound = std::numeric_limits<double>::infinity());

/// A lower bound on shortest_odd_walk over the same roots, from one multi-source search in the
/// double cover: a closed odd walk through a root passes a vertex x with d0(x) + d1(x) <= its
/// length, d0 / d1 being the distance from the nearest root at even / odd parity.  `root0` and
/// `root1` (indices into roots) are the nearest roots at the minimizing x; the shortest walk
/// usually passes between them.  length +inf (roots -1) if no odd walk exists.
struct OddWalkBound {
  double length = 0.0;
  int root0 = -1, root1 = -1;
};
OddWalkBound odd_walk_bound(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                            const std::vector<int>& roots, const std::vector<char>& blocked);

/// Spokes of v strictly left of the path prev -> v -> next: counter-clockwise from the spoke to
/// `next` to the spoke to `prev`, both excluded (the "rungs" of a strip in loops.cpp).  Crossing
/// counts of a closed walk with the path, taken on these spokes (each used once = one crossing),
/// give its Z/2 intersection number with the path.  \pre prev and next are neighbours of v.
std::vector<int> left_spokes(const Connectivity& c, int prev, int v, int next);

/// Multi-source Dijkstra: the nearest group of sources of every vertex (a graph Voronoi
/// diagram).  Sources have distance 0 and the label of the first group holding them; the search
/// enters only vertices marked in `passable` (#V), but leaves every source.  Ties go to the
/// vertex popped first (smaller distance, then smaller index): deterministic.
struct NearestSources {
  std::vector<double> dist;  ///< #V, +inf where not reached
  std::vector<int> label;    ///< #V group index, -1 where not reached
  std::vector<int> parent;   ///< #V previous vertex on the path from the source, -1 at a source
};
NearestSources nearest_sources(const Connectivity& c, const std::vector<double>& cost,
                               const std::vector<std::vector<int>>& groups, const std::vector<char>& passable);

}  // namespace hqd::detail

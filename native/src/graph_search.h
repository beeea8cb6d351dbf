// Private to the library: graph searches on the mesh's vertex-edge graph, shared by the loop
// search, the class test and the loop validation.
#pragma once

#include "hqd/mesh.h"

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
/// With `simple_only`, walks that repeat a vertex are skipped (the next root is tried).
OddWalk shortest_odd_walk(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                          const std::vector<int>& roots, const std::vector<char>& blocked, bool want_walk,
                          bool simple_only);

}  // namespace hqd::detail

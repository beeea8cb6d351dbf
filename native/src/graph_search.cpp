#include "graph_search.h"

#include <algorithm>
#include <limits>
#include <queue>

namespace hqd::detail {

OddWalk shortest_odd_walk(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                          const std::vector<int>& roots, const std::vector<char>& blocked, bool want_walk,
                          bool simple_only) {
  const double inf = std::numeric_limits<double>::infinity();
  OddWalk best;
  best.length = inf;
  std::vector<double> dist(2 * c.n_vertices, inf);
  std::vector<int> parent(want_walk ? 2 * c.n_vertices : 0, -1), touched;
  auto is_blocked = [&](int v) { return !blocked.empty() && blocked[v]; };
  using Item = std::pair<double, int>;
  for (int r : roots) {
    if (is_blocked(r)) continue;
    for (int t : touched) {
      dist[t] = inf;
      if (want_walk) parent[t] = -1;
    }
    touched.clear();
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist[2 * r] = 0.0;
    touched.push_back(2 * r);
    pq.push({0.0, 2 * r});
    while (!pq.empty()) {
      auto [d, node] = pq.top();
      pq.pop();
      if (d > dist[node] || d >= best.length) continue;
      if (node == 2 * r + 1) {
        std::vector<int> walk;
        if (want_walk) {
          for (int x = node; x != 2 * r; x = parent[x]) walk.push_back(x / 2);
          std::reverse(walk.begin(), walk.end());  // ends at r
        }
        bool ok = true;
        if (simple_only) {
          std::vector<int> sorted = walk;
          std::sort(sorted.begin(), sorted.end());
          ok = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end() && walk.size() >= 3;
        }
        if (ok) {
          best.length = d;
          best.vertices = std::move(walk);
        }
        break;
      }
      const int v = node / 2, parity = node % 2;
      for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
        const int u = c.star_nbr[k], e = c.star_spoke[k];
        if (is_blocked(u)) continue;
        const int next = 2 * u + (parity ^ odd[e]);
        const double nd = d + cost[e];
        if (nd < dist[next]) {
          if (dist[next] == inf) touched.push_back(next);
          dist[next] = nd;
          if (want_walk) parent[next] = node;
          pq.push({nd, next});
        }
      }
    }
  }
  return best;
}

}  // namespace hqd::detail

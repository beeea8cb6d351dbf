#include "graph_search.h"

#include "parallel.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>

namespace hqd::detail {

OddWalk shortest_odd_walk(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                          const std::vector<int>& roots, const std::vector<char>& blocked, bool want_walk,
                          bool simple_only, double bound) {
  const double inf = std::numeric_limits<double>::infinity();
  OddWalk best;
  best.length = bound;
  bool found = false;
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
      if (d >= best.length) break;  // the queue holds nothing shorter
      if (d > dist[node]) continue;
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
          found = true;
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
  if (!found) best.length = inf;
  return best;
}

double shortest_odd_walk_length(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                                const std::vector<int>& roots, double bound) {
  const double inf = std::numeric_limits<double>::infinity();
  const int n_roots = static_cast<int>(roots.size());
  std::vector<int> rank(c.n_vertices, -1);  // a root's first position in `roots`
  for (int k = n_roots - 1; k >= 0; --k) rank[roots[k]] = k;
  // Group g searches from roots g, g + G, ... with its own bound, so the result does not depend
  // on timing; the groups (a fixed number, not the machine's threads) run in parallel.
  const int n_groups = std::max(1, std::min(8, n_roots / 8));
  std::vector<double> best(n_groups, bound);
  parallel_for(n_groups, 1, [&](int g0, int g1) {
    std::vector<double> dist(2 * c.n_vertices, inf);
    std::vector<char> settled(2 * c.n_vertices, 0);
    std::vector<int> touched;
    using Item = std::pair<double, int>;
    std::vector<Item> heap;
    for (int g = g0; g < g1; ++g) {
      double group_best = bound;
      for (int k = g; k < n_roots; k += n_groups) {
        const int r = roots[k];
        if (rank[r] != k) continue;  // a repeated root
        for (int x : touched) dist[x] = inf, settled[x] = 0;
        touched.clear();
        heap.clear();
        dist[2 * r] = 0.0;
        touched.push_back(2 * r);
        heap.push_back({0.0, 2 * r});
        // Dijkstra in the double cover from (r, 0).  A closed odd walk through r of length L
        // is a path (r,0) -> (r,1); its mirror image (parities swapped) is a path back, so it
        // has an edge a -> b with dist(a) and dist(mirror of b) both at most L / 2, and
        // dist(a) + cost + dist(mirror of b) <= L.  Settling every node closer than best / 2
        // and checking each edge against its settled mirror finds it.
        while (!heap.empty()) {
          std::pop_heap(heap.begin(), heap.end(), std::greater<Item>());
          const auto [d, node] = heap.back();
          heap.pop_back();
          if (2.0 * d >= group_best) break;
          if (d > dist[node]) continue;
          settled[node] = 1;
          const int v = node / 2, parity = node % 2;
          for (int j = c.star_begin[v]; j < c.star_begin[v + 1]; ++j) {
            const int u = c.star_nbr[j], e = c.star_spoke[j];
            if (rank[u] >= 0 && rank[u] < k) continue;  // walks through earlier roots: searched
            const int next = 2 * u + (parity ^ odd[e]), mirror = next ^ 1;
            const double nd = d + cost[e];
            if (settled[mirror] && nd + dist[mirror] < group_best) group_best = nd + dist[mirror];
            if (nd < dist[next]) {
              if (dist[next] == inf) touched.push_back(next);
              dist[next] = nd;
              heap.push_back({nd, next});
              std::push_heap(heap.begin(), heap.end(), std::greater<Item>());
            }
          }
        }
      }
      best[g] = group_best;
    }
  });
  const double shortest = *std::min_element(best.begin(), best.end());
  return shortest < bound ? shortest : inf;
}

OddWalkBound odd_walk_bound(const Connectivity& c, const std::vector<double>& cost, const std::vector<char>& odd,
                            const std::vector<int>& roots, const std::vector<char>& blocked) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(2 * c.n_vertices, inf);
  std::vector<int> label(2 * c.n_vertices, -1);
  auto is_blocked = [&](int v) { return !blocked.empty() && blocked[v]; };
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (int i = 0; i < static_cast<int>(roots.size()); ++i) {
    const int r = roots[i];
    if (is_blocked(r) || label[2 * r] >= 0) continue;
    dist[2 * r] = 0.0;
    label[2 * r] = i;
    pq.push({0.0, 2 * r});
  }
  OddWalkBound out;
  out.length = inf;
  while (!pq.empty()) {
    auto [d, node] = pq.top();
    pq.pop();
    if (d > dist[node]) continue;
    if (d >= out.length) break;  // every pair not yet summed has one term >= d
    const int v = node / 2, parity = node % 2;
    const int other = 2 * v + (1 - parity);
    // The odd-parity distance from the even roots equals the even-parity one from the odd roots.
    if (dist[other] <= d && dist[other] + d < out.length) {
      out.length = dist[other] + d;
      out.root0 = label[parity == 0 ? node : other];
      out.root1 = label[parity == 0 ? other : node];
    }
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int u = c.star_nbr[k], e = c.star_spoke[k];
      if (is_blocked(u)) continue;
      const int next = 2 * u + (parity ^ odd[e]);
      const double nd = d + cost[e];
      if (nd < dist[next]) {
        dist[next] = nd;
        label[next] = label[node];
        pq.push({nd, next});
      }
    }
  }
  return out;
}

std::vector<int> left_spokes(const Connectivity& c, int prev, int v, int next) {
  const int b = c.star_begin[v], n = c.valence(v);
  int p = -1, m = -1;
  for (int k = 0; k < n; ++k) {
    if (c.star_nbr[b + k] == next) p = k;
    if (c.star_nbr[b + k] == prev) m = k;
  }
  std::vector<int> out;
  for (int k = (p + 1) % n; k != m; k = (k + 1) % n) out.push_back(c.star_spoke[b + k]);
  return out;
}

NearestSources nearest_sources(const Connectivity& c, const std::vector<double>& cost,
                               const std::vector<std::vector<int>>& groups, const std::vector<char>& passable) {
  NearestSources ns;
  ns.dist.assign(c.n_vertices, std::numeric_limits<double>::infinity());
  ns.label.assign(c.n_vertices, -1);
  ns.parent.assign(c.n_vertices, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (int g = 0; g < static_cast<int>(groups.size()); ++g)
    for (int v : groups[g])
      if (ns.label[v] < 0) {
        ns.dist[v] = 0.0;
        ns.label[v] = g;
        pq.push({0.0, v});
      }
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > ns.dist[v]) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int u = c.star_nbr[k];
      if (!passable[u]) continue;
      const double nd = d + cost[c.star_spoke[k]];
      if (nd < ns.dist[u]) {
        ns.dist[u] = nd;
        ns.label[u] = ns.label[v];
        ns.parent[u] = v;
        pq.push({nd, u});
      }
    }
  }
  return ns;
}

}  // namespace hqd::detail

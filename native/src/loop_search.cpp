#include "hqd/loop_search.h"

#include "hqd/errors.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <queue>

namespace hqd {
namespace {

struct ShortestPaths {
  std::vector<double> dist;
  std::vector<int> parent;  // vertex, -1 at the root
  std::vector<int> parent_edge;
};

ShortestPaths dijkstra(const Connectivity& c, const std::vector<double>& len, int root) {
  ShortestPaths sp;
  sp.dist.assign(c.n_vertices, std::numeric_limits<double>::infinity());
  sp.parent.assign(c.n_vertices, -1);
  sp.parent_edge.assign(c.n_vertices, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  sp.dist[root] = 0.0;
  pq.push({0.0, root});
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > sp.dist[v]) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int u = c.star_nbr[k], e = c.star_spoke[k];
      const double nd = d + len[e];
      if (nd < sp.dist[u] || (nd == sp.dist[u] && v < sp.parent[u])) {  // ties broken for determinism
        sp.dist[u] = nd;
        sp.parent[u] = v;
        sp.parent_edge[u] = e;
        pq.push({nd, u});
      }
    }
  }
  return sp;
}

struct DisjointSets {
  std::vector<int> parent;
  explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent[a] = b;
    return true;
  }
};

}  // namespace

std::vector<std::vector<int>> candidate_loops(const TriMesh& mesh, const Connectivity& c, const LoopSearchOptions& opts) {
  std::vector<double> len(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) {
    const auto& p = mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][0]));
    const auto& q = mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][1]));
    len[e] = (p - q).norm();
  }
  // Roots by farthest-point sampling.
  std::vector<int> roots{0};
  std::vector<double> nearest = dijkstra(c, len, 0).dist;
  while (static_cast<int>(roots.size()) < opts.roots) {
    const int far = static_cast<int>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    roots.push_back(far);
    const auto d = dijkstra(c, len, far).dist;
    for (int v = 0; v < c.n_vertices; ++v) nearest[v] = std::min(nearest[v], d[v]);
  }

  std::vector<std::vector<int>> out;
  for (int root : roots) {
    const ShortestPaths sp = dijkstra(c, len, root);
    std::vector<char> in_tree(c.n_edges, 0);
    for (int v = 0; v < c.n_vertices; ++v)
      if (sp.parent_edge[v] >= 0) in_tree[sp.parent_edge[v]] = 1;
    std::vector<int> rest;
    for (int e = 0; e < c.n_edges; ++e)
      if (!in_tree[e]) rest.push_back(e);
    auto loop_length = [&](int e) { return sp.dist[c.edge_vertices[e][0]] + sp.dist[c.edge_vertices[e][1]] + len[e]; };
    std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) { return loop_length(a) > loop_length(b); });
    DisjointSets dual(c.n_faces);
    std::vector<int> generators;
    for (int e : rest)
      if (!dual.unite(c.edge_faces[e][0], c.edge_faces[e][1])) generators.push_back(e);
    std::reverse(generators.begin(), generators.end());  // shortest first
    for (int e : generators) {
      // Tree paths from both ends up to their lowest common ancestor.
      std::vector<int> a{c.edge_vertices[e][0]}, b{c.edge_vertices[e][1]};
      while (sp.parent[a.back()] >= 0) a.push_back(sp.parent[a.back()]);
      while (sp.parent[b.back()] >= 0) b.push_back(sp.parent[b.back()]);
      while (a.size() > 1 && b.size() > 1 && a[a.size() - 2] == b[b.size() - 2]) a.pop_back(), b.pop_back();
      // a: u .. lca, b: v .. lca.  Cycle: lca .. u (reverse of a), then v .. (b without lca).
      std::vector<int> cycle(a.rbegin(), a.rend());
      cycle.insert(cycle.end(), b.begin(), b.end() - 1);
      if (cycle.size() >= 3) out.push_back(std::move(cycle));
    }
  }
  return out;
}

std::vector<Loop> greedy_admissible(const Connectivity& c, int genus, const std::vector<std::vector<int>>& candidates,
                                    const std::vector<int>& order, int count, double weight) {
  std::vector<Loop> kept;
  for (int i : order) {
    if (static_cast<int>(kept.size()) >= count) break;
    kept.push_back({candidates[i], weight});
    try {
      initial_foliation(c, genus, kept);
    } catch (const Error&) {
      kept.pop_back();
    }
  }
  return kept;
}

}  // namespace hqd

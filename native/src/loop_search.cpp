#include "hqd/loop_search.h"

#include "hqd/errors.h"

#include "graph_search.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <queue>
#include <random>
#include <set>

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
    detail::DisjointSets dual(c.n_faces);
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

std::vector<std::vector<Loop>> admissible_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                         int how_many, unsigned seed) {
  const auto candidates = candidate_loops(mesh, c);
  std::mt19937 rng(seed);
  std::vector<std::vector<Loop>> out;
  std::set<std::vector<std::vector<int>>> seen;
  const int max_count = genus == 1 ? 1 : 3 * genus - 3;
  for (int attempt = 0; attempt < 20 * how_many && static_cast<int>(out.size()) < how_many; ++attempt) {
    std::vector<int> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    if (attempt > 0) std::shuffle(order.begin(), order.end(), rng);
    const int count = 1 + attempt % max_count;
    auto loops = greedy_admissible(c, genus, candidates, order, count, 1.0);
    if (static_cast<int>(loops.size()) != count) continue;
    std::vector<std::vector<int>> key;
    for (const auto& L : loops) key.push_back(L.vertices);
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) continue;
    for (size_t i = 0; i < loops.size(); ++i) loops[i].weight = 1.0 + 0.5 * static_cast<double>(i);
    out.push_back(std::move(loops));
  }
  return out;
}

double loop_length(const TriMesh& mesh, const std::vector<int>& cycle) {
  double len = 0.0;
  for (size_t k = 0; k < cycle.size(); ++k)
    len += (mesh.point(OpenMesh::VertexHandle(cycle[k])) - mesh.point(OpenMesh::VertexHandle(cycle[(k + 1) % cycle.size()]))).norm();
  return len;
}

namespace {

bool jointly_non_separating(const Connectivity& c, const std::vector<Loop>& loops) {
  return cut_pieces(c, loops).size() == 1;
}

std::vector<Loop> handle_loops_from(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                    int roots);

// Handles: shortest candidates first, each kept if the set stays admissible and non-separating.
// More roots give more candidates; they are doubled (twice) when a system is not found.
std::vector<Loop> handle_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  std::vector<Loop> kept;
  for (int roots = o.roots, attempt = 0; attempt < 3; ++attempt, roots *= 2) {
    kept = handle_loops_from(mesh, c, genus, o, roots);
    if (static_cast<int>(kept.size()) == genus) return kept;
  }
  throw TopologyError("found only " + std::to_string(kept.size()) + " of " + std::to_string(genus) +
                      " disjoint handle loops; give loops by hand");
}

std::vector<Loop> handle_loops_from(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                    int roots) {
  LoopSearchOptions lo;
  lo.roots = roots;
  auto cand = candidate_loops(mesh, c, lo);
  std::vector<double> len(cand.size());
  for (size_t i = 0; i < cand.size(); ++i) len[i] = loop_length(mesh, cand[i]);
  std::vector<int> order(cand.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return len[a] < len[b]; });
  std::vector<Loop> kept;
  for (int i : order) {
    if (static_cast<int>(kept.size()) == genus) break;
    kept.push_back({cand[i], o.weight});
    bool ok = true;
    try {
      initial_foliation(c, genus, kept);
      ok = jointly_non_separating(c, kept);
    } catch (const Error&) {
      ok = false;
    }
    if (!ok) kept.pop_back();
  }
  return kept;
}

// Tunnels for the given handles; `keep_apart` also blocks the rings around earlier tunnels so
// their strips stay disjoint.  Empty if some handle has no tunnel.
std::vector<Loop> tunnel_loops_for(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                   const std::vector<Loop>& handles, bool keep_apart);

std::vector<Loop> tunnel_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  const auto handles = handle_loops(mesh, c, genus, o);
  for (bool keep_apart : {true, false}) {
    auto tunnels = tunnel_loops_for(mesh, c, genus, o, handles, keep_apart);
    if (tunnels.empty()) continue;
    try {
      initial_foliation(c, genus, tunnels);
      if (jointly_non_separating(c, tunnels)) return tunnels;
    } catch (const Error&) {
    }
  }
  throw TopologyError("no admissible system of tunnel loops found; give loops by hand");
}

std::vector<Loop> tunnel_loops_for(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                   const std::vector<Loop>& handles, bool keep_apart) {
  const auto prepared = initial_foliation(c, genus, handles).loops;
  std::vector<double> len(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e)
    len[e] = (mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][0])) -
              mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][1]))).norm();
  std::vector<Loop> tunnels;
  std::vector<char> used(c.n_vertices, 0);  // earlier tunnels and their rings
  for (int i = 0; i < genus; ++i) {
    std::vector<char> odd(c.n_edges, 0), blocked = used;
    for (int e : prepared[i].rungs) odd[e] = 1;
    for (int j = 0; j < genus; ++j)
      if (j != i)
        for (int v : handles[j].vertices) blocked[v] = 1;
    auto cycle = detail::shortest_odd_walk(c, len, odd, handles[i].vertices, blocked, true, true).vertices;
    if (cycle.empty()) return {};
    for (int v : cycle) {
      used[v] = 1;
      if (keep_apart)
        for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) used[c.star_nbr[k]] = 1;
    }
    tunnels.push_back({cycle, o.weight});
  }
  return tunnels;
}

}  // namespace

std::vector<Loop> automatic_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  if (genus < 1) throw TopologyError("automatic loops need genus >= 1");
  return o.mode == AutoLoopMode::Handles ? handle_loops(mesh, c, genus, o) : tunnel_loops(mesh, c, genus, o);
}

AutoLoopMode parse_auto_loop_mode(const std::string& name) {
  if (name == "handles") return AutoLoopMode::Handles;
  if (name == "tunnels") return AutoLoopMode::Tunnels;
  throw InvalidInput("loop mode must be handles or tunnels, got '" + name + "'");
}

const char* auto_loop_mode_name(AutoLoopMode mode) {
  switch (mode) {
    case AutoLoopMode::Handles: return "handles";
    case AutoLoopMode::Tunnels: return "tunnels";
  }
  return "?";
}

}  // namespace hqd

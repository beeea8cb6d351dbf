#include "hqd/loop_search.h"

#include "hqd/errors.h"

#include "graph_search.h"
#include "parallel.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <queue>
#include <random>
#include <set>
#include <thread>

namespace hqd {
namespace {

struct ShortestPaths {
  std::vector<double> dist;
  std::vector<int> parent;  // vertex, -1 at the root
  std::vector<int> parent_edge;
};

// From root, through the vertices marked in `passable` (all if empty).
ShortestPaths dijkstra(const Connectivity& c, const std::vector<double>& len, int root,
                       const std::vector<char>& passable = {}) {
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
      if (!passable.empty() && !passable[u]) continue;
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

// Farthest-point sampling from `first` within `passable` (all if empty).  The sampling computes
// every root's shortest-path tree; with `on_tree`, each is handed over as soon as it is there
// (with its index in the roots' order).
std::vector<int> spread_roots(const Connectivity& c, const std::vector<double>& len, int first, int count,
                              const std::vector<char>& passable = {},
                              const std::function<void(int, ShortestPaths&&)>& on_tree = {}) {
  std::vector<int> roots{first};
  ShortestPaths sp = dijkstra(c, len, first, passable);
  std::vector<double> nearest = sp.dist;
  if (on_tree) on_tree(0, std::move(sp));
  for (int v = 0; v < c.n_vertices; ++v)  // outside: never picked; not reached: picked first
    if (!passable.empty() && !passable[v]) nearest[v] = -1.0;
  while (static_cast<int>(roots.size()) < count) {
    const int far = static_cast<int>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    if (nearest[far] < 0.0) break;
    roots.push_back(far);
    ShortestPaths t = dijkstra(c, len, far, passable);
    for (int v = 0; v < c.n_vertices; ++v) nearest[v] = std::min(nearest[v], t.dist[v]);
    if (on_tree) on_tree(static_cast<int>(roots.size()) - 1, std::move(t));
  }
  return roots;
}

// Up to this many roots, the sampling's trees are kept for the generators until a worker has
// taken them (16 B per vertex each: 77 MB at 300k vertices if every tree waits); with more
// roots (handle_loops retries with 32 and 64) each worker computes its roots' trees again, one
// at a time, as the sampling did.
constexpr int kKeptTrees = 16;

// Greedy homotopy generators from one root, given its shortest-path tree within the vertices
// marked in `passable` (all if empty; the faces that leave them count as one face), shortest
// first.
std::vector<std::vector<int>> generator_loops(const Connectivity& c, const std::vector<double>& len,
                                              const ShortestPaths& sp, const std::vector<char>& passable = {}) {
  std::vector<std::vector<int>> out;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<char> in_tree(c.n_edges, 0);
  for (int v = 0; v < c.n_vertices; ++v)
    if (sp.parent_edge[v] >= 0) in_tree[sp.parent_edge[v]] = 1;
  // The other edges by the length of their loop, longest first, ties by index (the dual's
  // maximum spanning tree below takes them in this order).
  std::vector<std::pair<double, int>> rest;
  for (int e = 0; e < c.n_edges; ++e) {
    const double d0 = sp.dist[c.edge_vertices[e][0]], d1 = sp.dist[c.edge_vertices[e][1]];
    if (!in_tree[e] && d0 < inf && d1 < inf) rest.push_back({d0 + d1 + len[e], e});
  }
  std::sort(rest.begin(), rest.end(), [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  detail::DisjointSets dual(c.n_faces + 1);  // face n_faces: everything outside the region
  if (!passable.empty())
    for (int f = 0; f < c.n_faces; ++f)
      for (int v : c.face_vertices[f])
        if (sp.dist[v] == inf) dual.unite(f, c.n_faces);
  std::vector<int> generators;
  for (const auto& [length, e] : rest)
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
  return out;
}

std::vector<double> edge_lengths(const TriMesh& mesh, const Connectivity& c) {
  std::vector<double> len(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e)
    len[e] = (mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][0])) -
              mesh.point(OpenMesh::VertexHandle(c.edge_vertices[e][1]))).norm();
  return len;
}

// The generators of every root's tree, root after root in the sampling's order.  The sampling
// is sequential (each root is the farthest from those before), and each tree's generators are
// taken on a worker thread as soon as the tree is there, while the sampling goes on.  Each tree
// writes its own list, and the lists are joined in order (the same loops for any number of
// threads).
std::vector<std::vector<int>> rooted_generators(const Connectivity& c, const std::vector<double>& len, int first,
                                                int count, const std::vector<char>& passable = {}) {
  count = std::max(count, 1);  // the sampling always takes `first`
  std::vector<std::vector<std::vector<int>>> per_root;
  if (count > kKeptTrees) {
    const std::vector<int> roots = spread_roots(c, len, first, count, passable);
    per_root.resize(roots.size());
    detail::parallel_for(static_cast<int>(roots.size()), 1, [&](int b, int e) {
      for (int i = b; i < e; ++i) per_root[i] = generator_loops(c, len, dijkstra(c, len, roots[i], passable), passable);
    });
  } else {
    per_root.resize(count);
    std::vector<ShortestPaths> trees(count);
    std::mutex m;
    std::condition_variable cv;
    int produced = 0, next = 0;
    bool done = false;
    std::vector<std::exception_ptr> errors(count);
    auto consume = [&] {
      for (;;) {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return next < produced || done; });
        if (next == produced) return;  // done, and nothing left
        const int i = next++;
        lock.unlock();
        try {
          per_root[i] = generator_loops(c, len, trees[i], passable);
        } catch (...) {
          errors[i] = std::current_exception();
        }
        trees[i] = ShortestPaths{};
      }
    };
    const int n_workers = std::min(detail::worker_threads(), count) - 1;
    std::vector<std::thread> workers;
    workers.reserve(std::max(0, n_workers));
    for (int t = 0; t < n_workers; ++t) {
      try {
        workers.emplace_back(consume);
      } catch (...) {  // std::system_error, or std::bad_alloc for the thread's state
        break;         // no more threads: the rest runs here
      }
    }
    auto finish = [&] {
      {
        std::lock_guard<std::mutex> lock(m);
        done = true;
      }
      cv.notify_all();
      consume();
      for (auto& w : workers) w.join();
    };
    std::vector<int> roots;
    try {
      roots = spread_roots(c, len, first, count, passable, [&](int i, ShortestPaths&& tree) {
        trees[i] = std::move(tree);
        {
          std::lock_guard<std::mutex> lock(m);
          produced = i + 1;
        }
        cv.notify_one();
      });
    } catch (...) {
      finish();
      throw;
    }
    finish();
    for (const auto& error : errors)
      if (error) std::rethrow_exception(error);
    per_root.resize(roots.size());
  }
  std::vector<std::vector<int>> out;
  for (auto& loops : per_root)
    out.insert(out.end(), std::make_move_iterator(loops.begin()), std::make_move_iterator(loops.end()));
  return out;
}

}  // namespace

std::vector<std::vector<int>> candidate_loops(const TriMesh& mesh, const Connectivity& c, const LoopSearchOptions& opts) {
  return rooted_generators(c, edge_lengths(mesh, c), 0, opts.roots);
}

std::vector<Loop> greedy_admissible(const Connectivity& c, int genus, const std::vector<std::vector<int>>& candidates,
                                    const std::vector<int>& order, int count, double weight) {
  std::vector<Loop> kept;
  for (int i : order) {
    if (static_cast<int>(kept.size()) >= count) break;
    kept.push_back({candidates[i], weight});
    try {
      initial_foliation(c, genus, kept, {false});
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

// Adds to `kept` the shortest greedy generator of the surface cut to its `passable` vertices
// (from roots spread over them) that keeps the set admissible and jointly non-separating;
// false if there is none.
bool add_shortest_generator(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                            const std::vector<double>& len, const std::vector<char>& passable, std::vector<Loop>& kept) {
  const int first = static_cast<int>(std::find(passable.begin(), passable.end(), 1) - passable.begin());
  if (first == c.n_vertices) return false;
  std::vector<std::vector<int>> cand = rooted_generators(c, len, first, o.roots, passable);
  std::vector<double> length(cand.size());
  for (size_t i = 0; i < cand.size(); ++i) length[i] = loop_length(mesh, cand[i]);
  std::vector<int> order(cand.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return length[a] < length[b]; });
  for (int i : order) {
    kept.push_back({cand[i], o.weight});
    bool added = false;
    try {
      initial_foliation(c, genus, kept, {false});
      added = jointly_non_separating(c, kept);
    } catch (const Error&) {
    }
    if (added) return true;
    kept.pop_back();
  }
  return false;
}

// Completes `kept` with greedy generators of the surface cut along it (of its vertices off the
// kept loops and their rings, so every generator is disjoint from them and their strips stay
// apart), shortest first, each kept if the set stays admissible and non-separating.  The
// generators of the whole mesh all pass through their roots, and near a short handle they may
// all cross a kept loop (seahorse_50k: 7 of 8 handles without this).
void complete_handles(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                      std::vector<Loop>& kept) {
  const auto len = edge_lengths(mesh, c);
  while (static_cast<int>(kept.size()) < genus) {
    std::vector<char> passable(c.n_vertices, 1);
    for (const auto& L : kept)
      for (int v : L.vertices) {
        passable[v] = 0;
        for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) passable[c.star_nbr[k]] = 0;
      }
    if (!add_shortest_generator(mesh, c, genus, o, len, passable, kept)) return;
  }
}

// Handles: shortest candidates first, each kept if the set stays admissible and non-separating,
// then completed from the cut surface if short.  More roots give more candidates; they are
// doubled (twice) when a system is still not found.
std::vector<Loop> handle_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  std::vector<Loop> kept;
  for (int roots = o.roots, attempt = 0; attempt < 3; ++attempt, roots *= 2) {
    kept = handle_loops_from(mesh, c, genus, o, roots);
    if (static_cast<int>(kept.size()) < genus) complete_handles(mesh, c, genus, o, kept);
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
  std::vector<char> used(c.n_vertices, 0);  // on a kept loop: a candidate through it is not disjoint
  for (int i : order) {
    if (static_cast<int>(kept.size()) == genus) break;
    if (std::any_of(cand[i].begin(), cand[i].end(), [&](int v) { return used[v] != 0; })) continue;
    kept.push_back({cand[i], o.weight});
    bool ok = true;
    try {
      initial_foliation(c, genus, kept, {false});
      ok = jointly_non_separating(c, kept);
    } catch (const Error&) {
      ok = false;
    }
    if (!ok) kept.pop_back();
    else
      for (int v : cand[i]) used[v] = 1;
  }
  return kept;
}

// Hop distance (edges) from the vertices of the loops, capped at `cap`.
std::vector<int> hops_from(const Connectivity& c, const std::vector<Loop>& loops, int cap) {
  std::vector<int> hop(c.n_vertices, cap);
  std::vector<int> queue;
  for (const auto& L : loops)
    for (int v : L.vertices) hop[v] = 0, queue.push_back(v);
  for (size_t q = 0; q < queue.size(); ++q) {
    const int v = queue[q];
    if (hop[v] + 1 >= cap) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int u = c.star_nbr[k];
      if (hop[u] > hop[v] + 1) hop[u] = hop[v] + 1, queue.push_back(u);
    }
  }
  return hop;
}

// Handles that keep room between them (for tunnels and splitting loops to pass): one at a time,
// the shortest generator of the surface cut along those so far that keeps the set
// admissible and non-separating, taken among the vertices `clearance` edges or more off them
// (5, then 4, 3, 2: far handles come first, crowded ones last).  Fewer than g if none is left.
std::vector<Loop> spaced_handle_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  const auto len = edge_lengths(mesh, c);
  std::vector<Loop> kept;
  while (static_cast<int>(kept.size()) < genus) {
    const auto hop = hops_from(c, kept, 8);
    bool added = false;
    for (int clearance : {5, 4, 3, 2}) {
      std::vector<char> passable(c.n_vertices, 0);
      for (int v = 0; v < c.n_vertices; ++v) passable[v] = hop[v] >= clearance;
      added = add_shortest_generator(mesh, c, genus, o, len, passable, kept);
      if (added) break;
    }
    if (!added) break;
  }
  return kept;
}

// Tunnels for the given handles, kept off the earlier tunnels and, at `spacing` 2, off their
// rings, so their strips stay disjoint; at spacing 1 off their strips only (the faces of each
// strip, as initial_foliation places it), so a tunnel may pass next to an earlier one on the
// side away from its strip.  Empty if some handle has no tunnel.
std::vector<Loop> tunnel_loops_for(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                   const std::vector<Loop>& handles, int spacing);

std::vector<Loop> tunnel_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  // The shortest handles first; where they crowd (wheel_28k: the walls and back face of its
  // coarse hub and spokes are one triangle row each, so every handle is within 2 to 8 edges of
  // the others), tunnels for spaced handles.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const auto handles = attempt == 0 ? handle_loops(mesh, c, genus, o)
                                      : spaced_handle_loops(mesh, c, genus, o);
    if (static_cast<int>(handles.size()) < genus) break;
    for (int spacing : {2, 1}) {
      auto tunnels = tunnel_loops_for(mesh, c, genus, o, handles, spacing);
      if (tunnels.empty()) continue;
      try {
        initial_foliation(c, genus, tunnels, {false});
        if (jointly_non_separating(c, tunnels)) return tunnels;
      } catch (const Error&) {
      }
    }
  }
  throw TopologyError("no admissible system of tunnel loops found; give loops by hand");
}

std::vector<Loop> tunnel_loops_for(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                   const std::vector<Loop>& handles, int spacing) {
  const auto prepared = initial_foliation(c, genus, handles, {false}).loops;
  const auto len = edge_lengths(mesh, c);
  // Earlier tunnels (and their rings or strips) can wall off a later handle's way across where
  // the mesh leaves few vertices between the handles.  A handle whose tunnel is walled off is
  // searched first on the next attempt; at most genus attempts (a handle is moved to the front
  // once, so no order repeats).
  std::vector<int> order(genus);
  std::iota(order.begin(), order.end(), 0);
  std::vector<char> moved(genus, 0);
  for (int attempt = 0; attempt < genus; ++attempt) {
    std::vector<Loop> tunnels(genus);
    std::vector<char> used(c.n_vertices, 0);  // earlier tunnels and their rings
    int failed = -1;
    for (int i : order) {
      // The shortest walk from a vertex r of handle i back to r, leaving on one side and coming
      // back from the other (odd on the rungs), through no other handle vertex: it crosses
      // handle i once, so in the surface cut along the handles it is one arc between the two
      // sides of handle i.  Such arcs never disconnect the cut surface, so each later handle
      // keeps a way across (up to room on the mesh); a walk crossing 3 times could cut it off.
      std::vector<char> odd(c.n_edges, 0), blocked = used;
      for (int e : prepared[i].rungs) odd[e] = 1;
      for (const auto& H : handles)
        for (int v : H.vertices) blocked[v] = 1;
      detail::OddWalk best;
      best.length = std::numeric_limits<double>::infinity();
      for (int r : handles[i].vertices) {
        if (used[r]) continue;
        blocked[r] = 0;
        auto walk = detail::shortest_odd_walk(c, len, odd, {r}, blocked, true, true, best.length);
        blocked[r] = 1;
        if (!walk.vertices.empty() && walk.length < best.length) best = std::move(walk);
      }
      auto cycle = std::move(best.vertices);
      if (cycle.empty()) {
        failed = i;
        break;
      }
      for (int v : cycle) {
        used[v] = 1;
        if (spacing == 2)
          for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) used[c.star_nbr[k]] = 1;
      }
      tunnels[i] = {cycle, o.weight};
      if (spacing == 1) {  // the strips of the tunnels so far, in the order found
        std::vector<Loop> found;
        for (int j : order) {
          if (!tunnels[j].vertices.empty()) found.push_back(tunnels[j]);
          if (j == i) break;
        }
        try {
          const auto prepared_found = initial_foliation(c, genus, found, {false});
          for (int f : prepared_found.loops.back().strip_faces)
            for (int v : c.face_vertices[f]) used[v] = 1;
        } catch (const Error&) {
          failed = i;
          break;
        }
      }
    }
    if (failed < 0) return tunnels;
    if (failed == order.front() || moved[failed]) return {};  // walled off by the handles alone, or a cycle
    moved[failed] = 1;
    order.erase(std::find(order.begin(), order.end(), failed));
    order.insert(order.begin(), failed);
  }
  return {};
}

// ---- Pants: split the pieces of the cut until every piece is a pair of pants. ----

int side_index(int loop, Side side) { return 2 * loop + (side == Side::Right ? 1 : 0); }

// The mesh cut along loops, as the splitting search sees it.  A boundary of a piece is a loop
// side, numbered side_index(loop, side); its "ring" is the vertices next to the loop on that side.
struct CutView {
  std::vector<CutPiece> pieces;        // cut_pieces
  std::vector<int> vertex_piece;       // #V index into pieces, -1 on a loop
  std::vector<int> loop_of;            // #V loop index, -1 off the loops
  std::vector<int> star_side;          // per star entry of a loop vertex: side_index of the spoke, -1 along the loop
  std::vector<std::vector<int>> ring;  // [side_index] sorted vertices next to that side, off the loops
  std::vector<Side> strip_side;        // per loop, the side of its strip in initial_foliation
};

// \pre the loops are admissible (initial_foliation succeeds).
CutView cut_view(const Connectivity& c, int genus, const std::vector<Loop>& loops, bool overlap = false) {
  CutView cut;
  for (const auto& P : initial_foliation(c, genus, loops, {overlap}).loops) cut.strip_side.push_back(P.side);
  cut.pieces = cut_pieces(c, loops);
  const int n = static_cast<int>(loops.size());
  std::vector<int> side_piece(2 * n, -1);
  for (int p = 0; p < static_cast<int>(cut.pieces.size()); ++p)
    for (const auto& [i, side] : cut.pieces[p].boundaries) side_piece[side_index(i, side)] = p;
  std::vector<char> loop_edge(c.n_edges, 0);
  cut.loop_of.assign(c.n_vertices, -1);
  cut.star_side.assign(c.star_nbr.size(), -1);
  for (int i = 0; i < n; ++i) {
    const auto& vs = loops[i].vertices;
    for (size_t k = 0; k < vs.size(); ++k) {
      cut.loop_of[vs[k]] = i;
      loop_edge[c.edge_between(vs[k], vs[(k + 1) % vs.size()])] = 1;
    }
  }
  // Faces joined across non-loop edges, as in cut_pieces; each root is named by a loop side.
  detail::DisjointSets faces(c.n_faces);
  for (int e = 0; e < c.n_edges; ++e)
    if (!loop_edge[e]) faces.unite(c.edge_faces[e][0], c.edge_faces[e][1]);
  std::vector<int> root_piece(c.n_faces, -1);
  cut.ring.assign(2 * n, {});
  for (int i = 0; i < n; ++i) {
    const auto& vs = loops[i].vertices;
    const int m = static_cast<int>(vs.size());
    for (int k = 0; k < m; ++k) {
      const int prev = vs[(k + m - 1) % m], v = vs[k], next = vs[(k + 1) % m];
      for (Side side : {Side::Left, Side::Right}) {
        const int sidx = side_index(i, side);
        for (int e : side == Side::Left ? detail::left_spokes(c, prev, v, next) : detail::left_spokes(c, next, v, prev)) {
          const int u = c.edge_vertices[e][0] == v ? c.edge_vertices[e][1] : c.edge_vertices[e][0];
          for (int q = c.star_begin[v]; q < c.star_begin[v + 1]; ++q)
            if (c.star_nbr[q] == u) cut.star_side[q] = sidx;
          if (cut.loop_of[u] >= 0) continue;
          cut.ring[sidx].push_back(u);
        }
      }
      // The face after the spoke to next lies left of the loop, the face after the spoke to prev right.
      for (int q = c.star_begin[v]; q < c.star_begin[v + 1]; ++q) {
        if (c.star_nbr[q] == next) root_piece[faces.find(c.star_face[q])] = side_piece[side_index(i, Side::Left)];
        if (c.star_nbr[q] == prev) root_piece[faces.find(c.star_face[q])] = side_piece[side_index(i, Side::Right)];
      }
    }
  }
  for (auto& r : cut.ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  cut.vertex_piece.assign(c.n_vertices, -1);
  for (int v = 0; v < c.n_vertices; ++v)
    if (cut.loop_of[v] < 0) cut.vertex_piece[v] = root_piece[faces.find(c.star_face[c.star_begin[v]])];
  return cut;
}

// Groups of source vertices (rings, or whole blocked sets) and the shortest links between
// their cells in a graph Voronoi diagram; Kruskal over the links gives a minimum spanning tree
// of shortest paths between the groups (Mehlhorn's construction).
struct Cells {
  struct Link {
    double length;
    int a, b, edge;  // groups a < b, joined across `edge`
  };
  detail::NearestSources vor;
  std::vector<Link> links;  // the shortest link of every two touching cells, shortest first

  Cells(const Connectivity& c, const std::vector<double>& len, const std::vector<std::vector<int>>& groups,
        const std::vector<char>& passable)
      : vor(detail::nearest_sources(c, len, groups, passable)) {
    std::map<std::pair<int, int>, Link> best;
    for (int e = 0; e < c.n_edges; ++e) {
      const int u = c.edge_vertices[e][0], v = c.edge_vertices[e][1];
      const int lu = vor.label[u], lv = vor.label[v];
      if (lu < 0 || lv < 0 || lu == lv) continue;
      const Link link{vor.dist[u] + len[e] + vor.dist[v], std::min(lu, lv), std::max(lu, lv), e};
      auto it = best.find({link.a, link.b});
      if (it == best.end() || link.length < it->second.length) best[{link.a, link.b}] = link;
    }
    for (const auto& kv : best) links.push_back(kv.second);
    std::stable_sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.length < y.length; });
  }

  /// Kruskal over the links between groups marked in `member` (#groups).
  std::vector<Link> tree(const std::vector<char>& member) const {
    std::vector<Link> out;
    detail::DisjointSets joined(static_cast<int>(member.size()));
    for (const auto& l : links)
      if (member[l.a] && member[l.b] && joined.unite(l.a, l.b)) out.push_back(l);
    return out;
  }

  /// The link's path, from a source of group a to a source of group b.
  std::vector<int> path(const Connectivity& c, const Link& l) const {
    int u = c.edge_vertices[l.edge][0], v = c.edge_vertices[l.edge][1];
    if (vor.label[u] != l.a) std::swap(u, v);
    std::vector<int> p;
    for (int x = u; x >= 0; x = vor.parent[x]) p.push_back(x);
    std::reverse(p.begin(), p.end());
    for (int x = v; x >= 0; x = vor.parent[x]) p.push_back(x);
    return p;
  }
};

// One way to split a piece: the shortest closed walk through `passable` vertices that avoids
// the blocked sets side1 and side2 and crosses `arc` (a path from side1 to side2; its ends may
// also be loop vertices of the two sides) an odd number of times.  If each side is connected
// (boundaries joined by paths), the walk separates them: with >= 2 boundaries on each side it is
// neither contractible nor peripheral.  Over all roots on the arc the shortest such walk is
// simple (a repeated vertex would split off a shorter odd walk).
struct SplitSearch {
  std::vector<char> blocked;  // #V
  std::vector<char> odd;      // #E spokes left of the arc
  std::vector<int> roots;     // the arc's stretch strictly between the sides, in order
  detail::OddWalkBound bound;
};

// Empty roots if the sides touch (no vertex between them on the arc) or no such walk exists.
SplitSearch split_search(const Connectivity& c, const std::vector<double>& len, const std::vector<char>& passable,
                         const std::vector<int>& side1, const std::vector<int>& side2, const std::vector<int>& arc) {
  SplitSearch s;
  std::vector<char> tag(c.n_vertices, 0);  // only passable vertices need blocking
  for (int v : side1)
    if (passable[v]) tag[v] |= 1;
  for (int v : side2)
    if (passable[v]) tag[v] |= 2;
  const int n = static_cast<int>(arc.size());
  // The ends must be off the walks: blocked by their sides or not passable at all.
  if (n < 3 || (passable[arc[0]] && tag[arc[0]] != 1) || (passable[arc[n - 1]] && tag[arc[n - 1]] != 2)) return s;
  int first = 0, last = n - 1;
  for (int q = 0; q < n; ++q)
    if (tag[arc[q]] & 1) first = q;
  for (int q = n - 1; q > first; --q)
    if (tag[arc[q]] & 2) last = q;
  if (last - first < 2 || (first > 0 && tag[arc[first]] != 1) || (last < n - 1 && tag[arc[last]] != 2)) return s;
  s.blocked.resize(c.n_vertices);
  s.odd.assign(c.n_edges, 0);
  for (int v = 0; v < c.n_vertices; ++v) s.blocked[v] = !passable[v] || tag[v] != 0;
  for (int q = first + 1; q < last; ++q)
    for (int e : detail::left_spokes(c, arc[q - 1], arc[q], arc[q + 1])) s.odd[e] ^= 1;
  s.roots.assign(arc.begin() + first + 1, arc.begin() + last);
  s.bound = detail::odd_walk_bound(c, len, s.odd, s.roots, s.blocked);
  if (s.bound.root0 < 0) s.roots.clear();
  return s;
}

// The walk of a split search if it is shorter than `below` (else empty).  The roots between the
// bound's two nearest roots (and two more on each side) are tried first; all roots only if none of
// those gives a simple walk and there is no shorter walk to beat.
std::vector<int> split_walk(const Connectivity& c, const std::vector<double>& len, const SplitSearch& s, double below) {
  const int n = static_cast<int>(s.roots.size());
  const int lo = std::max(0, std::min(s.bound.root0, s.bound.root1) - 2);
  const int hi = std::min(n - 1, std::max(s.bound.root0, s.bound.root1) + 2);
  const std::vector<int> window(s.roots.begin() + lo, s.roots.begin() + hi + 1);
  auto walk = detail::shortest_odd_walk(c, len, s.odd, window, s.blocked, true, true, below);
  if (walk.vertices.empty() && below == std::numeric_limits<double>::infinity() && hi - lo + 1 < n)
    walk = detail::shortest_odd_walk(c, len, s.odd, s.roots, s.blocked, true, true, below);
  return walk.vertices;
}

// A piece as the splitting search sees it at a `spacing`: 2, new loops keep off every loop and
// its ring, so their strips stay disjoint; 1, they keep off the loops and the strip sides' rings
// only (their own strips are left to initial_foliation); 0, off the loops only.  Boundaries that no such loop can pass
// between are glued into one group (rings sharing a vertex, or joined by an edge between their
// blocked vertices; a loop vertex counts for the side the edge leaves it on).
struct PieceView {
  std::vector<char> blocks_ring;        // per boundary j of the piece: its ring is not walkable
  std::vector<char> passable;           // #V walkable vertices of the piece
  std::vector<int> group_of_boundary;   // per boundary j
  std::vector<int> group_of_side;       // per side_index, -1 off the piece
  std::vector<int> weight;              // per group, its number of boundaries
  std::vector<std::vector<int>> rings;  // per group, its boundaries' rings
};

PieceView piece_view(const Connectivity& c, const CutView& cut, int piece, int spacing) {
  const auto& bnd = cut.pieces[piece].boundaries;
  const int k = static_cast<int>(bnd.size());
  PieceView pv;
  std::vector<int> boundary_of(cut.ring.size(), -1);   // side_index -> j
  std::vector<std::vector<int>> owners(c.n_vertices);  // boundaries whose blocked ring holds the vertex
  for (int j = 0; j < k; ++j) {
    const int sidx = side_index(bnd[j].first, bnd[j].second);
    boundary_of[sidx] = j;
    pv.blocks_ring.push_back(spacing == 2 || (spacing == 1 && bnd[j].second == cut.strip_side[bnd[j].first]));
    if (pv.blocks_ring[j])
      for (int v : cut.ring[sidx]) owners[v].push_back(j);
  }
  pv.passable.assign(c.n_vertices, 0);
  for (int v = 0; v < c.n_vertices; ++v) pv.passable[v] = cut.vertex_piece[v] == piece && owners[v].empty();

  detail::DisjointSets glue(k);
  for (int v = 0; v < c.n_vertices; ++v)
    for (size_t t = 1; t < owners[v].size(); ++t) glue.unite(owners[v][0], owners[v][t]);
  auto end_owner = [&](int v, int q) {  // a boundary blocking v, seen along star entry q of v; -1 if none
    if (cut.loop_of[v] >= 0) return cut.star_side[q] >= 0 ? boundary_of[cut.star_side[q]] : -1;
    return owners[v].empty() ? -1 : owners[v][0];
  };
  for (int v = 0; v < c.n_vertices; ++v)
    for (int q = c.star_begin[v]; q < c.star_begin[v + 1]; ++q) {
      const int u = c.star_nbr[q];
      if (u < v) continue;
      const int a = end_owner(v, q);
      if (a < 0) continue;
      for (int r = c.star_begin[u]; r < c.star_begin[u + 1]; ++r)
        if (c.star_nbr[r] == v) {
          const int b = end_owner(u, r);
          if (b >= 0) glue.unite(a, b);
        }
    }
  std::vector<int> group_of_root(k, -1);
  pv.group_of_boundary.resize(k);
  pv.group_of_side.assign(cut.ring.size(), -1);
  for (int j = 0; j < k; ++j) {
    const int r = glue.find(j);
    if (group_of_root[r] < 0) {
      group_of_root[r] = static_cast<int>(pv.weight.size());
      pv.weight.push_back(0);
      pv.rings.emplace_back();
    }
    const int g = group_of_root[r];
    const int sidx = side_index(bnd[j].first, bnd[j].second);
    pv.group_of_boundary[j] = g;
    pv.group_of_side[sidx] = g;
    pv.weight[g]++;
    pv.rings[g].insert(pv.rings[g].end(), cut.ring[sidx].begin(), cut.ring[sidx].end());
  }
  return pv;
}

// Whether the glued groups of a piece still allow a split: two sides of >= 2 boundaries each
// (a necessary condition; the sides must also be joinable).  Pants need none.
bool splittable(const PieceView& pv) {
  const int total = std::accumulate(pv.weight.begin(), pv.weight.end(), 0);
  if (total <= 3) return true;
  const int largest = *std::max_element(pv.weight.begin(), pv.weight.end());
  return pv.weight.size() >= 2 && !(pv.weight.size() == 2 && total - largest < 2);
}

// Stronger, for the search that keeps room: a group of 3 or more glued boundaries in a piece of
// 4 or more can never be finished (its pants would need a fourth boundary around it).
bool finishable(const PieceView& pv) {
  const int total = std::accumulate(pv.weight.begin(), pv.weight.end(), 0);
  return splittable(pv) && (total <= 3 || *std::max_element(pv.weight.begin(), pv.weight.end()) <= 2);
}

// Loops that split a planar piece with k >= 4 boundaries into two pieces with >= 3 each.
// Glued groups (see PieceView) always stay on one side; the groups (their rings) are joined by
// shortest paths between touching Voronoi cells.  A side must hold >= 2 boundaries.
//  * Tree splits: every edge of the spanning tree that leaves >= 2 boundaries on each side; the
//    loop crosses that edge's path and avoids the other tree paths.
//  * Cuffs: for every link x-y (and every glued group of >= 2 boundaries on its own), a loop
//    around it, away from the others (joined by their own tree): it cuts off that side alone.
//    With `reroute`, the others' tree is recomputed around it (its cells may separate theirs, as
//    when one cell touches all the others) -- two more Dijkstra runs each, so only as a fallback.
// `spacing` as for PieceView, or -1 / -2 for loops meant to take their strip towards side 2 / 1:
// they may run next to any loop (spacing 0) but those of that side whose strip faces them.  Two
// strips only clash where both face the gap between their loops, so this leaves a loop one row
// wide next to a strip (initial_foliation, which tries both sides, has the last word).
std::vector<SplitSearch> split_searches(const Connectivity& c, const std::vector<double>& len, const CutView& cut,
                                        int piece, int spacing, bool reroute) {
  const auto& bnd = cut.pieces[piece].boundaries;
  const int k = static_cast<int>(bnd.size());
  const PieceView pv = piece_view(c, cut, piece, std::max(spacing, 0));
  const auto& passable = pv.passable;
  const auto& weight = pv.weight;
  const auto& rings = pv.rings;
  const auto& group_of_boundary = pv.group_of_boundary;
  const auto& group_of_side = pv.group_of_side;
  auto blocks_ring = [&](int j) { return pv.blocks_ring[j] != 0; };
  const int m = static_cast<int>(weight.size());
  auto weight_of = [&](const std::vector<char>& member) {
    int w = 0;
    for (int g = 0; g < m; ++g) w += member[g] ? weight[g] : 0;
    return w;
  };
  const Cells cells(c, len, rings, passable);
  const auto tree = cells.tree(std::vector<char>(m, 1));
  if (static_cast<int>(tree.size()) != m - 1) return {};  // some group is out of reach

  std::vector<SplitSearch> out;
  // A loop vertex next to ring vertex r on a boundary of the marked groups (an arc's end), or -1.
  auto anchor = [&](int r, const std::vector<char>& member) {
    for (int q = c.star_begin[r]; q < c.star_begin[r + 1]; ++q) {
      const int x = c.star_nbr[q];
      if (cut.loop_of[x] < 0) continue;
      for (int t = c.star_begin[x]; t < c.star_begin[x + 1]; ++t)
        if (c.star_nbr[t] == r && cut.star_side[t] >= 0 && group_of_side[cut.star_side[t]] >= 0 &&
            member[group_of_side[cut.star_side[t]]])
          return x;
    }
    return -1;
  };
  auto add = [&](const std::vector<int>& side1, const std::vector<int>& side2, std::vector<int> arc,
                 const std::vector<char>& in1, const std::vector<char>& in2) {
    if (arc.empty()) return;
    // An end on a walkable ring vertex (spacing 1) is moved onto its loop.
    auto on = [](const std::vector<int>& side, int v) { return std::find(side.begin(), side.end(), v) != side.end(); };
    if (passable[arc.front()] && !on(side1, arc.front())) {
      const int x = anchor(arc.front(), in1);
      if (x < 0) return;
      arc.insert(arc.begin(), x);
    }
    if (passable[arc.back()] && !on(side2, arc.back())) {
      const int x = anchor(arc.back(), in2);
      if (x < 0) return;
      arc.push_back(x);
    }
    auto s = split_search(c, len, passable, side1, side2, arc);
    if (!s.roots.empty()) out.push_back(std::move(s));
  };
  // The rings of the marked groups and the paths of the given links.  At spacing 1 the rings
  // are walkable: they only seed the searches.
  auto blob = [&](const std::vector<char>& member, const std::vector<Cells::Link>& links, const Cells& cl) {
    std::vector<int> vs;
    for (int g = 0; g < m; ++g)
      if (member[g]) vs.insert(vs.end(), rings[g].begin(), rings[g].end());
    for (const auto& l : links) {
      const auto p = cl.path(c, l);
      vs.insert(vs.end(), p.begin(), p.end());
    }
    return vs;
  };
  auto block = [&](const std::vector<char>& member, const std::vector<Cells::Link>& links, const Cells& cl, int which) {
    auto vs = blob(std::vector<char>(m, 0), links, cl);
    const bool strip_rings = spacing == which - 3;  // side `which` faces the new loop's strip
    for (int j = 0; j < k; ++j)
      if (member[group_of_boundary[j]] &&
          (blocks_ring(j) || (strip_rings && bnd[j].second == cut.strip_side[bnd[j].first]))) {
        const auto& ring = cut.ring[side_index(bnd[j].first, bnd[j].second)];
        vs.insert(vs.end(), ring.begin(), ring.end());
      }
    return vs;
  };
  // The largest part (by weight) of the links' forest over the marked groups.
  auto largest_part = [&](const std::vector<char>& member, const std::vector<Cells::Link>& forest) {
    detail::DisjointSets parts(m);
    for (const auto& l : forest) parts.unite(l.a, l.b);
    std::vector<int> w(m, 0);
    for (int g = 0; g < m; ++g)
      if (member[g]) w[parts.find(g)] += weight[g];
    const int root = static_cast<int>(std::max_element(w.begin(), w.end()) - w.begin());
    std::vector<char> in(m, 0);
    for (int g = 0; g < m; ++g) in[g] = member[g] && parts.find(g) == root;
    std::vector<Cells::Link> links;
    for (const auto& l : forest)
      if (in[l.a]) links.push_back(l);
    return std::make_pair(in, links);
  };

  if (!reroute)
    for (size_t t = 0; t < tree.size(); ++t) {
      detail::DisjointSets parts(m);
      for (size_t s = 0; s < tree.size(); ++s)
        if (s != t) parts.unite(tree[s].a, tree[s].b);
      std::vector<char> in1(m), in2(m);
      for (int g = 0; g < m; ++g) in1[g] = parts.find(g) == parts.find(tree[t].a), in2[g] = !in1[g];
      if (weight_of(in1) < 2 || weight_of(in2) < 2) continue;
      std::vector<Cells::Link> links1, links2;
      for (size_t s = 0; s < tree.size(); ++s)
        if (s != t) (in1[tree[s].a] ? links1 : links2).push_back(tree[s]);
      add(block(in1, links1, cells, 1), block(in2, links2, cells, 2), cells.path(c, tree[t]), in1, in2);
    }

  // Cuffs around one side: a link's two groups, or one heavy group.
  std::vector<std::pair<std::vector<char>, std::vector<Cells::Link>>> cuffs;
  for (int g = 0; g < m; ++g)
    if (weight[g] >= 2) {
      std::vector<char> in1(m, 0);
      in1[g] = 1;
      cuffs.push_back({in1, {}});
    }
  for (const auto& xy : cells.links) {
    std::vector<char> in1(m, 0);
    in1[xy.a] = in1[xy.b] = 1;
    cuffs.push_back({in1, {xy}});
  }
  for (const auto& [in1, links1] : cuffs) {
    std::vector<char> rest(m);
    for (int g = 0; g < m; ++g) rest[g] = !in1[g];
    if (weight_of(rest) < 2) continue;
    const auto side1 = block(in1, links1, cells, 1);
    if (!reroute) {
      const auto [in2, links2] = largest_part(rest, cells.tree(rest));
      if (weight_of(in2) < 2) continue;
      for (const auto& l : cells.links)  // the shortest link between the sides
        if ((in1[l.a] && in2[l.b]) || (in2[l.a] && in1[l.b])) {
          auto arc = cells.path(c, l);
          if (in2[l.a]) std::reverse(arc.begin(), arc.end());
          add(side1, block(in2, links2, cells, 2), arc, in1, in2);
          break;
        }
      continue;
    }
    // Reroute: the others joined by paths that keep one vertex away from side 1.
    const auto seeds1 = blob(in1, links1, cells);
    std::vector<char> around(passable);
    for (int v : seeds1) {
      around[v] = 0;
      for (int q = c.star_begin[v]; q < c.star_begin[v + 1]; ++q) around[c.star_nbr[q]] = 0;
    }
    std::vector<std::vector<int>> rest_rings(m);
    for (int g = 0; g < m; ++g)
      if (rest[g]) rest_rings[g] = rings[g];
    const Cells rest_cells(c, len, rest_rings, around);
    const auto [in2, links2] = largest_part(rest, rest_cells.tree(rest));
    if (weight_of(in2) < 2) continue;
    const auto seeds2 = blob(in2, links2, rest_cells);
    std::vector<char> between(passable);
    for (int v : seeds1) between[v] = 0;
    for (int v : seeds2) between[v] = 0;
    const Cells two(c, len, {seeds1, seeds2}, between);
    if (two.links.empty()) continue;
    add(side1, block(in2, links2, rest_cells, 2), two.path(c, two.links.front()), in1, in2);
  }
  return out;
}

// A splitting search left with a piece it cannot split, and how many loops it had by then.
struct PantsStuck : TopologyError {
  PantsStuck(const std::string& what, std::string why, std::vector<Loop> found)
      : TopologyError(what), reason(std::move(why)), loops(std::move(found)) {}
  std::string reason;       // "found only k of n pants loops: ..."
  std::vector<Loop> loops;  // the admissible system found so far
};

// Splits of the one planar piece that g jointly non-separating loops leave (a sphere with 2g
// holes) until every piece is a pair of pants: 2g - 3 more loops, each the shortest found that
// keeps the system admissible (searches in order of their lower bounds, each pruned by the best
// so far).  Fallbacks, in order, when a piece has no split: rerouted cuffs, then loops at
// spacing 1.  With `roomy`, every search is run to the end and the split kept is the one that
// leaves the fewest boundaries glued in the new pieces (then the shortest), new pieces must stay
// finishable, and loops next to strips (spacing -1, -2) are a further fallback.  Last, in both,
// loops at spacing 0, whose strips may share triangles with others' (seahorse_50k: 16 -> 18 of 21).
std::vector<Loop> split_to_pants(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                                 std::vector<Loop> loops, bool roomy) {
  const auto len = edge_lengths(mesh, c);
  bool overlapped = false;  // a loop's strip shares triangles with another's: cut views must allow it
  while (static_cast<int>(loops.size()) < 3 * genus - 3) {
    const CutView cut = cut_view(c, genus, loops, overlapped);
    int piece = -1;
    for (int p = 0; p < static_cast<int>(cut.pieces.size()) && piece < 0; ++p)
      if (cut.pieces[p].genus == 0 && cut.pieces[p].boundaries.size() > 3) piece = p;
    // The shortest admissible walk after which both new pieces can still be split (else the
    // shortest admissible one).
    std::vector<int> best, fallback;
    double fallback_length = std::numeric_limits<double>::infinity();
    static const int spacings[] = {2, 1, -1, -2};
    const double inf = std::numeric_limits<double>::infinity();
    for (int attempt = 0; attempt < (roomy ? 8 : 4) && piece >= 0 && best.empty(); ++attempt) {
      auto searches = split_searches(c, len, cut, piece, spacings[attempt / 2], attempt % 2 == 1);
      std::stable_sort(searches.begin(), searches.end(), [](const SplitSearch& a, const SplitSearch& b) {
        return a.bound.length < b.bound.length;
      });
      double best_length = inf;
      std::pair<int, int> best_glue{std::numeric_limits<int>::max(), 0};
      for (const auto& s : searches) {
        if (!roomy && s.bound.length >= best_length) break;
        auto cycle = split_walk(c, len, s, roomy ? inf : best_length);
        if (cycle.empty()) continue;
        const double length = loop_length(mesh, cycle);
        loops.push_back({cycle, o.weight});
        try {
          const CutView next = cut_view(c, genus, loops, overlapped);
          bool ok = true;
          std::pair<int, int> glue{0, 0};  // boundaries glued to others in the new pieces, at spacing 1, 2
          for (int p = 0; p < static_cast<int>(next.pieces.size()); ++p)
            for (const auto& [i, side] : next.pieces[p].boundaries)
              if (i + 1 == static_cast<int>(loops.size())) {
                const PieceView pv = piece_view(c, next, p, 1);
                ok = ok && (roomy ? finishable(pv) : splittable(pv));
                const int k = static_cast<int>(next.pieces[p].boundaries.size());
                if (roomy && k > 3) {
                  glue.first += k - static_cast<int>(pv.weight.size());
                  glue.second += k - static_cast<int>(piece_view(c, next, p, 2).weight.size());
                }
              }
          if (ok && roomy && (glue > best_glue || (glue == best_glue && length >= best_length))) ok = false;
          if (ok) {
            best_length = length;
            best_glue = glue;
            best = std::move(cycle);
          } else if (length < fallback_length) {
            fallback_length = length;
            fallback = std::move(cycle);
          }
        } catch (const Error&) {
        }
        loops.pop_back();
      }
    }
    if (best.empty()) best = std::move(fallback);
    // Stuck at every spacing that keeps strips clear: a loop off the others' vertices only, its
    // strip sharing triangles with theirs if need be (loops.h), the shortest that fits.
    for (int attempt = 0; attempt < 2 && piece >= 0 && best.empty(); ++attempt) {
      auto searches = split_searches(c, len, cut, piece, 0, attempt == 1);
      std::stable_sort(searches.begin(), searches.end(), [](const SplitSearch& a, const SplitSearch& b) {
        return a.bound.length < b.bound.length;
      });
      double best_length = std::numeric_limits<double>::infinity();
      for (const auto& s : searches) {
        if (s.bound.length >= best_length) break;
        auto cycle = split_walk(c, len, s, best_length);
        if (cycle.empty()) continue;
        loops.push_back({cycle, o.weight});
        try {
          cut_view(c, genus, loops, true);
          best_length = loop_length(mesh, cycle);
          best = std::move(cycle);
        } catch (const Error&) {
        }
        loops.pop_back();
      }
      if (!best.empty()) overlapped = true;
    }
    if (best.empty()) {
      // Name the loops of the piece that is left, and those glued together among them.
      std::string which;
      if (piece >= 0) {
        const PieceView pv = piece_view(c, cut, piece, 0);  // every spacing was tried
        const int g = static_cast<int>(std::max_element(pv.weight.begin(), pv.weight.end()) - pv.weight.begin());
        std::set<int> piece_loops, glued;
        const auto& bnd = cut.pieces[piece].boundaries;
        for (size_t j = 0; j < bnd.size(); ++j) {
          piece_loops.insert(bnd[j].first);
          if (pv.weight[g] >= 3 && pv.group_of_boundary[j] == g) glued.insert(bnd[j].first);
        }
        auto list = [](const std::set<int>& s) {
          std::string out;
          for (int i : s) out += (out.empty() ? "" : ", ") + std::to_string(i);
          return out;
        };
        which = ": no splitting loop fits between loops " + list(piece_loops);
        if (!glued.empty()) which += " (loops " + list(glued) + " lie too close together for a loop to pass between them)";
      }
      const std::string reason =
          "found only " + std::to_string(loops.size()) + " of " + std::to_string(3 * genus - 3) + " pants loops" + which;
      throw PantsStuck(reason + "; give loops by hand", reason, std::move(loops));
    }
    loops.push_back({std::move(best), o.weight});
  }
  return loops;
}

// Handle loops, then splits.  Where the shortest handles crowd (rings touching, so that some
// piece is left with no split), again from spaced handles, keeping room for the splits.  If both
// attempts get stuck, the one that found more loops counts: with `shortfall`, its loops are
// returned and the reason is stored there; without, its error is thrown.
std::vector<Loop> pants_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o,
                              std::string* shortfall) {
  auto handles = handle_loops(mesh, c, genus, o);
  if (genus == 1) return handles;
  auto found = [](const TopologyError& e) {
    const auto* stuck = dynamic_cast<const PantsStuck*>(&e);
    return stuck ? static_cast<int>(stuck->loops.size()) : 0;
  };
  auto give_up = [&](const TopologyError& e) -> std::vector<Loop> {
    const auto* stuck = dynamic_cast<const PantsStuck*>(&e);
    if (!stuck || !shortfall) throw TopologyError(e.what());
    *shortfall = stuck->reason + "; continuing with those " + std::to_string(stuck->loops.size()) +
                 " (add the others by hand for a full system)";
    return stuck->loops;
  };
  try {
    return split_to_pants(mesh, c, genus, o, std::move(handles), false);
  } catch (const TopologyError& first) {
    auto spaced = spaced_handle_loops(mesh, c, genus, o);
    if (static_cast<int>(spaced.size()) < genus) return give_up(first);
    try {
      return split_to_pants(mesh, c, genus, o, std::move(spaced), true);
    } catch (const TopologyError& second) {
      return give_up(found(second) > found(first) ? second : first);
    }
  }
}

AutoLoops find_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o, bool partial) {
  if (genus < 1) throw TopologyError("automatic loops need genus >= 1");
  AutoLoops out;
  switch (o.mode) {
    case AutoLoopMode::Handles: out.loops = handle_loops(mesh, c, genus, o); break;
    case AutoLoopMode::Tunnels: out.loops = tunnel_loops(mesh, c, genus, o); break;
    case AutoLoopMode::Pants: out.loops = pants_loops(mesh, c, genus, o, partial ? &out.shortfall : nullptr); break;
  }
  return out;
}

}  // namespace

std::vector<Loop> automatic_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  return find_loops(mesh, c, genus, o, false).loops;
}

AutoLoops automatic_loops_or_fewer(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& o) {
  return find_loops(mesh, c, genus, o, true);
}

AutoLoopMode parse_auto_loop_mode(const std::string& name) {
  if (name == "handles") return AutoLoopMode::Handles;
  if (name == "tunnels") return AutoLoopMode::Tunnels;
  if (name == "pants") return AutoLoopMode::Pants;
  throw InvalidInput("loop mode must be handles, tunnels or pants, got '" + name + "'");
}

const char* auto_loop_mode_name(AutoLoopMode mode) {
  switch (mode) {
    case AutoLoopMode::Handles: return "handles";
    case AutoLoopMode::Tunnels: return "tunnels";
    case AutoLoopMode::Pants: return "pants";
  }
  return "?";
}

}  // namespace hqd

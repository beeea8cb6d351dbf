#include "hqd/natural_coords.h"

#include "hqd/errors.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <string>
#include <tuple>

namespace hqd {
namespace {

using Vec3 = OpenMesh::Vec3d;
using Uv = std::array<double, 2>;

std::string str(int i) { return std::to_string(i); }

Vec3 point(const TriMesh& m, int v) { return m.point(OpenMesh::VertexHandle(v)); }

int corner_of(const Connectivity& c, int f, int v) {
  for (int i = 0; i < 3; ++i)
    if (c.face_vertices[f][i] == v) return i;
  return -1;
}

// The face holding the half-edge a -> b (counter-clockwise corner order), and the other one.
std::pair<int, int> left_right(const Connectivity& c, int e, int a, int b) {
  for (int s = 0; s < 2; ++s) {
    const int f = c.edge_faces[e][s];
    const int i = corner_of(c, f, a);
    if (i >= 0 && c.face_vertices[f][(i + 1) % 3] == b) return {f, c.edge_faces[e][1 - s]};
  }
  throw SolverError("edge " + str(e) + " has no face holding the half-edge " + str(a) + " -> " + str(b));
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

// Tripod values x_i = (F_ij + F_ik - F_jk) / 2 per corner of face f (face_edges[f][i] is opposite i).
std::array<double, 3> tripod_values(const Connectivity& c, const std::vector<double>& F, int f) {
  const auto& e = c.face_edges[f];
  std::array<double, 3> x{};
  for (int i = 0; i < 3; ++i) x[i] = 0.5 * (F[e[(i + 1) % 3]] + F[e[(i + 2) % 3]] - F[e[i]]);
  return x;
}

// ---------------------------------------------------------------------------------------------
// Stage 1: the working mesh (zero faces split at their tripod vertex).

struct Working {
  TriMesh mesh;
  Connectivity conn;
  std::vector<double> F;          // #E_w
  std::vector<char> is_zero;      // #V_w
  std::vector<int> anchor;        // #V_w: for a tripod vertex p its anchor m, else -1
  std::vector<char> blocked;      // #E_w: tripod edges p - x with x != anchor (never cut)
  std::vector<int> face_origin;   // #F_w -> input face
  std::vector<int> tripod_of_face;  // #F_in: tripod vertex of a split face, else -1
  int n_edges_in = 0;
};

Working build_working(const TriMesh& mesh, const Connectivity& conn, const std::vector<double>& F,
                      std::vector<ZeroPoint>& zeros) {
  Working w;
  w.mesh = mesh;
  w.n_edges_in = conn.n_edges;
  w.tripod_of_face.assign(conn.n_faces, -1);
  for (auto& z : zeros) {
    if (!z.in_face) continue;
    const auto P = Vec3(z.position[0], z.position[1], z.position[2]);
    const auto vh = w.mesh.add_vertex(P);
    w.mesh.split(OpenMesh::FaceHandle(z.face), vh);
    w.tripod_of_face[z.face] = vh.idx();
  }
  w.conn = build_connectivity(w.mesh);
  const Connectivity& c = w.conn;
  // Input edges keep their indices under face splits; check it rather than assume it.
  for (int e = 0; e < conn.n_edges; ++e)
    if (c.edge_vertices[e] != conn.edge_vertices[e])
      throw SolverError("working mesh: input edge " + str(e) + " changed its index");
  w.F.assign(c.n_edges, 0.0);
  std::copy(F.begin(), F.end(), w.F.begin());
  w.is_zero.assign(c.n_vertices, 0);
  w.anchor.assign(c.n_vertices, -1);
  w.blocked.assign(c.n_edges, 0);
  w.face_origin.resize(c.n_faces);
  for (int f = 0; f < c.n_faces; ++f) w.face_origin[f] = f < conn.n_faces ? f : -1;
  for (const auto& z : zeros) {
    if (!z.in_face) {
      w.is_zero[z.vertex] = 1;
      continue;
    }
    const int p = w.tripod_of_face[z.face];
    w.is_zero[p] = 1;
    w.anchor[p] = z.vertex;
    for (int k = c.star_begin[p]; k < c.star_begin[p + 1]; ++k) {
      const int x = c.star_nbr[k], i = corner_of(conn, z.face, x);
      if (i < 0) throw SolverError("working mesh: tripod vertex of face " + str(z.face) + " is not inside it");
      w.F[c.star_spoke[k]] = z.tripod[i];
      w.blocked[c.star_spoke[k]] = x != z.vertex;
      w.face_origin[c.star_face[k]] = z.face;
    }
  }
  for (int f = 0; f < c.n_faces; ++f)
    if (w.face_origin[f] < 0) throw SolverError("working mesh: face " + str(f) + " has no input face");
  return w;
}

// ---------------------------------------------------------------------------------------------
// Stage 2: the cut graph (tree-cotree, pruned, every zero kept).

std::vector<char> cut_graph(const Working& w) {
  const Connectivity& c = w.conn;
  const TriMesh& m = w.mesh;
  std::vector<double> len(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) len[e] = (point(m, c.edge_vertices[e][0]) - point(m, c.edge_vertices[e][1])).norm();

  int root = 0;
  for (int v = 0; v < c.n_vertices; ++v)
    if (w.is_zero[v]) {
      root = v;
      break;
    }
  // Shortest-path tree T.  Blocked tripod edges are not used, so each tripod vertex joins the
  // tree (and later the cut) through its anchor only.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(c.n_vertices, inf);
  std::vector<int> parent_edge(c.n_vertices, -1);
  std::vector<char> in_tree(c.n_edges, 0);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  dist[root] = 0.0;
  pq.push({0.0, root});
  while (!pq.empty()) {
    const auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[v]) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int e = c.star_spoke[k], x = c.star_nbr[k];
      if (w.blocked[e]) continue;
      const double nd = d + len[e];
      if (nd < dist[x]) {
        dist[x] = nd;
        parent_edge[x] = e;
        pq.push({nd, x});
      }
    }
  }
  for (int v = 0; v < c.n_vertices; ++v) {
    if (v != root && parent_edge[v] < 0) throw SolverError("cut graph: vertex " + str(v) + " is unreachable");
    if (parent_edge[v] >= 0) in_tree[parent_edge[v]] = 1;
  }
  // Dual spanning tree C of the other edges: blocked edges first (they must never be cut), then
  // by decreasing length of the loop each closes, so the left-over edges close short loops.
  DisjointSets ds(c.n_faces);
  std::vector<char> in_cotree(c.n_edges, 0);
  std::vector<std::pair<double, int>> order;
  for (int e = 0; e < c.n_edges; ++e) {
    if (in_tree[e]) continue;
    if (w.blocked[e]) {
      if (!ds.unite(c.edge_faces[e][0], c.edge_faces[e][1])) throw SolverError("cut graph: tripod edges close a dual cycle");
      in_cotree[e] = 1;
      continue;
    }
    order.push_back({dist[c.edge_vertices[e][0]] + dist[c.edge_vertices[e][1]] + len[e], e});
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  for (const auto& [wt, e] : order)
    if (ds.unite(c.edge_faces[e][0], c.edge_faces[e][1])) in_cotree[e] = 1;

  std::vector<char> cut(c.n_edges, 0);
  std::vector<int> degree(c.n_vertices, 0);
  for (int e = 0; e < c.n_edges; ++e)
    if (!in_cotree[e]) {
      cut[e] = 1;
      ++degree[c.edge_vertices[e][0]];
      ++degree[c.edge_vertices[e][1]];
    }
  // Prune degree-1 vertices repeatedly, but never a zero: the cut keeps a path to every zero.
  std::vector<int> stack;
  for (int v = 0; v < c.n_vertices; ++v)
    if (degree[v] == 1 && !w.is_zero[v]) stack.push_back(v);
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (degree[v] != 1) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
      const int e = c.star_spoke[k];
      if (!cut[e]) continue;
      cut[e] = 0;
      --degree[v];
      const int x = c.star_nbr[k];
      if (--degree[x] == 1 && !w.is_zero[x]) stack.push_back(x);
      break;
    }
  }
  return cut;
}

// ---------------------------------------------------------------------------------------------
// The cut disk: one disk vertex per wedge (run of faces between consecutive cut spokes).

struct Disk {
  std::vector<std::array<int, 3>> corner;  // #F_w x 3 disk vertex of each corner
  std::vector<int> vertex_of;              // disk vertex -> working vertex
  int n = 0;
};

Disk build_disk(const Connectivity& c, const std::vector<char>& cut) {
  Disk d;
  d.corner.assign(c.n_faces, {-1, -1, -1});
  for (int v = 0; v < c.n_vertices; ++v) {
    const int b = c.star_begin[v], n = c.valence(v);
    int first_cut = -1;
    for (int k = 0; k < n; ++k)
      if (cut[c.star_spoke[b + k]]) {
        first_cut = k;
        break;
      }
    const int start = first_cut < 0 ? 0 : first_cut;
    int id = d.n++;
    d.vertex_of.push_back(v);
    for (int j = 0; j < n; ++j) {
      const int k = (start + j) % n;
      if (j > 0 && cut[c.star_spoke[b + k]]) {
        id = d.n++;
        d.vertex_of.push_back(v);
      }
      const int f = c.star_face[b + k];
      d.corner[f][corner_of(c, f, v)] = id;
    }
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Stage 3: u by integration across non-cut edges.

struct UIntegration {
  std::vector<double> u;  // per disk vertex
  int ambiguous = 0;      // faces whose side had to be chosen arbitrarily
};

UIntegration integrate_u(const Working& w, const Disk& disk, const std::vector<char>& cut, double gap) {
  const Connectivity& c = w.conn;
  UIntegration r;
  r.u.assign(disk.n, 0.0);
  std::vector<char> known(disk.n, 0), done(c.n_faces, 0);
  auto set = [&](int d, double x) {
    if (!known[d]) {
      r.u[d] = x;
      known[d] = 1;
    }
  };
  // Face f entered from face g (or -1); returns false if the side of the new vertex is
  // undecided (a zero-valued shared edge next to a face that is level too).
  auto solve = [&](int f, int g, bool force) -> bool {
    const auto& dv = disk.corner[f];
    const auto& fe = c.face_edges[f];
    int unknown = -1, n_known = 0;
    for (int i = 0; i < 3; ++i) {
      if (known[dv[i]]) ++n_known;
      else unknown = i;
    }
    if (n_known == 3) return true;
    if (n_known < 2) throw SolverError("u integration: face " + str(f) + " entered with fewer than two known corners");
    const int ia = (unknown + 1) % 3, ib = (unknown + 2) % 3;
    const double ua = r.u[dv[ia]], ub = r.u[dv[ib]];
    const double Fa = w.F[fe[ib]], Fb = w.F[fe[ia]];  // F(a, c) is opposite b, F(b, c) opposite a
    struct Cand {
      double mismatch, value;
    };
    std::array<Cand, 4> cand{};
    int n = 0;
    for (int s1 = -1; s1 <= 1; s1 += 2)
      for (int s2 = -1; s2 <= 1; s2 += 2) {
        const double ca = ua + s1 * Fa, cb = ub + s2 * Fb;
        cand[n++] = {std::abs(ca - cb), 0.5 * (ca + cb)};
      }
    std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) { return x.mismatch < y.mismatch; });
    // A closed triangle (the tight corner between the other two) matches one candidate; two
    // distinct near-ties only happen when u_a = u_b (a zero-valued shared edge).
    if (cand[1].mismatch - cand[0].mismatch > gap || std::abs(cand[1].value - cand[0].value) <= gap) {
      set(dv[unknown], cand[0].value);
      return true;
    }
    const double mid = 0.5 * (ua + ub);
    double side = 0.0;  // u(c1) - u on the shared edge, c1 the far vertex of the previous face
    if (g >= 0) {
      for (int i = 0; i < 3; ++i) {
        const int dg = disk.corner[g][i];
        if (dg != dv[ia] && dg != dv[ib]) side = r.u[dg] - mid;
      }
    }
    if (std::abs(side) <= gap) {
      if (!force) return false;
      ++r.ambiguous;
      side = -1.0;
    }
    // The gradient of u keeps its direction across the edge: the far vertices lie on
    // opposite sides of the level u = u_a = u_b.
    const Cand& pick = (cand[0].value - mid) * side < 0.0 ? cand[0] : cand[1];
    set(dv[unknown], pick.value);
    return true;
  };

  // Seed: face 0, u = 0 at its first corner.
  {
    const auto& dv = disk.corner[0];
    set(dv[0], 0.0);
    set(dv[1], w.F[c.face_edges[0][2]]);
    solve(0, -1, true);
    done[0] = 1;
  }
  std::deque<std::pair<int, int>> queue;
  auto push_neighbours = [&](int f) {
    for (int i = 0; i < 3; ++i) {
      const int e = c.face_edges[f][i];
      if (cut[e]) continue;
      const int g = c.edge_faces[e][0] == f ? c.edge_faces[e][1] : c.edge_faces[e][0];
      if (!done[g]) queue.push_back({g, f});
    }
  };
  push_neighbours(0);
  std::vector<int> deferred;
  int n_done = 1;
  while (true) {
    while (!queue.empty()) {
      const auto [f, g] = queue.front();
      queue.pop_front();
      if (done[f]) continue;
      if (solve(f, g, false)) {
        done[f] = 1;
        ++n_done;
        push_neighbours(f);
      } else {
        deferred.push_back(f);
      }
    }
    if (n_done == c.n_faces) break;
    // Retry deferred faces from every finished neighbour; force one if nothing moves.
    bool progress = false;
    for (int f : deferred) {
      if (done[f]) continue;
      for (int i = 0; i < 3 && !done[f]; ++i) {
        const int e = c.face_edges[f][i];
        if (cut[e]) continue;
        const int g = c.edge_faces[e][0] == f ? c.edge_faces[e][1] : c.edge_faces[e][0];
        if (done[g] && solve(f, g, false)) {
          done[f] = 1;
          ++n_done;
          progress = true;
          push_neighbours(f);
        }
      }
    }
    if (!progress) {
      int forced = -1;
      for (int f : deferred)
        if (!done[f]) {
          forced = f;
          break;
        }
      if (forced < 0) throw SolverError("u integration: the cut disk is not connected");
      for (int i = 0; i < 3; ++i) {
        const int e = c.face_edges[forced][i];
        const int g = c.edge_faces[e][0] == forced ? c.edge_faces[e][1] : c.edge_faces[e][0];
        if (!cut[e] && done[g]) {
          solve(forced, g, true);
          break;
        }
      }
      done[forced] = 1;
      ++n_done;
      push_neighbours(forced);
    }
    deferred.erase(std::remove_if(deferred.begin(), deferred.end(), [&](int f) { return done[f] != 0; }), deferred.end());
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Cut arcs and their transitions.

struct Pair {
  int left, right;  // disk vertices: value(right) = s * value(left) + c_arc
};
struct Arc {
  std::vector<int> vertices, edges;  // working
  std::vector<std::pair<int, int>> faces;  // (left, right) working face per edge
  std::vector<Pair> pairs;
  int sign = 1;
  double cu = 0.0, cv = 0.0;
};

std::vector<Arc> trace_arcs(const Working& w, const Disk& disk, const std::vector<char>& cut) {
  const Connectivity& c = w.conn;
  std::vector<int> degree(c.n_vertices, 0);
  for (int e = 0; e < c.n_edges; ++e)
    if (cut[e]) ++degree[c.edge_vertices[e][0]], ++degree[c.edge_vertices[e][1]];
  auto is_node = [&](int v) { return degree[v] > 0 && (degree[v] != 2 || w.is_zero[v]); };
  std::vector<char> used(c.n_edges, 0);
  std::vector<Arc> arcs;
  auto walk = [&](int start, int k0) {
    Arc a;
    a.vertices.push_back(start);
    int v = start, k = k0;
    while (true) {
      const int e = c.star_spoke[k], x = c.star_nbr[k];
      used[e] = 1;
      a.edges.push_back(e);
      a.vertices.push_back(x);
      if (is_node(x) || x == start) break;
      int next = -1;
      for (int j = c.star_begin[x]; j < c.star_begin[x + 1]; ++j)
        if (cut[c.star_spoke[j]] && !used[c.star_spoke[j]]) {
          next = j;
          break;
        }
      if (next < 0) break;
      v = x, k = next;
    }
    (void)v;
    for (size_t i = 0; i < a.edges.size(); ++i) {
      const int p = a.vertices[i], q = a.vertices[i + 1];
      const auto [fl, fr] = left_right(c, a.edges[i], p, q);
      a.faces.push_back({fl, fr});
      for (int x : {p, q}) a.pairs.push_back({disk.corner[fl][corner_of(c, fl, x)], disk.corner[fr][corner_of(c, fr, x)]});
    }
    arcs.push_back(std::move(a));
  };
  for (int v = 0; v < c.n_vertices; ++v) {
    if (!is_node(v)) continue;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k)
      if (cut[c.star_spoke[k]] && !used[c.star_spoke[k]]) walk(v, k);
  }
  // Cycles without a node (not expected for genus >= 1, where the cut has branch vertices).
  for (int e = 0; e < c.n_edges; ++e)
    if (cut[e] && !used[e]) {
      const int v = c.edge_vertices[e][0];
      for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k)
        if (c.star_spoke[k] == e) walk(v, k);
    }
  return arcs;
}

// Sign and offset of u's transition on each arc; returns the largest deviation along an arc.
double u_transitions(const Working& w, const Disk& disk, const std::vector<double>& u, std::vector<Arc>& arcs, double gap) {
  const Connectivity& c = w.conn;
  double worst = 0.0;
  for (size_t ai = 0; ai < arcs.size(); ++ai) {
    Arc& a = arcs[ai];
    double best_weight = -1.0, vote = 0.0, disagree = 0.0;
    std::vector<std::pair<double, int>> votes;
    for (size_t i = 0; i < a.edges.size(); ++i) {
      const auto [fl, fr] = a.faces[i];
      const Pair& pa = a.pairs[2 * i];
      const Pair& pb = a.pairs[2 * i + 1];
      const double dl = u[pb.left] - u[pa.left], dr = u[pb.right] - u[pa.right];
      double weight = std::min(std::abs(dl), std::abs(dr));
      int s = dl * dr >= 0.0 ? 1 : -1;
      if (weight <= gap) {
        // Zero-valued seam edge: compare the far vertices; a continuous gradient puts them on
        // opposite sides of the edge's level, so equal sides mean the transition flips u.
        auto far = [&](int f, int pv) {
          for (int j = 0; j < 3; ++j) {
            const int d = disk.corner[f][j];
            if (d != a.pairs[2 * i].left && d != a.pairs[2 * i].right && d != a.pairs[2 * i + 1].left &&
                d != a.pairs[2 * i + 1].right)
              return u[d] - u[pv];
          }
          return 0.0;
        };
        const double yl = far(fl, pa.left), yr = far(fr, pa.right);
        weight = std::min(std::abs(yl), std::abs(yr));
        s = yl * yr <= 0.0 ? 1 : -1;
      }
      votes.push_back({weight, s});
      if (weight > best_weight) best_weight = weight, vote = s;
    }
    if (!(best_weight > gap)) throw SolverError("seam arc " + str(static_cast<int>(ai)) + ": u is level on both sides; its sign is undetermined");
    for (const auto& [wt, s] : votes)
      if (s != vote) disagree = std::max(disagree, wt);
    if (disagree > 1e3 * gap)
      throw SolverError("seam arc " + str(static_cast<int>(ai)) + ": the sign of u's transition changes along the arc");
    a.sign = static_cast<int>(vote);
    double sum = 0.0;
    for (const Pair& p : a.pairs) sum += u[p.right] - a.sign * u[p.left];
    a.cu = sum / static_cast<double>(a.pairs.size());
    for (const Pair& p : a.pairs) worst = std::max(worst, std::abs(u[p.right] - (a.sign * u[p.left] + a.cu)));
  }
  (void)c;
  return worst;
}

// ---------------------------------------------------------------------------------------------
// Stage 4: v, the least-squares conjugate with exact seam constraints.
//
// Every disk vertex is written v_d = sigma_d x_root(d) + sum_a k_da c_a by walking the graph of
// seam pairs (v_right = s v_left + c_a); pairs that close a cycle give residual equations,
// reduced exactly by Gaussian elimination on the few variables they involve.  The free
// variables y then parameterise every v that meets all the constraints: v = B y.

struct Expression {
  int root = -1;
  double sigma = 1.0;
  std::vector<std::pair<int, double>> arcs;  // (arc, coefficient), sorted by arc
};

Expression combine(const Expression& x, double s, int arc, double k) {
  Expression y;
  y.root = x.root;
  y.sigma = s * x.sigma;
  std::map<int, double> m;
  for (const auto& [a, co] : x.arcs) m[a] += s * co;
  if (k != 0.0) m[arc] += k;
  for (const auto& [a, co] : m)
    if (co != 0.0) y.arcs.push_back({a, co});
  return y;
}

std::vector<double> solve_v(const Working& w, const Disk& disk, const std::vector<double>& u, std::vector<Arc>& arcs) {
  const Connectivity& c = w.conn;
  const int nd = disk.n, na = static_cast<int>(arcs.size());
  struct Link {
    int to, arc;
    double s, k;  // v_to = s v_from + k c_arc
  };
  std::vector<std::vector<Link>> links(nd);
  for (int a = 0; a < na; ++a)
    for (const Pair& p : arcs[a].pairs) {
      const double s = arcs[a].sign;
      links[p.left].push_back({p.right, a, s, 1.0});
      if (p.left != p.right) links[p.right].push_back({p.left, a, s, -s});
      else links[p.right].push_back({p.left, a, s, -s});  // a leaf: v = s v + c, kept as a residual
    }
  std::vector<Expression> ex(nd);
  std::vector<char> seen(nd, 0);
  std::vector<int> component_size(nd, 0);
  // Residual equations over variables: roots (index = disk vertex) and arcs (nd + a).
  std::vector<std::map<int, double>> residuals;
  for (int r = 0; r < nd; ++r) {
    if (seen[r]) continue;
    seen[r] = 1;
    ex[r].root = r;
    std::vector<int> stack{r};
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      ++component_size[r];
      for (const Link& l : links[x]) {
        Expression y = combine(ex[x], l.s, l.arc, l.k);
        if (!seen[l.to]) {
          seen[l.to] = 1;
          ex[l.to] = std::move(y);
          stack.push_back(l.to);
          continue;
        }
        std::map<int, double> eq;
        const Expression& t = ex[l.to];
        eq[r] += t.sigma - y.sigma;
        for (const auto& [a, co] : t.arcs) eq[nd + a] += co;
        for (const auto& [a, co] : y.arcs) eq[nd + a] -= co;
        bool trivial = true;
        for (const auto& [var, co] : eq)
          if (std::abs(co) > 1e-9) trivial = false;
        if (!trivial) residuals.push_back(std::move(eq));
      }
    }
  }
  // Exact elimination of the residual system (small: one equation per cut node or so).
  std::vector<int> small_vars;
  for (const auto& eq : residuals)
    for (const auto& [var, co] : eq) small_vars.push_back(var);
  std::sort(small_vars.begin(), small_vars.end());
  small_vars.erase(std::unique(small_vars.begin(), small_vars.end()), small_vars.end());
  std::map<int, int> small_index;
  for (size_t i = 0; i < small_vars.size(); ++i) small_index[small_vars[i]] = static_cast<int>(i);
  const int R = static_cast<int>(residuals.size()), S = static_cast<int>(small_vars.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(R, S);
  for (int i = 0; i < R; ++i)
    for (const auto& [var, co] : residuals[i]) M(i, small_index[var]) += co;
  std::vector<int> pivot_col_of_row;
  {
    int row = 0;
    for (int col = 0; col < S && row < R; ++col) {
      int best = -1;
      double bv = 1e-9;
      for (int i = row; i < R; ++i)
        if (std::abs(M(i, col)) > bv) bv = std::abs(M(i, col)), best = i;
      if (best < 0) continue;
      M.row(row).swap(M.row(best));
      M.row(row) /= M(row, col);
      for (int i = 0; i < R; ++i)
        if (i != row && M(i, col) != 0.0) M.row(i) -= M(i, col) * M.row(row);
      pivot_col_of_row.push_back(col);
      ++row;
    }
  }
  // Variable map: every variable (root or arc) -> combination of free variables.
  const int nvar = nd + na;
  std::vector<int> pivot_row(nvar, -1);
  for (size_t i = 0; i < pivot_col_of_row.size(); ++i) pivot_row[small_vars[pivot_col_of_row[i]]] = static_cast<int>(i);
  std::vector<int> column(nvar, -1);
  int n_cols = 0;
  // Pin one interior vertex (its own component, so v there is just its root variable).
  int pinned = -1;
  for (int d = 0; d < nd && pinned < 0; ++d)
    if (ex[d].root == d && component_size[d] == 1 && pivot_row[d] < 0) pinned = d;
  for (int d = 0; d < nd && pinned < 0; ++d)
    if (ex[d].root == d && pivot_row[d] < 0) pinned = d;
  for (int var = 0; var < nvar; ++var) {
    const bool is_root = var < nd ? ex[var].root == var : true;
    if (!is_root || pivot_row[var] >= 0 || var == pinned) continue;
    column[var] = n_cols++;
  }
  auto expand = [&](int var, double co, std::map<int, double>& out) {
    if (pivot_row[var] < 0) {
      if (column[var] >= 0) out[column[var]] += co;
      return;
    }
    const int i = pivot_row[var];
    for (int j = 0; j < S; ++j) {
      if (j == pivot_col_of_row[i] || M(i, j) == 0.0) continue;
      const int fv = small_vars[j];
      if (pivot_row[fv] >= 0) throw SolverError("v constraints: elimination left a pivot on the right-hand side");
      if (column[fv] >= 0) out[column[fv]] -= co * M(i, j);
    }
  };
  std::vector<Eigen::Triplet<double>> bt;
  for (int d = 0; d < nd; ++d) {
    std::map<int, double> row;
    expand(ex[d].root, ex[d].sigma, row);
    for (const auto& [a, co] : ex[d].arcs) expand(nd + a, co, row);
    for (const auto& [col, co] : row)
      if (co != 0.0) bt.emplace_back(d, col, co);
  }
  Eigen::SparseMatrix<double> B(nd, n_cols);
  B.setFromTriplets(bt.begin(), bt.end());

  // Energy sum_t area_t |grad v - J grad u|^2 = v^T L v - 2 b^T v + const.
  std::vector<Eigen::Triplet<double>> lt;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nd);
  for (int f = 0; f < c.n_faces; ++f) {
    const auto& fv = c.face_vertices[f];
    const Vec3 x[3] = {point(w.mesh, fv[0]), point(w.mesh, fv[1]), point(w.mesh, fv[2])};
    Vec3 n = OpenMesh::cross(x[1] - x[0], x[2] - x[0]);
    const double area2 = n.norm();
    if (!(area2 > 0.0)) throw SolverError("v solve: working face " + str(f) + " is degenerate");
    n /= area2;
    Vec3 grad[3], gu(0, 0, 0);
    for (int i = 0; i < 3; ++i) {
      grad[i] = OpenMesh::cross(n, x[(i + 2) % 3] - x[(i + 1) % 3]) / area2;
      gu += grad[i] * u[disk.corner[f][i]];
    }
    const Vec3 target = OpenMesh::cross(n, gu);
    const double area = 0.5 * area2;
    for (int i = 0; i < 3; ++i) {
      const int di = disk.corner[f][i];
      b[di] += area * OpenMesh::dot(grad[i], target);
      for (int j = 0; j < 3; ++j) lt.emplace_back(di, disk.corner[f][j], area * OpenMesh::dot(grad[i], grad[j]));
    }
  }
  Eigen::SparseMatrix<double> L(nd, nd);
  L.setFromTriplets(lt.begin(), lt.end());
  const Eigen::SparseMatrix<double> Bt = B.transpose();
  const Eigen::SparseMatrix<double> A = Bt * L * B;
  const Eigen::VectorXd rhs = Bt * b;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw SolverError("v solve: factorisation failed");
  const Eigen::VectorXd y = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !y.allFinite()) throw SolverError("v solve: the solution is not finite");
  const Eigen::VectorXd v = B * y;
  // The arc offsets, read off the same parameterisation.
  for (int a = 0; a < na; ++a) {
    std::map<int, double> row;
    expand(nd + a, 1.0, row);
    double cv = 0.0;
    for (const auto& [col, co] : row) cv += co * y[col];
    arcs[a].cv = cv;
  }
  return std::vector<double>(v.data(), v.data() + nd);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

CutCheck check_cut(const Connectivity& conn, const std::vector<char>& cut) {
  if (static_cast<int>(cut.size()) != conn.n_edges)
    throw InvalidInput("check_cut: " + str(static_cast<int>(cut.size())) + " flags for " + str(conn.n_edges) + " edges");
  CutCheck r;
  long long vertices = 0, edges = conn.n_edges;
  std::vector<int> degree(conn.n_vertices, 0);
  for (int e = 0; e < conn.n_edges; ++e)
    if (cut[e]) ++edges, ++degree[conn.edge_vertices[e][0]], ++degree[conn.edge_vertices[e][1]];
  for (int v = 0; v < conn.n_vertices; ++v) vertices += std::max(1, degree[v]);
  r.euler_characteristic = static_cast<int>(vertices - edges + conn.n_faces);
  DisjointSets ds(conn.n_faces);
  int comps = conn.n_faces;
  for (int e = 0; e < conn.n_edges; ++e)
    if (!cut[e] && ds.unite(conn.edge_faces[e][0], conn.edge_faces[e][1])) --comps;
  r.components = comps;
  return r;
}

UvMetrics uv_metrics(const TriMesh& mesh, const Connectivity& conn,
                     const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, const std::vector<SeamArc>& arcs) {
  if (static_cast<int>(corner_uv.size()) != conn.n_faces || static_cast<int>(mesh.n_faces()) != conn.n_faces)
    throw InvalidInput("uv_metrics: " + str(static_cast<int>(corner_uv.size())) + " UV faces for " + str(conn.n_faces) + " faces");
  UvMetrics m;
  const int nf = conn.n_faces;
  std::vector<double> K(nf), det(nf), area3(nf), areauv(nf);
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  int positive = 0, negative = 0;
  for (int f = 0; f < nf; ++f) {
    const auto& fv = conn.face_vertices[f];
    const auto& q = corner_uv[f];
    for (const auto& z : q) {
      if (!std::isfinite(z[0]) || !std::isfinite(z[1])) throw SolverError("uv_metrics: face " + str(f) + " has a non-finite UV");
      umin = std::min(umin, z[0]), umax = std::max(umax, z[0]), vmin = std::min(vmin, z[1]), vmax = std::max(vmax, z[1]);
    }
    const Vec3 x0 = point(mesh, fv[0]), e1 = point(mesh, fv[1]) - x0, e2 = point(mesh, fv[2]) - x0;
    const double l1 = e1.norm();
    const Vec3 n = OpenMesh::cross(e1, e2);
    const double a2 = n.norm();
    if (!(a2 > 0.0) || !(l1 > 0.0)) throw InvalidInput("uv_metrics: face " + str(f) + " is degenerate in 3D");
    // The triangle in its own plane: p1 = (l1, 0), p2 = (px, py), py > 0.
    const Vec3 t1 = e1 / l1, t2 = OpenMesh::cross(n / a2, t1);
    const double px = OpenMesh::dot(e2, t1), py = OpenMesh::dot(e2, t2);
    const double q1u = q[1][0] - q[0][0], q1v = q[1][1] - q[0][1], q2u = q[2][0] - q[0][0], q2v = q[2][1] - q[0][1];
    // J = [q1 q2] [p1 p2]^-1, [p1 p2]^-1 = [[1/l1, -px/(l1 py)], [0, 1/py]].
    const double a = q1u / l1, bb = (q2u - q1u * px / l1) / py;
    const double cc = q1v / l1, d = (q2v - q1v * px / l1) / py;
    const double dt = a * d - bb * cc, E = a * a + bb * bb + cc * cc + d * d;
    const double sum = std::sqrt(E + 2.0 * std::abs(dt)), diff = std::sqrt(std::max(0.0, E - 2.0 * std::abs(dt)));
    if (!(sum - diff > 0.0) || dt == 0.0) throw SolverError("uv_metrics: face " + str(f) + " is degenerate in UV");
    K[f] = (sum + diff) / (sum - diff);
    det[f] = dt;
    area3[f] = 0.5 * a2;
    areauv[f] = 0.5 * std::abs(q1u * q2v - q1v * q2u);
    (dt > 0.0 ? positive : negative)++;
  }
  m.flipped_faces = std::min(positive, negative);
  double wsum = 0.0, asum3 = 0.0, asumuv = 0.0;
  for (int f = 0; f < nf; ++f) {
    wsum += area3[f] * K[f];
    asum3 += area3[f];
    asumuv += areauv[f];
    m.qc_max = std::max(m.qc_max, K[f]);
  }
  m.qc_mean = wsum / asum3;
  std::vector<double> sorted = K;
  std::sort(sorted.begin(), sorted.end());
  const int rank = std::max(1, static_cast<int>(std::ceil(0.95 * nf)));
  m.qc_p95 = sorted[rank - 1];
  double mean = 0.0, sq = 0.0;
  for (int f = 0; f < nf; ++f) {
    const double lr = std::log((areauv[f] / asumuv) / (area3[f] / asum3));
    mean += lr;
    sq += lr * lr;
  }
  mean /= nf;
  m.area_distortion = std::sqrt(std::max(0.0, sq / nf - mean * mean));

  const double diag = std::hypot(umax - umin, vmax - vmin);
  if (!(diag > 0.0)) throw SolverError("uv_metrics: the UV bounding box is empty");
  for (const SeamArc& arc : arcs) {
    if (arc.vertices.size() != arc.edges.size() + 1) throw InvalidInput("uv_metrics: seam arc vertices and edges do not match");
    for (size_t i = 0; i < arc.edges.size(); ++i) {
      ++m.seam_edges;
      const int a = arc.vertices[i], b = arc.vertices[i + 1];
      const auto [fl, fr] = left_right(conn, arc.edges[i], a, b);
      const auto& zl = corner_uv[fl];
      const auto& zr = corner_uv[fr];
      const Uv la = zl[corner_of(conn, fl, a)], lb = zl[corner_of(conn, fl, b)];
      const Uv ra = zr[corner_of(conn, fr, a)], rb = zr[corner_of(conn, fr, b)];
      const double len_l = std::hypot(lb[0] - la[0], lb[1] - la[1]), len_r = std::hypot(rb[0] - ra[0], rb[1] - ra[1]);
      if (std::max(len_l, len_r) > 0.0) {
        if (!(std::min(len_l, len_r) > 0.0)) throw SolverError("uv_metrics: seam edge " + str(arc.edges[i]) + " has zero UV length on one side");
        m.seam_length_ratio_max = std::max(m.seam_length_ratio_max, std::max(len_l, len_r) / std::min(len_l, len_r));
      }
      for (const auto& [l, r] : {std::make_pair(la, ra), std::make_pair(lb, rb)}) {
        const double eu = r[0] - (arc.sign * l[0] + arc.offset[0]), ev = r[1] - (arc.sign * l[1] + arc.offset[1]);
        m.seam_transition_error_max = std::max(m.seam_transition_error_max, std::hypot(eu, ev) / diag);
      }
    }
  }
  return m;
}

NaturalCoordsResult natural_coordinates(const TriMesh& mesh, const Connectivity& conn, const std::vector<double>& F,
                                        const std::vector<Singularity>& zeros, double tau,
                                        const NaturalCoordsOptions& opts) {
  // ---- validation -----------------------------------------------------------------------
  if (opts.v_method == VMethod::Dual) throw InvalidInput("v method dual is not implemented yet");
  if (static_cast<int>(mesh.n_vertices()) != conn.n_vertices || static_cast<int>(mesh.n_faces()) != conn.n_faces ||
      static_cast<int>(mesh.n_edges()) != conn.n_edges)
    throw InvalidInput("natural_coordinates: the connectivity does not describe the mesh");
  if (static_cast<int>(F.size()) != conn.n_edges)
    throw InvalidInput("natural_coordinates: " + str(static_cast<int>(F.size())) + " foliation values for " + str(conn.n_edges) + " edges");
  if (!std::isfinite(tau) || tau < 0.0) throw InvalidInput("natural_coordinates: tolerance tau must be finite and >= 0");
  if (!(opts.consistency_tolerance > 0.0)) throw InvalidInput("natural_coordinates: consistency_tolerance must be > 0");
  double Fmax = 0.0;
  for (int e = 0; e < conn.n_edges; ++e) {
    if (!std::isfinite(F[e]) || F[e] < -tau) throw InvalidInput("foliation value of edge " + str(e) + " is negative or not finite");
    Fmax = std::max(Fmax, F[e]);
  }
  if (!(Fmax > 0.0)) throw InvalidInput("the foliation is zero on every edge");
  const Classification cls = classify(conn, F, tau);
  if (cls.invalid_faces > 0) throw InvalidInput("the foliation breaks a triangle inequality on " + str(cls.invalid_faces) + " faces");
  if (!cls.poles.empty())
    throw InvalidInput("the foliation has " + str(static_cast<int>(cls.poles.size())) + " poles (first: " +
                       (cls.poles[0].is_face ? "face " : "vertex ") + str(cls.poles[0].id) +
                       "); natural coordinates need a pole-free harmonic foliation");
  {
    auto key = [](const Singularity& s) { return std::make_tuple(s.is_face, s.id, s.index); };
    std::set<std::tuple<bool, int, int>> given, found;
    for (const auto& s : zeros) given.insert(key(s));
    for (const auto& s : cls.zeros) found.insert(key(s));
    if (given != found || given.size() != zeros.size())
      throw InvalidInput("the zeros given (" + str(static_cast<int>(zeros.size())) + ") are not the zeros of the foliation (" +
                         str(static_cast<int>(cls.zeros.size())) + " found with this tau)");
  }

  NaturalCoordsResult out;
  // ---- zeros and anchors ----------------------------------------------------------------
  out.zeros.resize(zeros.size());
  std::vector<char> anchored(conn.n_vertices, 0);
  for (size_t i = 0; i < zeros.size(); ++i) {
    ZeroPoint& z = out.zeros[i];
    z.index = zeros[i].index;
    z.in_face = zeros[i].is_face;
    if (z.in_face) continue;
    z.vertex = zeros[i].id;
    const Vec3 p = point(mesh, z.vertex);
    z.position = {p[0], p[1], p[2]};
    anchored[z.vertex] = 1;
  }
  for (size_t i = 0; i < zeros.size(); ++i) {
    ZeroPoint& z = out.zeros[i];
    if (!z.in_face) continue;
    z.face = zeros[i].id;
    z.tripod = tripod_values(conn, F, z.face);
    if (!(std::min({z.tripod[0], z.tripod[1], z.tripod[2]}) > 0.0))
      throw InvalidInput("zero face " + str(z.face) + " is degenerate (a tripod value is 0; all-zero face?)");
    // Gergonne rule: barycentric (1/x_i : 1/x_j : 1/x_k).
    const double s = 1.0 / z.tripod[0] + 1.0 / z.tripod[1] + 1.0 / z.tripod[2];
    Vec3 p(0, 0, 0);
    int best = -1;
    for (int k = 0; k < 3; ++k) {
      z.barycentric[k] = (1.0 / z.tripod[k]) / s;
      const int v = conn.face_vertices[z.face][k];
      p += point(mesh, v) * z.barycentric[k];
      if (!anchored[v] && (best < 0 || z.tripod[k] < z.tripod[best])) best = k;
    }
    if (best < 0) throw SolverError("zero face " + str(z.face) + ": every corner already anchors a zero");
    z.vertex = conn.face_vertices[z.face][best];
    anchored[z.vertex] = 1;
    z.position = {p[0], p[1], p[2]};
  }

  // ---- working mesh, cut, disk ----------------------------------------------------------
  const Working w = build_working(mesh, conn, F, out.zeros);
  const Connectivity& wc = w.conn;
  out.working_vertices = wc.n_vertices;
  out.working_faces = wc.n_faces;
  const std::vector<char> cut = cut_graph(w);
  {
    const CutCheck wcut = check_cut(wc, cut);
    if (!wcut.is_disk())
      throw SolverError("cut graph: the cut working mesh is not a disk (Euler characteristic " + str(wcut.euler_characteristic) +
                        ", " + str(wcut.components) + " components)");
    for (int v = 0; v < wc.n_vertices; ++v) {
      if (!w.is_zero[v]) continue;
      bool on = false;
      for (int k = wc.star_begin[v]; k < wc.star_begin[v + 1]; ++k) on = on || cut[wc.star_spoke[k]];
      if (!on) throw SolverError("cut graph: zero at working vertex " + str(v) + " is not on the cut");
    }
  }
  const Disk disk = build_disk(wc, cut);

  // ---- u ----------------------------------------------------------------------------------
  const double gap = 100.0 * tau + 1e-13 * Fmax;
  const double tol = opts.consistency_tolerance * Fmax;
  const UIntegration ui = integrate_u(w, disk, cut, gap);
  const std::vector<double>& u = ui.u;
  for (int f = 0; f < wc.n_faces; ++f)
    for (int i = 0; i < 3; ++i) {
      const int e = wc.face_edges[f][i];
      const double du = u[disk.corner[f][(i + 1) % 3]] - u[disk.corner[f][(i + 2) % 3]];
      out.u_integration_residual = std::max(out.u_integration_residual, std::abs(std::abs(du) - w.F[e]));
    }
  if (out.u_integration_residual > tol)
    throw SolverError("u integration is inconsistent: residual " + std::to_string(out.u_integration_residual / Fmax) +
                      " of max F" + (ui.ambiguous ? " (after " + str(ui.ambiguous) + " undecided faces)" : ""));
  out.u_integration_residual /= Fmax;

  std::vector<Arc> arcs = trace_arcs(w, disk, cut);
  out.u_transition_error = u_transitions(w, disk, u, arcs, gap);
  if (out.u_transition_error > tol)
    throw SolverError("u's seam transition is not constant along an arc: deviation " + std::to_string(out.u_transition_error / Fmax) + " of max F");
  out.u_transition_error /= Fmax;

  // ---- v ----------------------------------------------------------------------------------
  const std::vector<double> v = solve_v(w, disk, u, arcs);
  for (int d = 0; d < disk.n; ++d)
    if (!std::isfinite(u[d]) || !std::isfinite(v[d])) throw SolverError("natural coordinates are not finite");

  // ---- output on the input mesh -------------------------------------------------------------
  // Anchor corners take the zero's UV, carried chart to chart around the anchor.
  std::vector<Uv> z(disk.n);
  for (int d = 0; d < disk.n; ++d) z[d] = {u[d], v[d]};
  std::vector<int> arc_of_wedge_edge(wc.n_edges, -1);
  for (size_t a = 0; a < arcs.size(); ++a)
    for (int e : arcs[a].edges) arc_of_wedge_edge[e] = static_cast<int>(a);
  std::vector<char> has_anchor_value(disk.n, 0);
  std::vector<Uv> anchor_value(disk.n);
  double uv_scale = 0.0;
  {
    double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    for (const Uv& q : z)
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
    uv_scale = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  }
  for (auto& zp : out.zeros) {
    if (!zp.in_face) {
      const int f = wc.star_face[wc.star_begin[zp.vertex]];
      zp.uv = z[disk.corner[f][corner_of(wc, f, zp.vertex)]];
      continue;
    }
    const int p = w.tripod_of_face[zp.face], m = zp.vertex;
    const int fp = wc.star_face[wc.star_begin[p]];
    const Uv P = z[disk.corner[fp][corner_of(wc, fp, p)]];
    zp.uv = P;
    const int b = wc.star_begin[m], n = wc.valence(m);
    int k0 = -1;
    for (int k = 0; k < n; ++k)
      if (wc.star_nbr[b + k] == p) k0 = k;
    if (k0 < 0) throw SolverError("anchor " + str(m) + " is not next to its tripod vertex");
    Uv value = P;
    int prev = disk.corner[wc.star_face[b + k0]][corner_of(wc, wc.star_face[b + k0], m)];
    has_anchor_value[prev] = 1;
    anchor_value[prev] = value;
    for (int j = 1; j <= n; ++j) {
      const int k = (k0 + j) % n;
      const int f = wc.star_face[b + (j == n ? k0 : k)];
      const int d = disk.corner[f][corner_of(wc, f, m)];
      const int e = wc.star_spoke[b + k];
      if (d != prev) {
        // Crossing cut spoke e from chart `prev` to chart `d`: uv_d = s uv_prev + c exactly.
        const int a = arc_of_wedge_edge[e];
        if (a < 0) throw SolverError("anchor " + str(m) + ": cut spoke without an arc");
        const double s = arcs[a].sign;
        value = {z[d][0] + s * (value[0] - z[prev][0]), z[d][1] + s * (value[1] - z[prev][1])};
        if (j == n) {
          const double err = std::hypot(value[0] - P[0], value[1] - P[1]);
          if (err > 1e-6 * uv_scale) throw SolverError("anchor " + str(m) + ": transitions around it do not fix its zero");
          break;
        }
        has_anchor_value[d] = 1;
        anchor_value[d] = value;
        prev = d;
      }
      if (j == n) break;
    }
  }

  out.corner_uv.resize(conn.n_faces);
  for (int f = 0; f < conn.n_faces; ++f) {
    const int p = w.tripod_of_face[f];
    int anchor = -1, sub = f;
    if (p >= 0) {
      anchor = w.anchor[p];
      // The sub-triangle opposite the anchor holds the other two corners.
      for (int k = wc.star_begin[p]; k < wc.star_begin[p + 1]; ++k) {
        const int g = wc.star_face[k];
        if (corner_of(wc, g, anchor) < 0) sub = g;
      }
    }
    for (int i = 0; i < 3; ++i) {
      const int x = conn.face_vertices[f][i];
      if (x == anchor) {
        const int fp = wc.star_face[wc.star_begin[p]];
        out.corner_uv[f][i] = z[disk.corner[fp][corner_of(wc, fp, p)]];
        continue;
      }
      const int ci = corner_of(wc, sub, x);
      if (ci < 0) throw SolverError("output: input face " + str(f) + " has no working corner at vertex " + str(x));
      const int d = disk.corner[sub][ci];
      out.corner_uv[f][i] = has_anchor_value[d] ? anchor_value[d] : z[d];
      if (has_anchor_value[d])
        out.anchor_shift_max = std::max(out.anchor_shift_max, std::hypot(anchor_value[d][0] - z[d][0], anchor_value[d][1] - z[d][1]));
    }
  }
  out.anchor_shift_max /= uv_scale;

  // Seam: working cut edges that are input edges (the tripod edges p - m drop out).
  out.seam_arc_of_edge.assign(conn.n_edges, -1);
  for (const Arc& a : arcs) {
    SeamArc s;
    s.sign = a.sign;
    s.offset = {a.cu, a.cv};
    for (size_t i = 0; i < a.edges.size(); ++i) {
      if (a.edges[i] >= conn.n_edges) continue;  // p - m
      if (s.vertices.empty()) s.vertices.push_back(a.vertices[i]);
      else if (s.vertices.back() != a.vertices[i]) throw SolverError("seam arc is broken by a tripod edge inside it");
      s.edges.push_back(a.edges[i]);
      s.vertices.push_back(a.vertices[i + 1]);
    }
    if (s.edges.empty()) continue;
    for (int e : s.edges) out.seam_arc_of_edge[e] = static_cast<int>(out.seam_arcs.size());
    out.seam_arcs.push_back(std::move(s));
  }
  std::vector<char> seam(conn.n_edges, 0);
  for (int e = 0; e < conn.n_edges; ++e)
    if (out.seam_arc_of_edge[e] >= 0) {
      seam[e] = 1;
      out.seam_edges.push_back(e);
    }
  out.cut = check_cut(conn, seam);
  out.cut_euler_characteristic = out.cut.euler_characteristic;
  out.cut_connected = out.cut.components == 1;
  if (!out.cut.is_disk()) throw SolverError("the seam does not cut the input mesh into a disk");

  // ---- metrics, with the orientation that makes most faces positive -----------------------
  out.metrics = uv_metrics(mesh, conn, out.corner_uv, out.seam_arcs);
  {
    int negative = 0;
    for (int f = 0; f < conn.n_faces; ++f) {
      const auto& q = out.corner_uv[f];
      const double cr = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]);
      negative += cr < 0.0;
    }
    if (2 * negative > conn.n_faces) {
      for (auto& q : out.corner_uv)
        for (auto& c : q) c[1] = -c[1];
      for (auto& s : out.seam_arcs) s.offset[1] = -s.offset[1];
      for (auto& zp : out.zeros) zp.uv[1] = -zp.uv[1];
    }
  }
  return out;
}

}  // namespace hqd

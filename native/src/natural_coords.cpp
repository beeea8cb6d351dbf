#include "hqd/natural_coords.h"

#include "graph_search.h"

#include "hqd/errors.h"
#include "hqd/intrinsic.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include "metis_ordering.h"
#include "parallel_ldlt.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <string>
#include <tuple>

namespace hqd {

namespace {
#ifdef HQD_HAVE_METIS
// The v solve's system is a Laplacian of the cut mesh: nested dissection orders it with less
// fill than AMD (as for the diffusion's solves, fast_diffusion.cpp).
using CutLaplacianLdlt = detail::ParallelLdlt<detail::SerialMetisOrdering>;
#else
using CutLaplacianLdlt = detail::ParallelLdlt<Eigen::AMDOrdering<int>>;
#endif
}  // namespace
namespace {

using Uv = std::array<double, 2>;

std::string str(int i) { return std::to_string(i); }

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

// Tripod values x_i = (F_ij + F_ik - F_jk) / 2 per corner of face f (face_edges[f][i] is opposite i).
std::array<double, 3> tripod_values(const Connectivity& c, const std::vector<double>& F, int f) {
  const auto& e = c.face_edges[f];
  std::array<double, 3> x{};
  for (int i = 0; i < 3; ++i) x[i] = 0.5 * (F[e[(i + 1) % 3]] + F[e[(i + 2) % 3]] - F[e[i]]);
  return x;
}

// A face laid out in its own plane from its three edge lengths (law of cosines): corner 0 at the
// origin, corner 1 on the positive x axis, corner 2 above it, so the corners are counter-clockwise.
// On an embedded mesh this is the 3D triangle up to a rigid motion, which conformal quantities
// (gradients, areas, Jacobians up to a rotation) do not see.  area2 = twice the area, 0 if the
// lengths are degenerate (then the corners are not meaningful).
struct FlatFace {
  double p[3][2] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
  double area2 = 0.0;
};

FlatFace flat_face(const Connectivity& c, const std::vector<double>& len, int f) {
  const auto& fe = c.face_edges[f];
  const double a = len[fe[0]], b = len[fe[1]], l = len[fe[2]];  // |p1 p2|, |p0 p2|, |p0 p1|
  FlatFace t;
  if (!(l > 0.0)) return t;
  // Twice the area by Kahan's formula (sides sorted, stable for needles and caps).
  double s[3] = {a, b, l};
  std::sort(s, s + 3, std::greater<double>());
  const double q = (s[0] + (s[1] + s[2])) * (s[2] - (s[0] - s[1])) * (s[2] + (s[0] - s[1])) * (s[0] + (s[1] - s[2]));
  t.area2 = 0.5 * std::sqrt(std::max(q, 0.0));
  if (!std::isfinite(t.area2)) t.area2 = 0.0;
  t.p[1][0] = l;
  t.p[2][0] = (l * l + b * b - a * a) / (2.0 * l);
  t.p[2][1] = t.area2 / l;
  return t;
}

// ---------------------------------------------------------------------------------------------
// Stage 1: the working mesh (zero faces split at their tripod vertex).

struct Working {
  Connectivity conn;
  std::vector<double> length;     // #E_w edge lengths (the tripod edges from the barycentric point)
  std::vector<double> F;          // #E_w
  std::vector<char> is_zero;      // #V_w
  std::vector<int> anchor;        // #V_w: for a tripod vertex p its anchor m, for a hanging zero
                                  // vertex the vertex of its group, else -1
  std::vector<char> blocked;      // #E_w: tripod edges p - x with x != anchor, spokes of a hanging
                                  // vertex other than its edge to the group's vertex (never cut)
  std::vector<int> face_origin;   // #F_w -> input face
  std::vector<int> tripod_of_face;  // #F_in: tripod vertex of a split face, else -1
  std::vector<char> collapsed;    // #F_w: zero area in the flat metric (between merged zeros): no v energy
  std::vector<int> zero_index;    // #V_w: sum of the indices of the zeros there (0: none); kNoParity at
                                  // a hanging vertex and its group's vertex (their slits' transitions
                                  // are rotations whatever the indices)
};

constexpr int kNoParity = std::numeric_limits<int>::min();

// The other face of edge e (a face never holds an edge twice: there are no self-loops).
int other_face(const Connectivity& c, int e, int f) { return c.edge_faces[e][0] == f ? c.edge_faces[e][1] : c.edge_faces[e][0]; }

// Star arrays (mesh.h layout) of every vertex from the faces: the star of v starts at face g0,
// where v is corner i0, and turns counter-clockwise -- face (v, x, y) lies between spokes v-x
// and v-y, the next face is the other one of edge v-y.  Everything goes by edge index, never by
// vertex pair, so several edges between two vertices are fine.
void build_stars(Connectivity& c, const std::vector<int>& start_face) {
  std::vector<std::vector<std::array<int, 4>>> star(c.n_vertices);  // (spoke, rim, face, nbr)
  for (int v = 0; v < c.n_vertices; ++v) {
    const int g0 = start_face[v];
    int g = g0;
    do {
      const int i = corner_of(c, g, v);
      if (i < 0 || static_cast<int>(star[v].size()) > c.n_faces)
        throw SolverError("working mesh: the star of vertex " + str(v) + " is broken");
      star[v].push_back({c.face_edges[g][(i + 2) % 3], c.face_edges[g][i], g, c.face_vertices[g][(i + 1) % 3]});
      g = other_face(c, c.face_edges[g][(i + 1) % 3], g);
    } while (g != g0);
  }
  c.star_begin.assign(c.n_vertices + 1, 0);
  for (int v = 0; v < c.n_vertices; ++v) c.star_begin[v + 1] = c.star_begin[v] + static_cast<int>(star[v].size());
  const int n = c.star_begin[c.n_vertices];
  c.star_spoke.resize(n);
  c.star_rim.resize(n);
  c.star_face.resize(n);
  c.star_nbr.resize(n);
  for (int v = 0; v < c.n_vertices; ++v)
    for (size_t j = 0; j < star[v].size(); ++j) {
      const int k = c.star_begin[v] + static_cast<int>(j);
      c.star_spoke[k] = star[v][j][0], c.star_rim[k] = star[v][j][1];
      c.star_face[k] = star[v][j][2], c.star_nbr[k] = star[v][j][3];
    }
}

// Distance from corner i of face f to the point with barycentric coordinates bc, from the edge
// lengths: |P - X_i|^2 = sum_k b_k |X_k - X_i|^2 - sum_{k<l} b_k b_l |X_k - X_l|^2, written with
// 1 - b_i = b_j + b_k as |b_j (X_j - X_i) + b_k (X_k - X_i)|^2 by the law of cosines, which does
// not cancel when P is near X_i.
double distance_to_corner(const Connectivity& c, const std::vector<double>& len, int f, int i, const std::array<double, 3>& bc) {
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  const double lij = len[c.face_edges[f][k]], lik = len[c.face_edges[f][j]], ljk = len[c.face_edges[f][i]];
  const double d2 = bc[j] * bc[j] * lij * lij + bc[k] * bc[k] * lik * lik + bc[j] * bc[k] * (lij * lij + lik * lik - ljk * ljk);
  return std::sqrt(std::max(d2, 0.0));
}

// The input triangulation with each split zero face f = (a, b, c) (corner order) replaced by
// (a, b, p) (keeps index f), (b, c, p) and (c, a, p) (new faces, in that order), with a new vertex
// p and new edges b-p, c-p, a-p (in that order); zeros are split in the order given.  This is
// the numbering of OpenMesh's 1-to-3 face split, so an embedded mesh gets the working mesh it
// always had; input vertices, edges and faces keep their indices.  Stars start where the input's
// do (an input vertex) or in (a, b, p) (a tripod vertex).
Connectivity split_zero_faces(const Connectivity& conn, const std::vector<double>& len, const std::vector<ZeroPoint>& zeros,
                              std::vector<double>& wlen, std::vector<int>& tripod_of_face) {
  Connectivity c = conn;
  wlen = len;
  tripod_of_face.assign(conn.n_faces, -1);
  std::vector<int> start_face(conn.n_vertices);
  for (int v = 0; v < conn.n_vertices; ++v) start_face[v] = conn.star_face[conn.star_begin[v]];
  for (const auto& z : zeros) {
    if (!z.in_face || z.snapped) continue;
    const int f = z.face;
    if (tripod_of_face[f] >= 0) throw SolverError("working mesh: face " + str(f) + " holds two zeros");
    const std::array<int, 3> fv = conn.face_vertices[f], fe = conn.face_edges[f];
    const int p = c.n_vertices++, e1 = c.n_edges, e2 = e1 + 1, e3 = e1 + 2, f1 = c.n_faces, f2 = f1 + 1;
    c.n_edges += 3;
    c.n_faces += 2;
    tripod_of_face[f] = p;
    // Edge e_k joins p to corner (k mod 3) of f: e1 - b, e2 - c, e3 - a.
    c.edge_vertices.push_back({fv[1], p});
    c.edge_vertices.push_back({fv[2], p});
    c.edge_vertices.push_back({fv[0], p});
    c.edge_faces.push_back({f, f1});
    c.edge_faces.push_back({f1, f2});
    c.edge_faces.push_back({f2, f});
    wlen.push_back(distance_to_corner(conn, len, f, 1, z.barycentric));
    wlen.push_back(distance_to_corner(conn, len, f, 2, z.barycentric));
    wlen.push_back(distance_to_corner(conn, len, f, 0, z.barycentric));
    c.face_vertices[f] = {fv[0], fv[1], p};
    c.face_edges[f] = {e1, e3, fe[2]};
    c.face_vertices.push_back({fv[1], fv[2], p});
    c.face_edges.push_back({e2, e1, fe[0]});
    c.face_vertices.push_back({fv[2], fv[0], p});
    c.face_edges.push_back({e3, e2, fe[1]});
    for (auto& g : c.edge_faces[fe[0]]) g = g == f ? f1 : g;
    for (auto& g : c.edge_faces[fe[1]]) g = g == f ? f2 : g;
    start_face.push_back(f);
    // An input vertex whose star started in f starts in the sub-face holding its first spoke.
    for (int i = 0; i < 3; ++i) {
      const int v = fv[i];
      if (start_face[v] != f) continue;
      const int s0 = conn.star_spoke[conn.star_begin[v]];
      start_face[v] = s0 == fe[2] ? f : s0 == fe[0] ? f1 : f2;
    }
  }
  if (c.n_vertices != conn.n_vertices) build_stars(c, start_face);
  return c;
}

// A zero vertex merged into a coincident zero vertex (stage 5): it hangs on the cut by one edge
// to the group's vertex, like a tripod vertex on its anchor.
struct Hanging {
  int vertex = -1, anchor = -1, edge = -1;  // input vertex, the group's vertex, the input edge joining them
};

// collapsed: (input face, a, b): the sub-triangle of that split face holding corners a and b.
// hanging: each such vertex's other spokes are blocked, and the two faces of its edge (zero area
// in the flat metric: both ends are one point) are collapsed.
Working build_working(const Connectivity& conn, const std::vector<double>& len, const std::vector<double>& F,
                      const std::vector<ZeroPoint>& zeros, const std::vector<std::array<int, 3>>& collapsed,
                      const std::vector<Hanging>& hanging) {
  Working w;
  w.conn = split_zero_faces(conn, len, zeros, w.length, w.tripod_of_face);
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
  w.zero_index.assign(c.n_vertices, 0);
  for (const auto& z : zeros) {
    if (!z.in_face || z.snapped) {
      w.is_zero[z.vertex] = 1;
      w.zero_index[z.vertex] += z.index;
      continue;
    }
    const int p = w.tripod_of_face[z.face];
    w.is_zero[p] = 1;
    w.zero_index[p] += z.index;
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
  w.collapsed.assign(c.n_faces, 0);
  for (const auto& [f, a, b] : collapsed) {
    const int p = w.tripod_of_face[f];
    bool found = false;
    for (int k = p < 0 ? 0 : c.star_begin[p]; p >= 0 && k < c.star_begin[p + 1]; ++k) {
      const int g = c.star_face[k];
      if (corner_of(c, g, a) >= 0 && corner_of(c, g, b) >= 0) w.collapsed[g] = 1, found = true;
    }
    if (!found) throw SolverError("working mesh: face " + str(f) + " has no sub-triangle at " + str(a) + ", " + str(b));
  }
  for (const Hanging& h : hanging) {
    const auto& ev = c.edge_vertices[h.edge];
    if (!w.is_zero[h.anchor] || !((ev[0] == h.vertex && ev[1] == h.anchor) || (ev[1] == h.vertex && ev[0] == h.anchor)))
      throw SolverError("working mesh: edge " + str(h.edge) + " does not join zero vertices " + str(h.vertex) + " and " + str(h.anchor));
    w.is_zero[h.vertex] = 1;  // a zero of F (its ZeroPoint names the group's vertex): a leaf of the cut
    w.zero_index[h.vertex] = w.zero_index[h.anchor] = kNoParity;
    w.anchor[h.vertex] = h.anchor;
    for (int k = c.star_begin[h.vertex]; k < c.star_begin[h.vertex + 1]; ++k) w.blocked[c.star_spoke[k]] = c.star_spoke[k] != h.edge;
    for (int g : c.edge_faces[h.edge]) w.collapsed[g] = 1;
  }
  return w;
}

// ---------------------------------------------------------------------------------------------
// Stage 2: the cut graph (tree-cotree, pruned, every zero kept).

// keep: #E_in (or empty), input edges the cut should not use (NaturalCoordsOptions::uncut_edges):
// the shortest-path tree avoids them (a large length penalty keeps every vertex reachable) and
// the dual tree takes them first, so they end up cut only if nothing else closes the disk.
std::vector<char> cut_graph(const Working& w, const std::vector<char>& keep) {
  const Connectivity& c = w.conn;
  std::vector<double> len = w.length;
  double total = 0.0;
  for (double l : len) total += l;
  auto kept = [&](int e) { return e < static_cast<int>(keep.size()) && keep[e]; };
  for (int e = 0; e < c.n_edges; ++e)
    if (kept(e)) len[e] += total;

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
  detail::DisjointSets ds(c.n_faces);
  std::vector<char> in_cotree(c.n_edges, 0);
  std::vector<std::pair<double, int>> order;
  for (int e = 0; e < c.n_edges; ++e) {
    if (in_tree[e]) continue;
    if (w.blocked[e]) {
      if (!ds.unite(c.edge_faces[e][0], c.edge_faces[e][1])) throw SolverError("cut graph: tripod edges close a dual cycle");
      in_cotree[e] = 1;
      continue;
    }
    if (kept(e)) continue;  // after the blocked ones, below
    order.push_back({dist[c.edge_vertices[e][0]] + dist[c.edge_vertices[e][1]] + len[e], e});
  }
  for (int e = 0; e < c.n_edges; ++e)
    if (!in_tree[e] && !w.blocked[e] && kept(e) && ds.unite(c.edge_faces[e][0], c.edge_faces[e][1])) in_cotree[e] = 1;
  for (int e = 0; e < c.n_edges; ++e)  // a kept edge that closes a dual cycle competes like the others
    if (!in_tree[e] && !w.blocked[e] && kept(e) && !in_cotree[e])
      order.push_back({dist[c.edge_vertices[e][0]] + dist[c.edge_vertices[e][1]] + len[e], e});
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
//
// Every decision is local and made on F alone, with the same tolerance tau as `classify`, so the
// integration sees exactly the markers that located the zeros: each face gets local values L
// (L = 0 at the first corner of the edge it was entered by) from the orientation of that edge
// in the neighbour's L and its own tight corner.  u never feeds back into a decision: values of
// F below the diffusion's accuracy (1e-11, say) are then read as what classify read them as,
// instead of as noise in accumulated sums.

struct UIntegration {
  std::vector<double> u;  // per disk vertex
  std::vector<std::array<double, 3>> L;  // per face: local values (exact orientations)
  int ambiguous = 0;      // faces whose side had to be chosen arbitrarily ((0, 0, 0) neighbours)
};

UIntegration integrate_u(const Working& w, const Disk& disk, const std::vector<char>& cut, double tau) {
  const Connectivity& c = w.conn;
  UIntegration r;
  r.u.assign(disk.n, 0.0);
  std::vector<char> known(disk.n, 0), done(c.n_faces, 0);
  r.L.assign(c.n_faces, {0.0, 0.0, 0.0});
  auto& L = r.L;
  // Face f entered from face g across edge e (g = -1: the seed).  False if undecided.
  auto solve = [&](int f, int g, int e, bool force) -> bool {
    const auto& fe = c.face_edges[f];
    const auto& fv = c.face_vertices[f];
    int ic = 2;  // the corner opposite the shared edge
    if (g >= 0)
      for (int i = 0; i < 3; ++i)
        if (fe[i] == e) ic = i;
    const int ia = (ic + 1) % 3, ib = (ic + 2) % 3;
    const double Fab = w.F[fe[ic]], Fac = w.F[fe[ib]], Fbc = w.F[fe[ia]];
    std::array<double, 3>& Lf = L[f];
    if (g >= 0 && Fab <= tau) {
      // A zero-valued edge: the level u = u_a runs along it, and the far vertices of the two
      // faces lie on opposite sides of it (the gradient keeps its direction).
      const int ga = corner_of(c, g, fv[ia]), gb = corner_of(c, g, fv[ib]);
      const double side = L[g][3 - ga - gb] - L[g][ga];
      double Lc = Fac;
      if (std::abs(side) > tau) {
        Lc = side > 0.0 ? -Fac : Fac;
      } else if (Fac > tau) {  // the neighbour is level too: decide from another one if possible
        if (!force) return false;
        ++r.ambiguous;
      }
      Lf[ia] = 0.0, Lf[ib] = 0.0, Lf[ic] = Lc;
    } else {
      // sigma: orientation of a -> b, sign(u_b - u_a), as the neighbour has it.
      double sigma = 1.0;
      if (g >= 0) sigma = L[g][corner_of(c, g, fv[ib])] - L[g][corner_of(c, g, fv[ia])] >= 0.0 ? 1.0 : -1.0;
      // Tight corner: the smallest residual |F_opp - F_1 - F_2| (within tau of 0 on every
      // face that was not split).
      int tight = 0;
      double best = std::numeric_limits<double>::infinity();
      for (int i = 0; i < 3; ++i) {
        const double res = std::abs(w.F[fe[i]] - w.F[fe[(i + 1) % 3]] - w.F[fe[(i + 2) % 3]]);
        if (res < best) best = res, tight = i;
      }
      Lf[ia] = 0.0, Lf[ib] = sigma * Fab;
      if (tight == ic) Lf[ic] = sigma * Fac;                   // c between a and b
      else if (tight == ia) Lf[ic] = -sigma * Fac;             // a between c and b
      else Lf[ic] = sigma * (Fab + Fbc);                       // b between a and c
    }
    const int da = disk.corner[f][ia], db = disk.corner[f][ib], dc = disk.corner[f][ic];
    if (g < 0) r.u[da] = 0.0, r.u[db] = Lf[ib], known[da] = known[db] = 1;
    if (!known[dc]) r.u[dc] = r.u[da] + Lf[ic], known[dc] = 1;
    return true;
  };

  solve(0, -1, -1, true);
  done[0] = 1;
  std::deque<std::array<int, 3>> queue;  // (face, from face, shared edge)
  auto push_neighbours = [&](int f) {
    for (int i = 0; i < 3; ++i) {
      const int e = c.face_edges[f][i];
      if (cut[e]) continue;
      const int g = other_face(c, e, f);
      if (!done[g]) queue.push_back({g, f, e});
    }
  };
  push_neighbours(0);
  int n_done = 1;
  std::vector<int> deferred;
  while (true) {
    while (!queue.empty()) {
      const auto [f, g, e] = queue.front();
      queue.pop_front();
      if (done[f]) continue;
      if (solve(f, g, e, false)) {
        done[f] = 1;
        ++n_done;
        push_neighbours(f);
      } else {
        deferred.push_back(f);
      }
    }
    if (n_done == c.n_faces) break;
    // Undecided faces: take the first from any finished neighbour, forcing a side.
    int forced = -1;
    for (int f : deferred)
      if (!done[f]) {
        forced = f;
        break;
      }
    if (forced < 0) throw SolverError("u integration: the cut disk is not connected");
    for (int i = 0; i < 3; ++i) {
      const int e = c.face_edges[forced][i], g = other_face(c, e, forced);
      if (!cut[e] && done[g]) {
        solve(forced, g, e, true);
        break;
      }
    }
    done[forced] = 1;
    ++n_done;
    push_neighbours(forced);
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
    for (int k = k0;;) {
      const int e = c.star_spoke[k], x = c.star_nbr[k];
      used[e] = 1;
      a.edges.push_back(e);
      a.vertices.push_back(x);
      if (is_node(x) || x == start) break;
      int next = -1;
      for (int j = c.star_begin[x]; j < c.star_begin[x + 1] && next < 0; ++j)
        if (cut[c.star_spoke[j]] && !used[c.star_spoke[j]]) next = j;
      if (next < 0) break;
      k = next;
    }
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
// The sign comes from the faces' local values L (exact orientations, no thresholds on sums):
// across an edge with F > tau it is the product of the edge's orientations on its two sides;
// across a zero-valued edge, minus the product of the far vertices' sides (the integration's
// rule).  The arc takes the sign of its best-determined edge; the constancy of the offset along
// the arc then checks every edge.
// An arc whose edges are all 0 with a face level in u beside it (seen where a zero face whose
// values are all 0 touches a zero vertex, in a foliation diffused to a loose tolerance) has no
// sign of its own: neither rule sees a side.  It takes the one the holonomy forces at one of
// its end nodes: once around a point of index k (2 - k prongs), u's transitions compose to the
// sign (-1)^k, so the signs of the arc ends at a node multiply to that (checked on every node
// of the shared genus 2-3 meshes' runs, docs/algorithm-notes.md Sec. 11).
double u_transitions(const Working& w, const UIntegration& ui, std::vector<Arc>& arcs, double tau) {
  const Connectivity& c = w.conn;
  const std::vector<double>& u = ui.u;
  std::vector<char> known(arcs.size(), 1);
  for (size_t ai = 0; ai < arcs.size(); ++ai) {
    Arc& a = arcs[ai];
    double best_weight = -1.0;
    int vote = 1;
    for (size_t i = 0; i < a.edges.size(); ++i) {
      const auto [fl, fr] = a.faces[i];
      const int p = a.vertices[i], q = a.vertices[i + 1];
      const int lp = corner_of(c, fl, p), lq = corner_of(c, fl, q), rp = corner_of(c, fr, p), rq = corner_of(c, fr, q);
      double weight;
      int s;
      if (w.F[a.edges[i]] > tau) {
        weight = w.F[a.edges[i]];
        s = (ui.L[fl][lq] - ui.L[fl][lp]) * (ui.L[fr][rq] - ui.L[fr][rp]) >= 0.0 ? 1 : -1;
      } else {
        const double yl = ui.L[fl][3 - lp - lq] - ui.L[fl][lp], yr = ui.L[fr][3 - rp - rq] - ui.L[fr][rp];
        weight = std::min(std::abs(yl), std::abs(yr));
        s = yl * yr <= 0.0 ? 1 : -1;
      }
      if (weight > best_weight) best_weight = weight, vote = s;
    }
    a.sign = vote;
    known[ai] = best_weight > tau;
  }
  if (std::find(known.begin(), known.end(), 0) != known.end()) {
    std::map<int, std::vector<int>> ends;  // node -> its arc ends (an arc closing at a node twice)
    for (size_t ai = 0; ai < arcs.size(); ++ai)
      for (int v : {arcs[ai].vertices.front(), arcs[ai].vertices.back()}) ends[v].push_back(static_cast<int>(ai));
    for (bool progress = true; progress;) {
      progress = false;
      for (const auto& [v, list] : ends) {
        if (w.zero_index[v] == kNoParity) continue;
        int unknown = -1, count = 0, product = (w.zero_index[v] % 2 == 0) ? 1 : -1;
        for (int ai : list) {
          if (known[ai]) product *= arcs[ai].sign;
          else if (ai != unknown) unknown = ai, ++count;
          else count = 2;  // both ends of one unknown arc here: its sign squares out
        }
        if (count != 1) continue;
        arcs[unknown].sign = product;
        known[unknown] = 1;
        progress = true;
      }
    }
    // The rule must also hold at every other node whose arcs are all known now (each inferred
    // arc's far end among them); a node where it does not would be a wrong sign.
    for (const auto& [v, list] : ends) {
      if (w.zero_index[v] == kNoParity) continue;
      int product = (w.zero_index[v] % 2 == 0) ? 1 : -1;
      bool all = true;
      for (int ai : list) all = all && known[ai], product *= arcs[ai].sign;
      if (all && product != 1)
        throw SolverError("seam signs: the transitions around working vertex " + str(v) + " do not compose to (-1)^" +
                          str(w.zero_index[v]));
    }
    for (size_t ai = 0; ai < arcs.size(); ++ai)
      if (!known[ai])
        throw SolverError("seam arc " + str(static_cast<int>(ai)) + " (working vertices " + str(arcs[ai].vertices.front()) +
                          " to " + str(arcs[ai].vertices.back()) +
                          "): u is level along it and beside it, and no end fixes its sign; a tighter diffusion tolerance may "
                          "separate the zeros there");
  }
  double worst = 0.0;
  for (Arc& a : arcs) {
    double sum = 0.0;
    for (const Pair& pr : a.pairs) sum += u[pr.right] - a.sign * u[pr.left];
    a.cu = sum / static_cast<double>(a.pairs.size());
    for (const Pair& pr : a.pairs) worst = std::max(worst, std::abs(u[pr.right] - (a.sign * u[pr.left] + a.cu)));
  }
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

// The parameterisation v = B y of every v that meets the seam constraints, built once per cut.
struct VSystem {
  int nd = 0, n_cols = 0;
  std::vector<int> brow_begin;                 // #disk vertices + 1
  std::vector<std::pair<int, double>> brow;    // row d of B: (column, coefficient)
  std::vector<int> column_of;                  // #disk vertices: the column of its own root variable, or -1
  std::vector<std::vector<std::pair<int, double>>> arc_row;  // per arc: its offset c_a as a combination of y
};

VSystem v_system(const Disk& disk, const std::vector<Arc>& arcs) {
  const int nd = disk.n, na = static_cast<int>(arcs.size());
  struct Link {
    int to, arc;
    double s, k;  // v_to = s v_from + k c_arc
  };
  std::vector<std::vector<Link>> links(nd);
  for (int a = 0; a < na; ++a)
    for (const Pair& p : arcs[a].pairs) {
      const double s = arcs[a].sign;
      // Both directions; at a leaf of the cut (left == right) both close a cycle at once and
      // become the residual v = s v + c.
      links[p.left].push_back({p.right, a, s, 1.0});
      links[p.right].push_back({p.left, a, s, -s});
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
  // B: each disk vertex's value as a combination of the free variables (columns), row by row.
  VSystem sys;
  sys.nd = nd;
  sys.n_cols = n_cols;
  std::vector<int>& brow_begin = sys.brow_begin;
  std::vector<std::pair<int, double>>& brow = sys.brow;
  brow_begin.assign(nd + 1, 0);
  brow.reserve(nd + nd / 8);
  for (int d = 0; d < nd; ++d) {
    std::map<int, double> row;
    expand(ex[d].root, ex[d].sigma, row);
    for (const auto& [a, co] : ex[d].arcs) expand(nd + a, co, row);
    for (const auto& [col, co] : row)
      if (co != 0.0) brow.push_back({col, co});
    brow_begin[d + 1] = static_cast<int>(brow.size());
  }
  sys.column_of.assign(nd, -1);
  for (int d = 0; d < nd; ++d) sys.column_of[d] = column[d];
  // The arc offsets, read off the same parameterisation.
  sys.arc_row.resize(na);
  for (int a = 0; a < na; ++a) {
    std::map<int, double> row;
    expand(nd + a, 1.0, row);
    sys.arc_row[a].assign(row.begin(), row.end());
  }
  return sys;
}

// v = B y at every disk vertex, and each arc's offset cv.
std::vector<double> v_values(const VSystem& sys, const Eigen::VectorXd& y, std::vector<Arc>& arcs) {
  std::vector<double> v(sys.nd, 0.0);
  for (int d = 0; d < sys.nd; ++d)
    for (int p = sys.brow_begin[d]; p < sys.brow_begin[d + 1]; ++p) v[d] += sys.brow[p].second * y[sys.brow[p].first];
  for (size_t a = 0; a < arcs.size(); ++a) {
    double cv = 0.0;
    for (const auto& [col, co] : sys.arc_row[a]) cv += co * y[col];
    arcs[a].cv = cv;
  }
  return v;
}

// Some v that meets the constraints, for decisions that depend on them alone (coincidences the
// holonomy forces): y pseudo-random in [-scale, scale], the same for the same system.
Eigen::VectorXd any_section(const VSystem& sys, double scale) {
  Eigen::VectorXd y(sys.n_cols);
  std::uint64_t x = 0x9e3779b97f4a7c15ULL;
  for (int k = 0; k < sys.n_cols; ++k) {  // splitmix64
    x += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    y[k] = scale * (2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0);
  }
  return y;
}

// The least-squares y: the v nearest to the conjugate of u (below).
Eigen::VectorXd solve_v_system(const VSystem& sys, const Working& w, const Disk& disk, const std::vector<double>& u,
                               const std::vector<int>& vertex_order) {
  const Connectivity& c = w.conn;
  const int nd = sys.nd, n_cols = sys.n_cols;
  const std::vector<int>& brow_begin = sys.brow_begin;
  const std::vector<std::pair<int, double>>& brow = sys.brow;
  const std::vector<int>& column = sys.column_of;

  // The columns' elimination positions.  NaturalCoordsOptions::vertex_order: the columns in the
  // order of their vertices there (a tripod vertex at its anchor's place, the arc offsets last),
  // factorized as they come; else the identity, and METIS orders them.
  std::vector<int> pos(n_cols);
  std::iota(pos.begin(), pos.end(), 0);
  const bool ordered = !vertex_order.empty();
  if (ordered) {
    std::vector<long long> key(n_cols, std::numeric_limits<long long>::max());
    for (int var = 0; var < nd; ++var) {
      if (column[var] < 0) continue;
      int wv = disk.vertex_of[var];
      if (wv >= static_cast<int>(vertex_order.size())) wv = w.anchor[wv];
      if (wv >= 0 && wv < static_cast<int>(vertex_order.size())) key[column[var]] = vertex_order[wv];
    }
    std::vector<int> cols(n_cols);
    std::iota(cols.begin(), cols.end(), 0);
    std::stable_sort(cols.begin(), cols.end(), [&](int a, int b) { return key[a] < key[b]; });
    for (int k = 0; k < n_cols; ++k) pos[cols[k]] = k;
  }

  // Energy sum_t area_t |grad v - J grad u|^2 = v^T L v - 2 b^T v + const, with v = B y: the
  // reduced system (B^T L B) y = B^T b, assembled face by face straight into the columns'
  // positions (lower triangle only, which is all the factorization reads).
  std::vector<Eigen::Triplet<double>> lt;
  lt.reserve(static_cast<size_t>(c.n_faces) * 6 + static_cast<size_t>(c.n_faces) / 2);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_cols);
  for (int f = 0; f < c.n_faces; ++f) {
    if (w.collapsed[f]) continue;  // its image is a segment: any energy there would fold its neighbours
    // In the face's own plane (flat_face): grad phi_i = J (p_{i+2} - p_{i+1}) / (2 A), J the +90
    // degree rotation (the corners are counter-clockwise).
    const FlatFace t = flat_face(c, w.length, f);
    const double area2 = t.area2;
    if (!(area2 > 0.0)) throw SolverError("v solve: working face " + str(f) + " is degenerate");
    double grad[3][2], gu[2] = {0.0, 0.0};
    for (int i = 0; i < 3; ++i) {
      const double ex = t.p[(i + 2) % 3][0] - t.p[(i + 1) % 3][0], ey = t.p[(i + 2) % 3][1] - t.p[(i + 1) % 3][1];
      grad[i][0] = -ey / area2, grad[i][1] = ex / area2;
      const double ui = u[disk.corner[f][i]];
      gu[0] += grad[i][0] * ui, gu[1] += grad[i][1] * ui;
    }
    const double target[2] = {-gu[1], gu[0]};  // J grad u
    const double area = 0.5 * area2;
    for (int i = 0; i < 3; ++i) {
      const int di = disk.corner[f][i];
      const double bi = area * (grad[i][0] * target[0] + grad[i][1] * target[1]);
      for (int p = brow_begin[di]; p < brow_begin[di + 1]; ++p) rhs[pos[brow[p].first]] += brow[p].second * bi;
      for (int j = 0; j < 3; ++j) {
        const int dj = disk.corner[f][j];
        const double lij = area * (grad[i][0] * grad[j][0] + grad[i][1] * grad[j][1]);
        for (int p = brow_begin[di]; p < brow_begin[di + 1]; ++p)
          for (int q = brow_begin[dj]; q < brow_begin[dj + 1]; ++q) {
            const int r = pos[brow[p].first], k = pos[brow[q].first];
            if (r >= k) lt.emplace_back(r, k, brow[p].second * brow[q].second * lij);
          }
      }
    }
  }
  Eigen::SparseMatrix<double> A(n_cols, n_cols);
  A.setFromTriplets(lt.begin(), lt.end());
  std::vector<Eigen::Triplet<double>>().swap(lt);
  Eigen::VectorXd y;
  if (ordered) {
    detail::ParallelLdlt<Eigen::NaturalOrdering<int>> ldlt(A);
    if (ldlt.info() != Eigen::Success) throw SolverError("v solve: factorisation failed");
    const Eigen::VectorXd yp = ldlt.solve(rhs);
    if (ldlt.info() != Eigen::Success || !yp.allFinite()) throw SolverError("v solve: the solution is not finite");
    y.resize(n_cols);
    for (int k = 0; k < n_cols; ++k) y[k] = yp[pos[k]];
  } else {
    CutLaplacianLdlt ldlt(A);
    if (ldlt.info() != Eigen::Success) throw SolverError("v solve: factorisation failed");
    y = ldlt.solve(rhs);
    if (ldlt.info() != Eigen::Success || !y.allFinite()) throw SolverError("v solve: the solution is not finite");
  }
  return y;
}

std::vector<double> solve_v(const Working& w, const Disk& disk, const std::vector<double>& u, std::vector<Arc>& arcs,
                            const std::vector<int>& vertex_order) {
  const VSystem sys = v_system(disk, arcs);
  return v_values(sys, solve_v_system(sys, w, disk, u, vertex_order), arcs);
}

// ---------------------------------------------------------------------------------------------
// Stage 4, the paper's way (Sec. 5.5, Algorithm 3): v from the Hodge dual of F.
//
// Dual 1-form.  Across working edge a -> b (counter-clockwise in face L, R on the other side),
//   vt(L) - vt(R) = alpha_ab (u_b - u_a),
// the discrete Hodge star of du: |alpha du| = alpha F is the paper's F~c on the dual edge, and
// the sign is u's orientation of the edge (the o / x markers of F, read off the integrated u).
// Around a regular vertex the sum of these steps is A_up - A_down, zero exactly when F is
// coclosed there (ALGORITHM.md Sec. 3), so the form is closed on the dual of the cut disk.
// Tripod edges carry alpha = 0: the three sub-triangles of a zero face are one dual vertex and
// the dual integration is that of the input mesh, whose F is coclosed for the input alpha.
//
// Integration (step 8).  The form is closed only to the diffusion's tolerance; vt on the
// working faces is its least-squares integral over the uncut edges (the exact form nearest to
// it, path-independent; equal to the path integral when the form is closed).
//
// Extended mesh (steps 1-6).  Each vertex copy of the cut disk gets its whole 1-ring: the faces
// beyond the cut are carried into its chart by the transition of vt across each cut arc,
// vt(R) = s (vt(L) - step) + c_arc, with u's sign s and c_arc the mean over the arc's edges
// (the integral of the form across the cut, as on the paper's extended mesh).
//
// Eq. 2 (steps 9-10).  v of a vertex copy is the mean of vt over the input faces of its 1-ring,
// unrolled from its own wedge once around.  At an odd zero (a simple zero vertex, a tripod
// vertex) the ring does not close: going once around maps vt -> -vt + c, and v is its fixed
// point c / 2 -- the value of the dual zero, which Sec. 5.4 places on the same primal vertex
// (for a simple zero this is exactly the paper's dual tripod: the point (A1 + A2 - A3) / 2 from
// the dual vertex between sectors 1 and 2, etc.).

struct DualV {
  std::vector<double> v;  // per disk vertex
  double closure = 0.0;   // max |vt_L - vt_R - step| over uncut edges / max |step|
};

DualV solve_v_dual(const Working& w, const Disk& disk, const std::vector<char>& cut, const std::vector<double>& u,
                   const std::vector<double>& alpha_w, std::vector<Arc>& arcs) {
  const Connectivity& c = w.conn;
  const int nf = c.n_faces;
  // alpha (u_b - u_a) across the edge opposite corner i of f, a -> b counter-clockwise in f:
  // vt(f) - vt(other face).
  auto step = [&](int f, int i) {
    const int e = c.face_edges[f][i];
    return alpha_w[e] * (u[disk.corner[f][(i + 2) % 3]] - u[disk.corner[f][(i + 1) % 3]]);
  };
  auto step_across = [&](int f, int e) {
    for (int i = 0; i < 3; ++i)
      if (c.face_edges[f][i] == e) return step(f, i);
    throw SolverError("dual v: edge " + str(e) + " is not an edge of face " + str(f));
  };

  // Least-squares integral: vt^T Lg vt - 2 b^T vt, Lg the dual graph's Laplacian; vt(0) = 0.
  std::vector<Eigen::Triplet<double>> lt;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nf);
  double step_max = 0.0;
  for (int e = 0; e < c.n_edges; ++e) {
    if (cut[e]) continue;
    const int f0 = c.edge_faces[e][0], f1 = c.edge_faces[e][1];
    const double s = step_across(f0, e);
    step_max = std::max(step_max, std::abs(s));
    lt.emplace_back(f0, f0, 1.0);
    lt.emplace_back(f1, f1, 1.0);
    lt.emplace_back(f0, f1, -1.0);
    lt.emplace_back(f1, f0, -1.0);
    b[f0] += s;
    b[f1] -= s;
  }
  lt.emplace_back(0, 0, 1.0);
  Eigen::SparseMatrix<double> Lg(nf, nf);
  Lg.setFromTriplets(lt.begin(), lt.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Lg);
  if (ldlt.info() != Eigen::Success) throw SolverError("dual v: factorisation failed");
  const Eigen::VectorXd vt = ldlt.solve(b);
  if (ldlt.info() != Eigen::Success || !vt.allFinite()) throw SolverError("dual v: the dual integral is not finite");
  DualV r;
  if (!(step_max > 0.0)) throw SolverError("dual v: the Hodge dual of F is zero on every uncut edge");
  for (int e = 0; e < c.n_edges; ++e) {
    if (cut[e]) continue;
    const int f0 = c.edge_faces[e][0], f1 = c.edge_faces[e][1];
    r.closure = std::max(r.closure, std::abs(vt[f0] - vt[f1] - step_across(f0, e)));
  }
  r.closure /= step_max;

  // Transition of vt across each cut arc, and the arc of each cut edge with its (left, right) faces.
  std::vector<double> c_vt(arcs.size(), 0.0);
  std::vector<std::array<int, 3>> cut_edge(c.n_edges, {-1, -1, -1});  // (arc, left, right)
  for (size_t a = 0; a < arcs.size(); ++a) {
    const Arc& arc = arcs[a];
    double sum = 0.0;
    for (size_t i = 0; i < arc.edges.size(); ++i) {
      const auto [fl, fr] = arc.faces[i];
      sum += vt[fr] - arc.sign * (vt[fl] - step_across(fl, arc.edges[i]));
      cut_edge[arc.edges[i]] = {static_cast<int>(a), fl, fr};
    }
    c_vt[a] = sum / static_cast<double>(arc.edges.size());
  }

  // Eq. 2 on the extended mesh, per vertex copy.
  r.v.assign(disk.n, 0.0);
  std::vector<char> done(disk.n, 0);
  std::map<int, std::pair<double, int>> per_input;  // input face -> (sum of vt, sub-faces)
  for (int x = 0; x < c.n_vertices; ++x) {
    const int b0 = c.star_begin[x], n = c.valence(x);
    bool any_cut = false;
    for (int k = 0; k < n; ++k) any_cut = any_cut || cut[c.star_spoke[b0 + k]];
    for (int k0 = 0; k0 < n; ++k0) {
      if (any_cut ? !cut[c.star_spoke[b0 + k0]] : k0 > 0) continue;
      const int f0 = c.star_face[b0 + k0];
      const int d = disk.corner[f0][corner_of(c, f0, x)];
      // (sg, off): the chart of the current face -> the chart of copy d, y -> sg y + off.
      double sg = 1.0, off = 0.0;
      auto cross = [&](int g, int e) {
        const auto [a, fl, fr] = cut_edge[e];
        if (a < 0) throw SolverError("dual v: a cut spoke of vertex " + str(x) + " has no arc");
        const double s = arcs[a].sign;
        if (g == fl) off -= sg * s * c_vt[a];
        else if (g == fr) off += sg * c_vt[a];
        else throw SolverError("dual v: face " + str(g) + " is on neither side of cut edge " + str(e));
        sg *= s;
      };
      per_input.clear();
      for (int j = 0; j < n; ++j) {
        const int k = (k0 + j) % n, h = c.star_face[b0 + k];
        if (j > 0 && cut[c.star_spoke[b0 + k]]) cross(c.star_face[b0 + (k + n - 1) % n], c.star_spoke[b0 + k]);
        auto& acc = per_input[w.face_origin[h]];
        acc.first += sg * vt[h] + off;
        ++acc.second;
      }
      if (any_cut) cross(c.star_face[b0 + (k0 + n - 1) % n], c.star_spoke[b0 + k0]);  // once around
      if (w.is_zero[x] && any_cut && sg < 0.0) {
        r.v[d] = 0.5 * off;  // the fixed point of vt -> -vt + off
      } else {
        double mean = 0.0;
        for (const auto& [face, acc] : per_input) mean += acc.first / acc.second;
        r.v[d] = mean / static_cast<double>(per_input.size());
      }
      done[d] = 1;
    }
  }
  for (int d = 0; d < disk.n; ++d)
    if (!done[d]) throw SolverError("dual v: disk vertex " + str(d) + " got no value");

  // The arcs' v offsets: a least-squares fit; the dual map is not exactly seamless.
  for (Arc& a : arcs) {
    double sum = 0.0;
    for (const Pair& p : a.pairs) sum += r.v[p.right] - a.sign * r.v[p.left];
    a.cv = sum / static_cast<double>(a.pairs.size());
  }
  return r;
}


// ---------------------------------------------------------------------------------------------
// Stages 1-4 for one choice of anchors.

struct Stages {
  Working w;
  std::vector<char> cut;  // #E_w
  Disk disk;
  std::vector<Arc> arcs;
  std::vector<int> arc_of_edge;  // #E_w -> arc, or -1
  std::vector<Uv> z;             // per disk vertex: (u, v)
  double u_residual = 0.0;       // absolute
  double u_transition = 0.0;     // absolute
  double uv_scale = 0.0;         // diagonal of the UV bounding box
  VMethod method = VMethod::Lsq;
  double dual_closure = 0.0;     // VMethod::Dual: DualV::closure
  int v_solves = 0;              // 1 if v was solved (not carried over from an earlier run)
  bool section_only = false;     // v is any_section's, not the lsq solution (VPass::Section)
  VSystem section_system;        // then: its parameterisation, for solve_in_place
};

// What run_stages does for v with VMethod::Lsq: solve it, or take some v that meets the seam
// constraints (any_section), for the decisions those alone fix.
enum class VPass { Solve, Section };

// z from u and v, and the UV box's diagonal.
void set_coordinates(Stages& s, const std::vector<double>& u, const std::vector<double>& v) {
  s.z.resize(s.disk.n);
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {-lo[0], -lo[1]};
  for (int d = 0; d < s.disk.n; ++d) {
    if (!std::isfinite(u[d]) || !std::isfinite(v[d])) throw SolverError("natural coordinates are not finite");
    s.z[d] = {u[d], v[d]};
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], s.z[d][k]), hi[k] = std::max(hi[k], s.z[d][k]);
  }
  s.uv_scale = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  if (!(s.uv_scale > 0.0)) throw SolverError("natural coordinates: the UV image is a point");
}

// A VPass::Section run made exact: the lsq v on the same cut (the same system, solved).
void solve_in_place(Stages& s, const std::vector<int>& vertex_order) {
  if (!s.section_only) return;
  std::vector<double> u(s.disk.n);
  for (int d = 0; d < s.disk.n; ++d) u[d] = s.z[d][0];
  const std::vector<double> v =
      v_values(s.section_system, solve_v_system(s.section_system, s.w, s.disk, u, vertex_order), s.arcs);
  set_coordinates(s, u, v);
  s.section_only = false;
  s.section_system = VSystem{};
  s.v_solves = 1;
}

// v of an earlier run on the same working mesh, carried into this run's charts instead of solved
// again.  Moving a split zero's anchor to another corner of its face changes only which tripod
// edge joins the cut: the working faces, their lengths and the collapsed faces stay, so the lsq
// energy and the space of v that meet the seam constraints (sections of the same double cover)
// stay, and so does their minimiser; only the charts it is written in change.  Each face's two
// charts differ by z -> s z + c: walking the faces across this run's uncut edges from face 0
// (c = 0 there, the earlier run's gauge), each face's (s, c) follows from the two corners it
// shares with the face before it, and is checked on every corner of every face (u too) within
// `tol`.  Fills v and the arcs' offsets cv; false (nothing usable) if a check fails or the
// meshes differ, and the caller solves.
bool transfer_v(const Stages& prev, const Working& w, const Disk& disk, const std::vector<char>& cut,
                const std::vector<double>& u, std::vector<Arc>& arcs, double tol, std::vector<double>& v) {
  const Connectivity& c = w.conn;
  const Connectivity& pc = prev.w.conn;
  if (pc.n_vertices != c.n_vertices || pc.n_faces != c.n_faces || pc.face_vertices != c.face_vertices ||
      prev.w.length != w.length || prev.w.collapsed != w.collapsed || prev.w.is_zero != w.is_zero ||
      prev.w.zero_index != w.zero_index)
    return false;
  const int nf = c.n_faces;
  std::vector<double> sign(nf, 0.0), shift_u(nf, 0.0), shift_v(nf, 0.0);
  std::vector<char> known(disk.n, 0);
  v.assign(disk.n, 0.0);
  // s of face g from u on its three corners (the charts' s is the same for u and v), else from
  // (u, v) on the two corners it shares with the face before it; then c from corner ia, and every
  // corner checked.
  auto settle = [&](int g, int ia, int ib) {
    const Uv& oa = prev.z[prev.disk.corner[g][ia]];
    const int na = disk.corner[g][ia], nb = disk.corner[g][ib];
    double dot = 0.0;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      dot += (u[disk.corner[g][i]] - u[disk.corner[g][j]]) *
             (prev.z[prev.disk.corner[g][i]][0] - prev.z[prev.disk.corner[g][j]][0]);
    }
    if (!(std::abs(dot) > tol * tol)) {
      const Uv& ob = prev.z[prev.disk.corner[g][ib]];
      dot = (u[na] - u[nb]) * (oa[0] - ob[0]) + (v[na] - v[nb]) * (oa[1] - ob[1]);
    }
    if (!(std::abs(dot) > tol * tol)) return false;
    sign[g] = dot > 0.0 ? 1.0 : -1.0;
    shift_u[g] = u[na] - sign[g] * oa[0];
    shift_v[g] = v[na] - sign[g] * oa[1];
    return true;
  };
  auto check = [&](int g) {
    for (int i = 0; i < 3; ++i) {
      const Uv& o = prev.z[prev.disk.corner[g][i]];
      const int d = disk.corner[g][i];
      const double vn = sign[g] * o[1] + shift_v[g];
      if (!(std::abs(u[d] - (sign[g] * o[0] + shift_u[g])) <= tol)) return false;
      if (!known[d]) {
        v[d] = vn;
        known[d] = 1;
      } else if (!(std::abs(v[d] - vn) <= tol)) {
        return false;
      }
    }
    return true;
  };
  // Face 0: s from u (its corner pair of widest u span), c = 0 for v.
  {
    int ia = 0, ib = 1;
    double best = -1.0;
    for (int i = 0; i < 3; ++i) {
      const double span = std::abs(prev.z[prev.disk.corner[0][i]][0] - prev.z[prev.disk.corner[0][(i + 1) % 3]][0]);
      if (span > best) best = span, ia = i, ib = (i + 1) % 3;
    }
    const Uv& oa = prev.z[prev.disk.corner[0][ia]];
    const Uv& ob = prev.z[prev.disk.corner[0][ib]];
    const double dot = (u[disk.corner[0][ia]] - u[disk.corner[0][ib]]) * (oa[0] - ob[0]);
    if (!(std::abs(dot) > tol * tol)) return false;
    sign[0] = dot > 0.0 ? 1.0 : -1.0;
    shift_u[0] = u[disk.corner[0][ia]] - sign[0] * oa[0];
    shift_v[0] = 0.0;
    if (!check(0)) return false;
  }
  std::vector<char> seen(nf, 0);
  seen[0] = 1;
  std::vector<int> queue{0};
  for (size_t qi = 0; qi < queue.size(); ++qi) {
    const int f = queue[qi];
    for (int k = 0; k < 3; ++k) {
      const int e = c.face_edges[f][k];
      if (cut[e]) continue;
      const int g = other_face(c, e, f);
      if (seen[g]) continue;
      seen[g] = 1;
      const int ia = corner_of(c, g, c.edge_vertices[e][0]), ib = corner_of(c, g, c.edge_vertices[e][1]);
      if (ia < 0 || ib < 0 || !known[disk.corner[g][ia]] || !known[disk.corner[g][ib]]) return false;
      if (!settle(g, ia, ib) || !check(g)) return false;
      queue.push_back(g);
    }
  }
  if (static_cast<int>(queue.size()) != nf) return false;
  for (int f = 0; f < nf; ++f)  // the corners the walk reached a second time, across uncut edges
    if (!check(f)) return false;
  for (Arc& a : arcs) {
    double sum = 0.0;
    for (const Pair& pr : a.pairs) sum += v[pr.right] - a.sign * v[pr.left];
    a.cv = sum / static_cast<double>(a.pairs.size());
    for (const Pair& pr : a.pairs)
      if (!(std::abs(v[pr.right] - (a.sign * v[pr.left] + a.cv)) <= tol)) return false;
  }
  return true;
}

// alpha: #E_in Hodge-star weights (used by VMethod::Dual only).
Stages run_stages(const Connectivity& conn, const std::vector<double>& len, const std::vector<double>& F,
                  const std::vector<ZeroPoint>& zeros, double tau, double tol, double Fmax, VMethod method,
                  const std::vector<double>& alpha, const std::vector<std::array<int, 3>>& collapsed,
                  const std::vector<Hanging>& hanging, const std::vector<char>& keep,
                  const std::vector<int>& vertex_order, const Stages* reuse = nullptr, VPass pass = VPass::Solve) {
  Stages s;
  s.method = method;
  s.w = build_working(conn, len, F, zeros, collapsed, hanging);
  const Working& w = s.w;
  const Connectivity& wc = w.conn;
  s.cut = cut_graph(w, keep);
  const CutCheck wcut = check_cut(wc, s.cut);
  if (!wcut.is_disk())
    throw SolverError("cut graph: the cut working mesh is not a disk (Euler characteristic " + str(wcut.euler_characteristic) +
                      ", " + str(wcut.components) + " components)");
  for (int v = 0; v < wc.n_vertices; ++v) {
    if (!w.is_zero[v]) continue;
    bool on = false;
    for (int k = wc.star_begin[v]; k < wc.star_begin[v + 1]; ++k) on = on || s.cut[wc.star_spoke[k]];
    if (!on) throw SolverError("cut graph: the zero at working vertex " + str(v) + " is not on the cut");
  }
  s.disk = build_disk(wc, s.cut);

  const UIntegration ui = integrate_u(w, s.disk, s.cut, tau);
  const std::vector<double>& u = ui.u;
  for (int f = 0; f < wc.n_faces; ++f)
    for (int i = 0; i < 3; ++i) {
      const double du = u[s.disk.corner[f][(i + 1) % 3]] - u[s.disk.corner[f][(i + 2) % 3]];
      s.u_residual = std::max(s.u_residual, std::abs(std::abs(du) - w.F[wc.face_edges[f][i]]));
    }
  if (!(s.u_residual <= tol))
    throw SolverError("u integration is inconsistent: residual " + std::to_string(s.u_residual / Fmax) + " of max F" +
                      (ui.ambiguous ? " (after " + str(ui.ambiguous) + " undecided faces)" : ""));
  s.arcs = trace_arcs(w, s.disk, s.cut);
  s.u_transition = u_transitions(w, ui, s.arcs, tau);
  if (!(s.u_transition <= tol))
    throw SolverError("u's seam transition is not constant along an arc: deviation " +
                      std::to_string(s.u_transition / Fmax) + " of max F");
  std::vector<double> v;
  if (method == VMethod::Lsq) {
    double span = 0.0;  // of the earlier run's UVs: the transfer's checks are relative to it
    if (reuse)
      for (const Uv& q : reuse->z) span = std::max({span, std::abs(q[0]), std::abs(q[1])});
    if (pass == VPass::Section) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (double x : u) lo = std::min(lo, x), hi = std::max(hi, x);
      s.section_system = v_system(s.disk, s.arcs);
      v = v_values(s.section_system, any_section(s.section_system, hi - lo), s.arcs);
      s.section_only = true;
    } else if (!(reuse && reuse->method == VMethod::Lsq && !reuse->section_only &&
                 transfer_v(*reuse, w, s.disk, s.cut, u, s.arcs, 1e-11 * span, v))) {
      v = solve_v(w, s.disk, u, s.arcs, vertex_order);
      s.v_solves = 1;
    }
  } else {
    std::vector<double> alpha_w(wc.n_edges, 0.0);  // tripod edges: no dual flux
    std::copy(alpha.begin(), alpha.end(), alpha_w.begin());
    DualV dv = solve_v_dual(w, s.disk, s.cut, u, alpha_w, s.arcs);
    s.dual_closure = dv.closure;
    v = std::move(dv.v);
  }
  set_coordinates(s, u, v);
  s.arc_of_edge.assign(wc.n_edges, -1);
  for (size_t a = 0; a < s.arcs.size(); ++a)
    for (int e : s.arcs[a].edges) s.arc_of_edge[e] = static_cast<int>(a);
  return s;
}

// UV of tripod vertex p (a leaf of the cut: one chart).
Uv tripod_uv(const Stages& s, int p) {
  const Connectivity& wc = s.w.conn;
  const int f = wc.star_face[wc.star_begin[p]];
  return s.z[s.disk.corner[f][corner_of(wc, f, p)]];
}

// The sub-triangle of p's face that does not contain corner x.
int sub_face_opposite(const Connectivity& wc, int p, int x) {
  for (int k = wc.star_begin[p]; k < wc.star_begin[p + 1]; ++k)
    if (corner_of(wc, wc.star_face[k], x) < 0) return wc.star_face[k];
  throw SolverError("working mesh: no sub-triangle of tripod vertex " + str(p) + " avoids vertex " + str(x));
}

// The working face whose corners an input face takes (except at its own anchor): the face
// itself, or for a split face the sub-triangle opposite its anchor.
int source_face(const Working& w, int f) {
  const int p = w.tripod_of_face[f];
  return p < 0 ? f : sub_face_opposite(w.conn, p, w.anchor[p]);
}

// A zero's UV carried around vertex x (a corner of the face of tripod vertex p) into each copy
// of x (disk vertex), starting from the copy after the spoke x - p, whose chart holds p at
// fixed[that copy].  Copies in `fixed` take that value (lsq: it must agree with the carried one
// within tol, else false; tol < 0: no check -- the dual v is not exactly seamless), the others
// the value carried across each cut spoke: by the point reflection about the tripod vertex's UV
// across a slit (the transition of a simple zero's slit), else by the chart change read off the
// two copies of x.  Out: (copy, value), each copy of x once.
bool transport(const Stages& s, int x, int p, const std::map<int, Uv>& fixed, std::vector<std::pair<int, Uv>>& out,
               double tol) {
  const Connectivity& wc = s.w.conn;
  const int b = wc.star_begin[x], n = wc.valence(x);
  int k0 = -1;
  for (int k = 0; k < n; ++k)
    if (wc.star_nbr[b + k] == p) k0 = k;
  if (k0 < 0) throw SolverError("vertex " + str(x) + " is not next to tripod vertex " + str(p));
  auto chart = [&](int k) {
    const int f = wc.star_face[b + k];
    return s.disk.corner[f][corner_of(wc, f, x)];
  };
  out.clear();
  int prev = chart(k0);
  Uv value = fixed.at(prev);
  out.push_back({prev, value});
  for (int j = 1; j <= n; ++j) {
    const int k = (k0 + j) % n, d = chart(k);
    if (d == prev) continue;
    const int a = s.arc_of_edge[wc.star_spoke[b + k]];
    if (a < 0) throw SolverError("vertex " + str(x) + ": a cut spoke without an arc");
    const int nb = wc.star_nbr[b + k];
    Uv next;
    if (nb < static_cast<int>(s.w.anchor.size()) && s.w.anchor[nb] == x) {
      // A slit (tripod vertex or hanging zero vertex nb, one chart): the rotation by 180 degrees
      // about its UV at an odd zero, the identity at an even one (its UV is the fixed point).
      const Uv Q = tripod_uv(s, nb);
      if (s.arcs[a].sign < 0) next = {2.0 * Q[0] - value[0], 2.0 * Q[1] - value[1]};
      else next = value;
    } else {
      const double sg = s.arcs[a].sign;
      next = {s.z[d][0] + sg * (value[0] - s.z[prev][0]), s.z[d][1] + sg * (value[1] - s.z[prev][1])};
    }
    const auto it = fixed.find(d);
    if (it != fixed.end()) {
      if (tol >= 0.0 && std::hypot(next[0] - it->second[0], next[1] - it->second[1]) > tol) return false;
      next = it->second;
    }
    if (j == n) return true;  // back in the first copy (across the slit p - x: x is p's anchor)
    out.push_back({d, next});
    value = next;
    prev = d;
  }
  return true;
}
bool transport(const Stages& s, int x, int p, const Uv& P, std::vector<std::pair<int, Uv>>& out, double tol) {
  const Connectivity& wc = s.w.conn;
  std::map<int, Uv> fixed;
  for (int k = wc.star_begin[x]; k < wc.star_begin[x + 1]; ++k)
    if (wc.star_nbr[k] == p) {
      const int f = wc.star_face[k];
      fixed[s.disk.corner[f][corner_of(wc, f, x)]] = P;
    }
  return transport(s, x, p, fixed, out, tol);
}

// Determinant and K = s1 / s2 of the Jacobian of the triangle (laid out in its own plane from
// its edge lengths, flat_face) -> UV.  False if the triangle is degenerate in its lengths or in UV.
bool face_jacobian(const FlatFace& t, const std::array<Uv, 3>& q, double& det, double& K) {
  // p1 = (l1, 0), p2 = (px, py), py > 0.
  const double l1 = t.p[1][0], px = t.p[2][0], py = t.p[2][1];
  if (!(t.area2 > 0.0) || !(l1 > 0.0) || !(py > 0.0)) return false;
  const double q1u = q[1][0] - q[0][0], q1v = q[1][1] - q[0][1], q2u = q[2][0] - q[0][0], q2v = q[2][1] - q[0][1];
  // J = [q1 q2] [p1 p2]^-1, [p1 p2]^-1 = [[1/l1, -px/(l1 py)], [0, 1/py]].
  const double a = q1u / l1, bb = (q2u - q1u * px / l1) / py;
  const double c = q1v / l1, d = (q2v - q1v * px / l1) / py;
  det = a * d - bb * c;
  const double E = a * a + bb * bb + c * c + d * d;
  const double sum = std::sqrt(E + 2.0 * std::abs(det)), diff = std::sqrt(std::max(0.0, E - 2.0 * std::abs(det)));
  if (!(sum - diff > 0.0) || det == 0.0 || !std::isfinite(sum)) return false;
  K = (sum + diff) / (sum - diff);
  return true;
}

// UV of every anchor corner (per disk vertex) for the anchors in `anchor` (per input face
// zero: its face and anchor vertex), carried around each anchor by transport.
struct AnchorValues {
  std::vector<char> has;
  std::vector<Uv> value;
};
// face_anchor: per split input face zero, (face, anchor); the zeros with skip[i] set are left out.
AnchorValues anchor_values(const Stages& s, const std::vector<std::pair<int, int>>& face_anchor, const std::vector<char>& skip) {
  AnchorValues r;
  r.has.assign(s.disk.n, 0);
  r.value.resize(s.disk.n);
  std::vector<std::pair<int, Uv>> vals;
  for (int i = 0; i < static_cast<int>(face_anchor.size()); ++i) {
    if (skip[i]) continue;
    const int p = s.w.tripod_of_face[face_anchor[i].first];
    transport(s, face_anchor[i].second, p, tripod_uv(s, p), vals, -1.0);
    for (const auto& [d, v] : vals) r.has[d] = 1, r.value[d] = v;
  }
  return r;
}

// What moving the zeros `group` (indices into face_anchor; one zero, or coincident zeros merged
// into one) onto the common corner x does to the input faces around the corners of their faces,
// the other zeros staying on their anchors: (faces that flip or degenerate, largest K).
// Smaller is better.
std::pair<int, double> anchor_score(const Connectivity& conn, const std::vector<double>& len, const Stages& s,
                                    const std::vector<std::pair<int, int>>& face_anchor, const std::vector<int>& group,
                                    int x) {
  const Working& w = s.w;
  const Connectivity& wc = w.conn;
  std::vector<char> moving(face_anchor.size(), 0);
  for (int i : group) moving[i] = 1;
  const AnchorValues others = anchor_values(s, face_anchor, moving);
  const int p0 = w.tripod_of_face[face_anchor[group[0]].first];
  std::vector<std::pair<int, Uv>> mine;
  transport(s, x, p0, tripod_uv(s, p0), mine, -1.0);
  const auto worst_case = std::make_pair(std::numeric_limits<int>::max(), std::numeric_limits<double>::infinity());
  std::map<int, int> zero_of_face;  // split input face -> its index in face_anchor
  for (int j = 0; j < static_cast<int>(face_anchor.size()); ++j) zero_of_face[face_anchor[j].first] = j;
  std::set<int> faces;
  for (int i : group)
    for (int y : conn.face_vertices[face_anchor[i].first])
      for (int k = conn.star_begin[y]; k < conn.star_begin[y + 1]; ++k) faces.insert(conn.star_face[k]);
  int bad = 0;
  double worst = 1.0;
  for (int g : faces) {
    int own_anchor = -1, src = g, pg = -1;
    const auto it = zero_of_face.find(g);
    if (it != zero_of_face.end()) {
      own_anchor = moving[it->second] ? x : face_anchor[it->second].second;
      pg = w.tripod_of_face[g];
      src = sub_face_opposite(wc, pg, own_anchor);
    }
    std::array<Uv, 3> q{};
    for (int c = 0; c < 3; ++c) {
      const int y = conn.face_vertices[g][c];
      if (y == own_anchor) {
        q[c] = tripod_uv(s, pg);
        continue;
      }
      const int ci = corner_of(wc, src, y);
      if (ci < 0) return worst_case;
      const int d = s.disk.corner[src][ci];
      q[c] = others.has[d] ? others.value[d] : s.z[d];
      if (y == x)
        for (const auto& [dv, val] : mine)
          if (dv == d) q[c] = val;
    }
    double det = 0.0, K = 0.0;
    if (!face_jacobian(flat_face(conn, len, g), q, det, K) || det < 0.0) {
      ++bad;
      continue;
    }
    worst = std::max(worst, K);
  }
  return {bad, worst};
}

// The copies of x (disk vertices) in the sub-triangles of tripod vertex p that contain x.
std::vector<int> copies_next_to(const Stages& s, int x, int p) {
  const Connectivity& wc = s.w.conn;
  std::vector<int> out;
  for (int k = wc.star_begin[p]; k < wc.star_begin[p + 1]; ++k) {
    const int f = wc.star_face[k], i = corner_of(wc, f, x);
    if (i >= 0) out.push_back(s.disk.corner[f][i]);
  }
  return out;
}

// Zeros that are one point of the flat metric (Sec. "coincident zeros" of the header): pairs of
// zeros whose supports share an input vertex x (a corner of a zero face, or the zero vertex
// itself) and whose natural coordinates, carried around x into one chart, agree within tol; and
// pairs of zero vertices joined by an input edge whose two ends agree within tol in the chart of
// a face of that edge (a saddle connection of length 0: F on the edge is then 0 too, but F ~ 0
// alone allows a saddle connection of positive length along the leaf, v apart).
// Returns the clusters (union of such pairs) of two or more zeros, members ascending; links gets
// the vertex pairs as (edge, zero i, zero j), i < j, by edge index.
std::vector<std::vector<int>> coincident_clusters(const Connectivity& conn, const Stages& s,
                                                  const std::vector<ZeroPoint>& zeros, double tol,
                                                  std::vector<std::array<int, 3>>& links) {
  const int nz = static_cast<int>(zeros.size());
  auto split = [&](int i) { return zeros[i].in_face && !zeros[i].snapped; };
  auto support = [&](int i) {
    return split(i) ? std::vector<int>(conn.face_vertices[zeros[i].face].begin(), conn.face_vertices[zeros[i].face].end())
                    : std::vector<int>{zeros[i].vertex};
  };
  detail::DisjointSets ds(nz);
  bool any = false;
  links.clear();
  {
    std::map<int, std::vector<int>> at_vertex;  // input vertex -> the (vertex or snapped) zeros there
    for (int i = 0; i < nz; ++i)
      if (!split(i)) at_vertex[zeros[i].vertex].push_back(i);
    for (const auto& [x, here] : at_vertex)  // one point already (a snapped face zero at a zero vertex)
      for (size_t k = 1; k < here.size(); ++k) ds.unite(here[0], here[k]), any = true;
    const Connectivity& wc = s.w.conn;
    for (int e = 0; e < conn.n_edges; ++e) {
      const int a = conn.edge_vertices[e][0], b = conn.edge_vertices[e][1];
      const auto ia = at_vertex.find(a), ib = at_vertex.find(b);
      if (ia == at_vertex.end() || ib == at_vertex.end()) continue;
      // Both ends in one chart: a working face of e (input edges keep their index).
      const int f = wc.edge_faces[e][0];
      const Uv& za = s.z[s.disk.corner[f][corner_of(wc, f, a)]];
      const Uv& zb = s.z[s.disk.corner[f][corner_of(wc, f, b)]];
      if (!(std::hypot(za[0] - zb[0], za[1] - zb[1]) <= tol)) continue;
      for (int i : ia->second)
        for (int j : ib->second) {
          links.push_back({e, std::min(i, j), std::max(i, j)});
          ds.unite(i, j);
          any = true;
        }
    }
  }
  std::vector<std::pair<int, Uv>> vals;
  for (int i = 0; i < nz; ++i) {
    if (!split(i)) continue;  // every other pair has a split face zero i
    const int pi = s.w.tripod_of_face[zeros[i].face];
    const Uv Pi = tripod_uv(s, pi);
    const std::vector<int> si = support(i);
    for (int j = 0; j < nz; ++j) {
      if (j == i || (split(j) && j < i)) continue;
      for (int x : support(j)) {
        if (std::find(si.begin(), si.end(), x) == si.end()) continue;
        // Zero j seen from one copy d of x: P_j next to tripod p_j, or the zero vertex itself.
        int d = -1;
        Uv Pj{};
        if (split(j)) {
          const int pj = s.w.tripod_of_face[zeros[j].face];
          d = copies_next_to(s, x, pj).at(0);
          Pj = tripod_uv(s, pj);
        } else {
          d = copies_next_to(s, x, pi).at(0);
          Pj = s.z[d];
        }
        transport(s, x, pi, Pi, vals, -1.0);
        for (const auto& [dv, val] : vals)
          if (dv == d && std::hypot(val[0] - Pj[0], val[1] - Pj[1]) <= tol) {
            ds.unite(i, j);
            any = true;
          }
      }
    }
  }
  std::vector<std::vector<int>> clusters;
  if (!any) return clusters;
  std::map<int, std::vector<int>> by_root;
  for (int i = 0; i < nz; ++i) by_root[ds.find(i)].push_back(i);
  for (auto& [root, members] : by_root)
    if (members.size() > 1) clusters.push_back(std::move(members));
  std::sort(clusters.begin(), clusters.end());
  return clusters;
}

// Conformal relaxation around the anchors (output stage, on the input mesh).  Moving a zero onto
// its anchor leaves the anchor's rings stretched; here the UVs of the vertices within `rings`
// rings of an anchor (zeros and anchors stay fixed, so do the vertices further out) minimise the
// conformal energy sum_t area_t |grad v - J grad u|^2 (LSCM with a fixed boundary).  Each free
// vertex y has one unknown z_y in a reference chart and every corner of y is
// s_c z_y + c_c, with s_c, c_c its fixed chart change, so the seam transitions stay exact.
// always_free: vertices that are unknowns whatever `rings` is (the hanging zero vertices of
// merged groups, which sit on their group's vertex in natural coordinates).
void relax_anchors(const Connectivity& conn, const std::vector<double>& len, const std::vector<char>& fixed_vertex,
                   const std::vector<int>& anchors, const std::vector<int>& always_free, const std::vector<int>& seam_arc,
                   const std::vector<SeamArc>& arcs, int rings, std::vector<std::array<std::array<double, 2>, 3>>& corner_uv) {
  if ((rings <= 0 || anchors.empty()) && always_free.empty()) return;
  std::vector<int> ring(conn.n_vertices, -1);
  std::vector<int> queue;
  for (int m : anchors) ring[m] = 0, queue.push_back(m);
  for (size_t i = 0; i < queue.size(); ++i) {
    const int v = queue[i];
    if (ring[v] >= rings) continue;
    for (int k = conn.star_begin[v]; k < conn.star_begin[v + 1]; ++k)
      if (ring[conn.star_nbr[k]] < 0) ring[conn.star_nbr[k]] = ring[v] + 1, queue.push_back(conn.star_nbr[k]);
  }
  std::vector<int> unknown(conn.n_vertices, -1);
  std::vector<char> free_anyway(conn.n_vertices, 0);
  for (int v : always_free) free_anyway[v] = 1;
  int n = 0;
  for (int v = 0; v < conn.n_vertices; ++v)
    if ((ring[v] >= 1 && ring[v] <= std::max(rings, 0) && !fixed_vertex[v]) || free_anyway[v]) unknown[v] = n++;
  if (n == 0) return;
  // Chart change of every corner of a free vertex: walk its star, crossing seam spokes.
  std::vector<std::array<double, 3>> sign(conn.n_faces, {1.0, 1.0, 1.0});
  std::vector<std::array<Uv, 3>> offset(conn.n_faces);
  for (int y = 0; y < conn.n_vertices; ++y) {
    if (unknown[y] < 0) continue;
    const int b = conn.star_begin[y], deg = conn.valence(y);
    double sg = 1.0;
    const int f0 = conn.star_face[b];
    const Uv ref = corner_uv[f0][corner_of(conn, f0, y)];
    for (int k = 0; k < deg; ++k) {
      if (k > 0) {
        const int a = seam_arc[conn.star_spoke[b + k]];
        if (a >= 0) sg *= arcs[a].sign;
      }
      const int f = conn.star_face[b + k], i = corner_of(conn, f, y);
      sign[f][i] = sg;
      offset[f][i] = {corner_uv[f][i][0] - sg * ref[0], corner_uv[f][i][1] - sg * ref[1]};
    }
    const int a0 = seam_arc[conn.star_spoke[b]];
    if ((a0 >= 0 ? sg * arcs[a0].sign : sg) != 1.0)
      throw SolverError("relaxation: the seam signs around vertex " + str(y) + " do not close (a zero off the seam?)");
  }
  // Residual per face: sqrt(area) (grad v - J grad u) in the face's own frame, 2 rows.
  std::vector<Eigen::Triplet<double>> mt;
  std::vector<double> rhs;
  int row = 0;
  for (int f = 0; f < conn.n_faces; ++f) {
    const auto& fv = conn.face_vertices[f];
    if (unknown[fv[0]] < 0 && unknown[fv[1]] < 0 && unknown[fv[2]] < 0) continue;
    const FlatFace t = flat_face(conn, len, f);
    const double a2 = t.area2;
    const auto& p = t.p;
    const double w = std::sqrt(0.5 * a2);
    double g[3][2];
    for (int i = 0; i < 3; ++i) {
      // grad phi_i = rot90(p_{i+2} - p_{i+1}) / (2 A), counter-clockwise.
      const double ex = p[(i + 2) % 3][0] - p[(i + 1) % 3][0], ey = p[(i + 2) % 3][1] - p[(i + 1) % 3][1];
      g[i][0] = -ey / a2, g[i][1] = ex / a2;
    }
    // r_x = sum_i g_ix v_i + g_iy u_i,  r_y = sum_i g_iy v_i - g_ix u_i.
    double cst[2] = {0.0, 0.0};
    for (int i = 0; i < 3; ++i) {
      const double cu[2] = {w * g[i][1], -w * g[i][0]};  // coefficients of u_i in r_x, r_y
      const double cv[2] = {w * g[i][0], w * g[i][1]};   // coefficients of v_i
      const int uk = unknown[fv[i]];
      const Uv val = uk >= 0 ? offset[f][i] : corner_uv[f][i];
      for (int r = 0; r < 2; ++r) {
        cst[r] += cu[r] * val[0] + cv[r] * val[1];
        if (uk >= 0) {
          mt.emplace_back(row + r, 2 * uk, cu[r] * sign[f][i]);
          mt.emplace_back(row + r, 2 * uk + 1, cv[r] * sign[f][i]);
        }
      }
    }
    rhs.push_back(-cst[0]);
    rhs.push_back(-cst[1]);
    row += 2;
  }
  Eigen::SparseMatrix<double> M(row, 2 * n);
  M.setFromTriplets(mt.begin(), mt.end());
  const Eigen::Map<const Eigen::VectorXd> b(rhs.data(), row);
  const Eigen::SparseMatrix<double> Mt = M.transpose();
  const Eigen::SparseMatrix<double> A = Mt * M;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  if (ldlt.info() != Eigen::Success) throw SolverError("relaxation: factorisation failed");
  const Eigen::VectorXd x = ldlt.solve(Mt * b);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) throw SolverError("relaxation: the solution is not finite");
  for (int f = 0; f < conn.n_faces; ++f)
    for (int i = 0; i < 3; ++i) {
      const int uk = unknown[conn.face_vertices[f][i]];
      if (uk < 0) continue;
      corner_uv[f][i] = {sign[f][i] * x[2 * uk] + offset[f][i][0], sign[f][i] * x[2 * uk + 1] + offset[f][i][1]};
    }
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
  detail::DisjointSets ds(conn.n_faces);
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
  if (static_cast<int>(mesh.n_edges()) != conn.n_edges) throw InvalidInput("uv_metrics: the connectivity does not describe the mesh");
  return uv_metrics(conn, edge_lengths(mesh, conn), corner_uv, arcs);
}

UvMetrics uv_metrics(const Connectivity& conn, const std::vector<double>& lengths,
                     const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, const std::vector<SeamArc>& arcs) {
  if (static_cast<int>(corner_uv.size()) != conn.n_faces)
    throw InvalidInput("uv_metrics: " + str(static_cast<int>(corner_uv.size())) + " UV faces for " + str(conn.n_faces) + " faces");
  if (static_cast<int>(lengths.size()) != conn.n_edges)
    throw InvalidInput("uv_metrics: " + str(static_cast<int>(lengths.size())) + " edge lengths for " + str(conn.n_edges) + " edges");
  UvMetrics m;
  const int nf = conn.n_faces;
  std::vector<double> K(nf), det(nf), area3(nf), areauv(nf);
  double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
  int positive = 0, negative = 0;
  for (int f = 0; f < nf; ++f) {
    const auto& q = corner_uv[f];
    for (const auto& z : q) {
      if (!std::isfinite(z[0]) || !std::isfinite(z[1])) throw SolverError("uv_metrics: face " + str(f) + " has a non-finite UV");
      umin = std::min(umin, z[0]), umax = std::max(umax, z[0]), vmin = std::min(vmin, z[1]), vmax = std::max(vmax, z[1]);
    }
    const FlatFace t = flat_face(conn, lengths, f);
    double dt = 0.0;
    if (!face_jacobian(t, q, dt, K[f]))
      throw SolverError("uv_metrics: face " + str(f) + " is degenerate (in its edge lengths or in UV)");
    det[f] = dt;
    area3[f] = 0.5 * t.area2;
    areauv[f] = 0.5 * std::abs((q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]));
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

namespace {

// The natural coordinates on conn with edge lengths len (validated by the caller: #E positive
// lengths, every face a triangle) and vertex positions (#V, for ZeroPoint::position only).
NaturalCoordsResult natural_coordinates_on(const Connectivity& conn, const std::vector<double>& len,
                                           const std::vector<std::array<double, 3>>& positions,
                                           const std::vector<double>& F, const std::vector<Singularity>& zeros, double tau,
                                           const NaturalCoordsOptions& opts) {
  using Point = std::array<double, 3>;
  auto point = [&](int v) -> const Point& { return positions[v]; };
  // ---- validation -----------------------------------------------------------------------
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
  std::vector<char> keep(conn.n_edges, 0);
  for (int e : opts.uncut_edges) {
    if (e < 0 || e >= conn.n_edges) throw InvalidInput("uncut edge " + str(e) + " is not an edge of the mesh");
    keep[e] = 1;
  }
  const Classification cls = classify(conn, F, tau);
  if (cls.invalid_faces > 0) throw InvalidInput("the foliation breaks a triangle inequality on " + str(cls.invalid_faces) + " faces");
  for (const auto& p : cls.poles)
    if (p.is_face || p.index != 1 || !opts.vertex_poles_as_cones)
      throw InvalidInput("the foliation has " + str(static_cast<int>(cls.poles.size())) + " poles (" +
                         (p.is_face ? "face " : "vertex ") + str(p.id) + ", index " + str(p.index) +
                         (opts.vertex_poles_as_cones ? "; only one-prong vertex poles, index 1, can be cone points)"
                                                     : "); natural coordinates need a pole-free harmonic foliation"));
  {
    // With vertex_poles_as_cones the poles are cone points like the zeros (checked above: vertex ones).
    auto key = [](const Singularity& s) { return std::make_tuple(s.is_face, s.id, s.index); };
    std::set<std::tuple<bool, int, int>> given, found;
    for (const auto& s : zeros) given.insert(key(s));
    for (const auto& s : cls.zeros) found.insert(key(s));
    for (const auto& s : cls.poles) found.insert(key(s));
    const int expected = static_cast<int>(cls.zeros.size() + cls.poles.size());
    if (given != found || given.size() != zeros.size())
      throw InvalidInput("the zeros given (" + str(static_cast<int>(zeros.size())) + ") are not the zeros of the foliation (" +
                         str(expected) + (cls.poles.empty() ? "" : " with its poles") + " found with this tau)");
  }

  if (!(opts.coincidence_tolerance >= 0.0)) throw InvalidInput("natural_coordinates: coincidence_tolerance must be >= 0");
  // Hodge-star weights for the dual v: the ones F is harmonic for.
  std::vector<double> alpha;
  if (opts.v_method == VMethod::Dual) {
    if (!opts.dual_weights.empty()) {
      if (static_cast<int>(opts.dual_weights.size()) != conn.n_edges)
        throw InvalidInput("natural_coordinates: " + str(static_cast<int>(opts.dual_weights.size())) + " dual weights for " +
                           str(conn.n_edges) + " edges");
      for (int e = 0; e < conn.n_edges; ++e)
        if (!(std::isfinite(opts.dual_weights[e]) && opts.dual_weights[e] > 0.0))
          throw InvalidInput("dual weight of edge " + str(e) + " is not positive and finite");
      alpha = opts.dual_weights;
    } else {
      // As `foliate` does by default (FoliateOptions::min_cotan_weight_ratio = 1e-3).
      alpha = cotan_weights_from_lengths(conn, len);
      double mean_abs = 0.0;
      for (double a : alpha) mean_abs += std::abs(a);
      mean_abs /= std::max(1, conn.n_edges);
      for (double& a : alpha)
        if (!(a > 0.0)) a = 1e-3 * mean_abs;
    }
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
    z.position = point(z.vertex);
    anchored[z.vertex] = 1;
  }
  // Face zeros: exact position by the Gergonne rule; snapped ones first (they may share a vertex
  // with another zero: it is then a zero of higher order), then anchors by the tripod rule.
  for (size_t i = 0; i < zeros.size(); ++i) {
    ZeroPoint& z = out.zeros[i];
    if (!z.in_face) continue;
    z.face = zeros[i].id;
    z.tripod = tripod_values(conn, F, z.face);
    if (!(std::max({z.tripod[0], z.tripod[1], z.tripod[2]}) > 0.0))
      throw InvalidInput("zero face " + str(z.face) + " is degenerate (all its values are 0)");
    int smallest = 0;
    for (int k = 1; k < 3; ++k)
      if (z.tripod[k] < z.tripod[smallest]) smallest = k;
    Point p{0.0, 0.0, 0.0};
    if (z.tripod[smallest] <= opts.zero_snap_tolerance * Fmax) {
      z.snapped = true;
      z.vertex = conn.face_vertices[z.face][smallest];
      z.barycentric = {0.0, 0.0, 0.0};
      z.barycentric[smallest] = 1.0;
      p = point(z.vertex);
    } else {
      // Gergonne rule: barycentric (1/x_i : 1/x_j : 1/x_k).
      const double s = 1.0 / z.tripod[0] + 1.0 / z.tripod[1] + 1.0 / z.tripod[2];
      for (int k = 0; k < 3; ++k) {
        z.barycentric[k] = (1.0 / z.tripod[k]) / s;
        for (int j = 0; j < 3; ++j) p[j] += point(conn.face_vertices[z.face][k])[j] * z.barycentric[k];
      }
    }
    z.position = p;
  }
  for (const auto& z : out.zeros)
    if (z.snapped) anchored[z.vertex] = 1;
  const std::vector<char> zero_vertex = anchored;  // input vertices holding a (vertex or snapped) zero
  auto split = [&](int i) { return out.zeros[i].in_face && !out.zeros[i].snapped; };
  auto tripod_anchor = [&](ZeroPoint& z) {
    int best = -1;
    for (int k = 0; k < 3; ++k)
      if (!anchored[conn.face_vertices[z.face][k]] && (best < 0 || z.tripod[k] < z.tripod[best])) best = k;
    if (best < 0) throw SolverError("zero face " + str(z.face) + ": every corner already holds a zero");
    z.vertex = conn.face_vertices[z.face][best];
    anchored[z.vertex] = 1;
  };
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i)
    if (split(i)) tripod_anchor(out.zeros[i]);

  // ---- stages 1-4 --------------------------------------------------------------------------
  const double tol = opts.consistency_tolerance * Fmax;
  // Coincidences (stage 5) are forced by the seam constraints, whatever the energy (the header),
  // so they are found on some v that meets them (VPass::Section, no solve); the lsq v is solved
  // once the merges are known, on the problem they make.
  Stages st = run_stages(conn, len, F, out.zeros, tau, tol, Fmax, VMethod::Lsq, alpha, {}, {}, keep, opts.vertex_order,
                         nullptr, opts.merge_coincident_zeros && opts.reuse_v_solve ? VPass::Section : VPass::Solve);

  // ---- coincident zeros: one zero of the summed index at one input vertex -----------------
  // Each group is placed at one input vertex: the face zeros of a group share their anchor.
  struct Group {
    std::vector<int> members;  // indices into out.zeros
    std::vector<int> faces;    // the split face zeros among them (indices into out.zeros)
    int fixed = -1;            // a zero vertex of the group: the group sits there
    std::vector<int> candidates;  // input vertices it may sit at (when not fixed)
    std::vector<Hanging> hanging;  // zero vertices only: the members other than `fixed`
  };
  std::vector<Group> groups;
  std::vector<int> group_of(out.zeros.size(), -1);
  auto not_merged = [&](const std::vector<int>& cl, const std::string& why) {
    std::string ids;
    for (int i : cl) ids += (ids.empty() ? "" : ", ") + str(i);
    out.warnings.push_back("zeros " + ids + " coincide in natural coordinates but are not merged (" + why +
                           "): faces between them may collapse");
  };
  if (opts.merge_coincident_zeros) {
    std::vector<std::array<int, 3>> links;  // (edge, zero, zero): zero vertices with coincident ends
    for (const auto& cl : coincident_clusters(conn, st, out.zeros, opts.coincidence_tolerance * st.uv_scale, links)) {
      Group g;
      g.members = cl;
      std::vector<int> at_vertex;
      for (int i : cl) (split(i) ? g.faces : at_vertex).push_back(i);
      if (g.faces.empty()) {
        // Zero vertices only, joined by saddle connections of length 0.  The group sits at a
        // member joined to every other one by such an edge; the others hang on the cut by that
        // edge (the lowest index if several), like tripod vertices on their anchor.  Among those
        // members, the one of highest valence (then the lowest vertex index): its ring has to
        // wrap the merged cone, (2 - index) pi, with every ring edge subtending less than pi.
        std::set<int> vertices;
        for (int i : cl) vertices.insert(out.zeros[i].vertex);
        auto link_edge = [&](int x, int y) {  // lowest coincident edge joining vertices x and y
          int best = -1;
          for (const auto& [e, i, j] : links) {
            const int vi = out.zeros[i].vertex, vj = out.zeros[j].vertex;
            if (((vi == x && vj == y) || (vi == y && vj == x)) && (best < 0 || e < best)) best = e;
          }
          return best;
        };
        // A snapped face zero stays at a corner of its face: its vertex comes first.
        std::set<int> snapped_at;
        for (int i : cl)
          if (out.zeros[i].snapped) snapped_at.insert(out.zeros[i].vertex);
        int root = -1;
        auto key = [&](int x) { return std::make_pair(static_cast<int>(snapped_at.count(x)), conn.valence(x)); };
        for (int x : vertices) {
          bool joined = true;
          for (int y : vertices)
            if (y != x && link_edge(x, y) < 0) joined = false;
          if (!joined) continue;
          if (root < 0 || key(x) > key(root)) root = x;
        }
        if (root < 0) {
          not_merged(cl, "no one of them is joined to all the others by an edge");
          continue;
        }
        if (snapped_at.size() > 1 || (snapped_at.size() == 1 && !snapped_at.count(root))) {
          not_merged(cl, "a snapped face zero would leave its face");
          continue;
        }
        g.fixed = root;
        for (int y : vertices)
          if (y != root) g.hanging.push_back({y, root, link_edge(root, y)});
        for (int i : cl) group_of[i] = static_cast<int>(groups.size());
        groups.push_back(std::move(g));
        continue;
      }
      // The vertices common to every split face of the group.
      std::vector<int> common(conn.face_vertices[out.zeros[g.faces[0]].face].begin(),
                              conn.face_vertices[out.zeros[g.faces[0]].face].end());
      for (int i : g.faces) {
        const auto& fv = conn.face_vertices[out.zeros[i].face];
        common.erase(std::remove_if(common.begin(), common.end(),
                                    [&](int x) { return std::find(fv.begin(), fv.end(), x) == fv.end(); }),
                     common.end());
      }
      std::string why;
      if (at_vertex.size() > 1) {
        why = "two of them are vertex zeros";
      } else if (at_vertex.size() == 1) {
        g.fixed = out.zeros[at_vertex[0]].vertex;
        if (std::find(common.begin(), common.end(), g.fixed) == common.end()) why = "the zero vertex is not a corner of every zero face";
      } else {
        for (int x : common)
          if (!zero_vertex[x]) g.candidates.push_back(x);
        if (g.candidates.empty()) why = "their zero faces share no free vertex";
      }
      if (!why.empty()) {
        not_merged(cl, why);
        continue;
      }
      for (int i : cl) group_of[i] = static_cast<int>(groups.size());
      groups.push_back(std::move(g));
    }
  }
  // Every other split face zero is a group of its own.
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) {
    if (!split(i) || group_of[i] >= 0) continue;
    Group g;
    g.members = {i};
    g.faces = {i};
    g.candidates.assign(conn.face_vertices[out.zeros[i].face].begin(), conn.face_vertices[out.zeros[i].face].end());
    group_of[i] = static_cast<int>(groups.size());
    groups.push_back(std::move(g));
  }
  // Merged groups first: the zero is one point, so the members' tripod vertices move to it --
  // for two zero faces on an edge (a, b), the point of the edge where their prongs meet, x_a from
  // a and x_b from b in transverse measure (the tangency point of the Gergonne cevians); for a
  // zero vertex of the group, that vertex -- and the group sits at the vertex nearest to it in
  // the flat metric (the smallest tripod values: the zero moves least).  Then the single zeros,
  // again by the tripod rule around them.
  std::vector<int> old_anchor(out.zeros.size(), -1);
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) old_anchor[i] = out.zeros[i].vertex;
  anchored = zero_vertex;
  auto place = [&](Group& g, int x) {
    for (int i : g.faces) out.zeros[i].vertex = x;
    anchored[x] = 1;
  };
  std::vector<std::array<int, 3>> collapsed;  // sub-triangles of zero area (see below)
  std::vector<Hanging> hanging;  // of every zero-vertex group
  for (Group& g : groups) {
    if (g.members.size() < 2) continue;
    if (g.faces.empty()) {
      // One zero at the group's vertex: every member reports it, there.
      for (int i : g.members) out.zeros[i].vertex = g.fixed, out.zeros[i].position = point(g.fixed);
      hanging.insert(hanging.end(), g.hanging.begin(), g.hanging.end());
      continue;
    }
    int x = g.fixed;
    if (x < 0) {
      double best = std::numeric_limits<double>::infinity();
      for (int y : g.candidates) {
        double sum = 0.0;
        for (int i : g.faces) sum += out.zeros[i].tripod[corner_of(conn, out.zeros[i].face, y)];
        if (sum < best) best = sum, x = y;
      }
    }
    place(g, x);
    // The shared edge of two merged zero faces, if that is what the group is.
    // Found by edge index: two faces sharing two vertices need not share an edge (several edges
    // may join them).  (ea, eb) is counter-clockwise in the first face.
    int ea = -1, eb = -1;
    if (g.fixed < 0 && g.faces.size() == 2) {
      const int g0 = out.zeros[g.faces[0]].face, g1 = out.zeros[g.faces[1]].face;
      for (int k = 0; k < 3; ++k) {
        const auto& fe1 = conn.face_edges[g1];
        if (std::find(fe1.begin(), fe1.end(), conn.face_edges[g0][k]) != fe1.end())
          ea = conn.face_vertices[g0][(k + 1) % 3], eb = conn.face_vertices[g0][(k + 2) % 3];
      }
    }
    Point P = point(x);
    double ta = 0.0;  // the merged point's share of b on the edge a - b
    if (ea >= 0) {
      const ZeroPoint& z0 = out.zeros[g.faces[0]];
      const double xa = z0.tripod[corner_of(conn, z0.face, ea)], xb = z0.tripod[corner_of(conn, z0.face, eb)];
      ta = xa / (xa + xb);
      for (int j = 0; j < 3; ++j) P[j] = point(ea)[j] * (1.0 - ta) + point(eb)[j] * ta;
    }
    for (int i : g.faces) {
      ZeroPoint& z = out.zeros[i];
      z.position = P;
      z.barycentric = {0.0, 0.0, 0.0};
      const auto& fv = conn.face_vertices[z.face];
      if (ea >= 0) {
        z.barycentric[corner_of(conn, z.face, ea)] = 1.0 - ta;
        z.barycentric[corner_of(conn, z.face, eb)] = ta;
        collapsed.push_back({z.face, ea, eb});
      } else {
        z.barycentric[corner_of(conn, z.face, x)] = 1.0;
        for (int y : fv)
          if (y != x) collapsed.push_back({z.face, x, y});
      }
    }
  }
  for (Group& g : groups)
    if (g.members.size() == 1) tripod_anchor(out.zeros[g.faces[0]]);

  // ---- the lsq v, on the merged problem ------------------------------------------------------
  // The anchors st's cut was made with, for the last run below.
  std::vector<int> st_anchor = old_anchor;
  bool st_merged = false;  // st has the merges' collapsed faces and hanging vertices
  if (st.section_only) {
    if (collapsed.empty() && hanging.empty()) {
      solve_in_place(st, opts.vertex_order);  // nothing merged: the same problem, on the same cut
    } else {
      st = run_stages(conn, len, F, out.zeros, tau, tol, Fmax, VMethod::Lsq, alpha, collapsed, hanging, keep,
                      opts.vertex_order);
      for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) st_anchor[i] = out.zeros[i].vertex;
      st_merged = true;
    }
  }
  out.v_solves = st.v_solves;

  // ---- the places that distort their neighbourhood least ----------------------------------
  {
    // Two sweeps of a greedy choice, each group against the others' current places.
    std::vector<int> which;  // index in face_anchor -> index in out.zeros
    std::vector<int> slot(out.zeros.size(), -1);
    std::vector<std::pair<int, int>> face_anchor;
    for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i)
      if (split(i)) {
        slot[i] = static_cast<int>(which.size());
        which.push_back(i);
        face_anchor.push_back({out.zeros[i].face, out.zeros[i].vertex});
      }
    for (int sweep = 0; sweep < 2; ++sweep)
      for (Group& g : groups) {
        if (g.members.size() > 1) continue;
        std::vector<int> members;
        for (int i : g.faces) members.push_back(slot[i]);
        const int cur = out.zeros[g.faces[0]].vertex;
        int best = cur;
        auto best_score = anchor_score(conn, len, st, face_anchor, members, cur);
        for (int x : g.candidates) {
          if (x == cur || anchored[x]) continue;
          const auto score = anchor_score(conn, len, st, face_anchor, members, x);
          if (score < best_score) best_score = score, best = x;
        }
        if (best != cur) {
          anchored[cur] = 0;
          place(g, best);
          for (int m : members) face_anchor[m].second = best;
        }
      }
  }
  bool changed = false;
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) changed = changed || out.zeros[i].vertex != st_anchor[i];
  // The working mesh has the same connectivity and F; the tripod edges on the cut change (u is
  // the same function in other charts), and merged tripod vertices moved to their one point.
  // The sub-triangles between that point and the shared edge (or the merged zero vertex) are
  // segments in the flat metric (a saddle connection of length 0): no v energy there.  The
  // coincidences stay: the holonomy forces them.
  // Where only single zeros' anchors moved, the lsq problem is the same and its v is carried over
  // (transfer_v) instead of solved again.
  if (changed || (!st_merged && (!collapsed.empty() || !hanging.empty())) || opts.v_method != VMethod::Lsq) {
    st = run_stages(conn, len, F, out.zeros, tau, tol, Fmax, opts.v_method, alpha, collapsed, hanging, keep,
                    opts.vertex_order, opts.reuse_v_solve ? &st : nullptr);
    out.v_solves += st.v_solves;
  }
  const Working& w = st.w;
  const Connectivity& wc = w.conn;
  const Disk& disk = st.disk;
  const std::vector<Uv>& z = st.z;
  const std::vector<Arc>& arcs = st.arcs;
  out.working_vertices = wc.n_vertices;
  out.working_faces = wc.n_faces;
  out.u_integration_residual = st.u_residual / Fmax;
  out.u_transition_error = st.u_transition / Fmax;
  out.dual_closure_residual = st.dual_closure;
  // The lsq map is exactly seamless: a zero's UV must come back to itself around its anchor.
  const double check_tol = st.method == VMethod::Lsq ? 1e-9 * st.uv_scale : -1.0;

  // ---- output on the input mesh -------------------------------------------------------------
  // Each group's corners at its vertex x take the zero's UV, carried chart to chart around x.
  // The copies of x next to a member's tripod vertex (both sides of its slit) hold that zero
  // exactly; copies shared by several members are one value (bit-identical across the input
  // edges between their faces).
  std::vector<char> has_anchor_value(disk.n, 0);
  std::vector<Uv> anchor_value(disk.n);
  std::vector<Uv> corner_value(out.zeros.size());  // split face zero: UV of its face's corner at x
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) {
    ZeroPoint& zp = out.zeros[i];
    if (split(i)) continue;
    const int f = wc.star_face[wc.star_begin[zp.vertex]];
    zp.uv = z[disk.corner[f][corner_of(wc, f, zp.vertex)]];
  }
  for (const Group& g : groups) {
    const int x = g.faces.empty() ? g.fixed : out.zeros[g.faces[0]].vertex;
    // The group's slits: the working vertex hanging on x (a member's tripod vertex, or a hanging
    // zero vertex) and the copies of x on its two sides.
    std::vector<std::pair<int, std::vector<int>>> slits;
    for (int i : g.faces) {
      const int p = w.tripod_of_face[out.zeros[i].face];
      slits.push_back({p, copies_next_to(st, x, p)});
    }
    for (const Hanging& h : g.hanging) {
      std::vector<int> cs;
      for (int f : wc.edge_faces[h.edge]) cs.push_back(disk.corner[f][corner_of(wc, f, x)]);
      slits.push_back({h.vertex, cs});
    }
    // Classes of copies of x joined by a slit (its two sides).  Each class is one value: the mean
    // of the members' UVs next to it (and of the zero vertex's copies in it); they agree to
    // rounding for lsq (checked), to the dual's seam error for the dual.
    std::map<int, int> parent;
    std::function<int(int)> find = [&](int d) { return parent[d] == d ? d : parent[d] = find(parent[d]); };
    for (int k = wc.star_begin[x]; k < wc.star_begin[x + 1]; ++k) {
      const int f = wc.star_face[k];
      const int d = disk.corner[f][corner_of(wc, f, x)];
      parent[d] = d;
    }
    for (const auto& [p, cs] : slits)
      for (int d : cs) {
        if (!parent.count(d)) throw SolverError("anchor " + str(x) + ": a copy next to its zero is not around it");
        const int a = find(cs[0]), b = find(d);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    std::map<int, std::vector<Uv>> samples;  // class root -> UVs of the zero seen from it
    for (const auto& [p, cs] : slits) samples[find(cs[0])].push_back(tripod_uv(st, p));
    if (g.fixed >= 0)
      for (const auto& [d, root] : parent)
        if (samples.count(find(d))) samples[find(d)].push_back(z[d]);
    std::map<int, Uv> fixed;  // copy -> its class value
    for (const auto& [root, uvs] : samples) {
      Uv C{0.0, 0.0};
      for (const Uv& q : uvs) C[0] += q[0] / uvs.size(), C[1] += q[1] / uvs.size();
      for (const Uv& q : uvs)
        if (check_tol >= 0.0 && std::hypot(q[0] - C[0], q[1] - C[1]) > check_tol)
          throw SolverError("zeros merged at vertex " + str(x) + " do not coincide in natural coordinates");
      for (const auto& [d, r] : parent)
        if (find(d) == root) fixed[d] = C;
    }
    std::map<int, Uv> val = fixed;  // every copy of x -> UV of the group's zero seen from it
    if (g.fixed >= 0) {
      for (const auto& [d, r] : parent)
        if (!val.count(d)) val[d] = z[d];
    } else {
      std::vector<std::pair<int, Uv>> values;
      if (!transport(st, x, w.tripod_of_face[out.zeros[g.faces[0]].face], fixed, values, check_tol))
        throw SolverError("anchor " + str(x) + ": the seam transitions around it do not fix its zero");
      for (const auto& [d, v] : values) val[d] = v;
    }
    for (int i : g.faces) {
      const Uv C = fixed.at(copies_next_to(st, x, w.tripod_of_face[out.zeros[i].face])[0]);
      corner_value[i] = C;
      out.zeros[i].uv = C;
    }
    if (g.faces.empty()) {  // a zero-vertex group: one UV for all members, seen from the first slit
      const int f0 = wc.star_face[wc.star_begin[x]];
      const Uv C = slits.empty() ? z[disk.corner[f0][corner_of(wc, f0, x)]] : fixed.at(slits[0].second[0]);
      for (int i : g.members) out.zeros[i].uv = C;
    }
    for (const auto& [d, v] : val) {
      has_anchor_value[d] = 1;
      anchor_value[d] = v;
    }
  }

  out.corner_uv.resize(conn.n_faces);
  std::vector<int> zero_of_split_face(conn.n_faces, -1);
  for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i)
    if (split(i)) zero_of_split_face[out.zeros[i].face] = i;
  for (int f = 0; f < conn.n_faces; ++f) {
    const int p = w.tripod_of_face[f];
    const int anchor = p >= 0 ? w.anchor[p] : -1, sub = source_face(w, f);
    for (int i = 0; i < 3; ++i) {
      const int x = conn.face_vertices[f][i];
      if (x == anchor) {
        out.corner_uv[f][i] = corner_value[zero_of_split_face[f]];
        continue;
      }
      const int ci = corner_of(wc, sub, x);
      if (ci < 0) throw SolverError("output: input face " + str(f) + " has no working corner at vertex " + str(x));
      const int d = disk.corner[sub][ci];
      out.corner_uv[f][i] = has_anchor_value[d] ? anchor_value[d] : z[d];
    }
  }
  for (int d = 0; d < disk.n; ++d)
    if (has_anchor_value[d])
      out.anchor_shift_max = std::max(out.anchor_shift_max, std::hypot(anchor_value[d][0] - z[d][0], anchor_value[d][1] - z[d][1]));
  out.anchor_shift_max /= st.uv_scale;

  // The zeros of the output map: one per group (members' indices summed), one per other zero.
  {
    std::vector<char> listed(out.zeros.size(), 0);
    for (int i = 0; i < static_cast<int>(out.zeros.size()); ++i) {
      if (listed[i]) continue;
      OutputZero oz;
      oz.members = group_of[i] >= 0 ? groups[group_of[i]].members : std::vector<int>{i};
      oz.vertex = out.zeros[i].vertex;
      oz.index = 0;
      for (int m : oz.members) {
        oz.index += out.zeros[m].index;
        listed[m] = 1;
        out.zeros[m].output_zero = static_cast<int>(out.output_zeros.size());
      }
      // A zero vertex of the group carries the UV (its own); else the first face zero's.
      oz.uv = out.zeros[oz.members[0]].uv;
      for (int m : oz.members)
        if (!split(m)) oz.uv = out.zeros[m].uv;
      out.output_zeros.push_back(std::move(oz));
    }
  }

  // Seam: working cut edges that are input edges, except the slits: the tripod edges p - m and
  // the edges a hanging zero vertex hangs by (its two sides hold the group's UV at the group's
  // vertex, and the hanging vertex has one chart, so the two faces agree across it).
  std::vector<char> hanging_edge(conn.n_edges, 0);
  for (const Hanging& h : hanging) hanging_edge[h.edge] = 1;
  out.seam_arc_of_edge.assign(conn.n_edges, -1);
  for (const Arc& a : arcs) {
    SeamArc s;
    s.sign = a.sign;
    s.offset = {a.cu, a.cv};
    for (size_t i = 0; i < a.edges.size(); ++i) {
      if (a.edges[i] >= conn.n_edges || hanging_edge[a.edges[i]]) continue;  // p - m, or a hanging vertex's edge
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
  if (!out.cut.is_disk()) throw SolverError("the seam does not cut the input mesh into a disk");

  // ---- conformal relaxation around the anchors ------------------------------------------
  {
    // A hanging zero vertex sits on its group's vertex in natural coordinates (the faces of its
    // edge are segments there): it is always an unknown, whatever anchor_relax_rings is.
    std::vector<char> fixed(conn.n_vertices, 0);
    std::vector<int> anchors, always_free;
    for (const auto& zp : out.zeros) {
      fixed[zp.vertex] = 1;
      if (zp.in_face && !zp.snapped) anchors.push_back(zp.vertex);
    }
    for (const Hanging& h : hanging) {
      anchors.push_back(h.anchor);
      always_free.push_back(h.vertex);
    }
    relax_anchors(conn, len, fixed, anchors, always_free, out.seam_arc_of_edge, out.seam_arcs, opts.anchor_relax_rings,
                  out.corner_uv);
  }

  // ---- metrics, with the orientation that makes most faces positive -----------------------
  out.metrics = uv_metrics(conn, len, out.corner_uv, out.seam_arcs);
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

}  // namespace

NaturalCoordsResult natural_coordinates(const TriMesh& mesh, const Connectivity& conn, const std::vector<double>& F,
                                        const std::vector<Singularity>& zeros, double tau,
                                        const NaturalCoordsOptions& opts) {
  if (static_cast<int>(mesh.n_vertices()) != conn.n_vertices || static_cast<int>(mesh.n_faces()) != conn.n_faces ||
      static_cast<int>(mesh.n_edges()) != conn.n_edges)
    throw InvalidInput("natural_coordinates: the connectivity does not describe the mesh");
  std::vector<std::array<double, 3>> positions(conn.n_vertices);
  for (int v = 0; v < conn.n_vertices; ++v) {
    const auto& p = mesh.point(OpenMesh::VertexHandle(v));
    positions[v] = {p[0], p[1], p[2]};
  }
  // The 3D triangles satisfy their triangle inequalities (up to rounding): no check, as before.
  return natural_coordinates_on(conn, edge_lengths(mesh, conn), positions, F, zeros, tau, opts);
}

NaturalCoordsResult natural_coordinates(const Connectivity& conn, const std::vector<double>& lengths,
                                        const std::vector<std::array<double, 3>>& positions,
                                        const std::vector<double>& F, const std::vector<Singularity>& zeros, double tau,
                                        const NaturalCoordsOptions& opts) {
  if (static_cast<int>(lengths.size()) != conn.n_edges)
    throw InvalidInput("natural_coordinates: " + str(static_cast<int>(lengths.size())) + " edge lengths for " +
                       str(conn.n_edges) + " edges");
  if (static_cast<int>(positions.size()) != conn.n_vertices)
    throw InvalidInput("natural_coordinates: " + str(static_cast<int>(positions.size())) + " positions for " +
                       str(conn.n_vertices) + " vertices");
  if (static_cast<int>(conn.face_edges.size()) != conn.n_faces || static_cast<int>(conn.edge_faces.size()) != conn.n_edges ||
      static_cast<int>(conn.star_begin.size()) != conn.n_vertices + 1)
    throw InvalidInput("natural_coordinates: the connectivity arrays do not match its counts");
  for (int e = 0; e < conn.n_edges; ++e) {
    if (!(std::isfinite(lengths[e]) && lengths[e] > 0.0))
      throw InvalidInput("natural_coordinates: the length of edge " + str(e) + " is not positive and finite");
    if (conn.edge_vertices[e][0] == conn.edge_vertices[e][1])
      throw InvalidInput("natural_coordinates: edge " + str(e) + " joins vertex " + str(conn.edge_vertices[e][0]) + " to itself");
  }
  for (int f = 0; f < conn.n_faces; ++f) {
    const double a = lengths[conn.face_edges[f][0]], b = lengths[conn.face_edges[f][1]], c = lengths[conn.face_edges[f][2]];
    if (!(a < b + c && b < a + c && c < a + b))
      throw InvalidInput("natural_coordinates: face " + str(f) + " violates the triangle inequality");
  }
  return natural_coordinates_on(conn, lengths, positions, F, zeros, tau, opts);
}

}  // namespace hqd

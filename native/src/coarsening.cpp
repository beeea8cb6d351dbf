#include "hqd/coarsening.h"

#include "hqd/errors.h"
#include "halfedges.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace hqd {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
// New triangles must not be thinner than this (the crossing of the new diagonal with the old one
// stays this fraction of the old one's length away from its ends).
constexpr double kFlipMargin = 1e-3;

double angle_opposite(double a, double b, double c) {
  return std::acos(std::clamp((b * b + c * c - a * a) / (2.0 * b * c), -1.0, 1.0));
}

using detail::cot_opposite;

// A mutable triangulation on the finest mesh's ids (detail::Halfedges), the functions carried
// with it, and the log.
struct State : detail::Halfedges {
  std::vector<int> out_he, valence;
  std::vector<char> face_alive, edge_alive, vertex_alive;
  std::vector<std::vector<double>> G;
  std::vector<double> tol;  // per function
  std::vector<CoarseningOp> ops;
  std::vector<CoarseningRemoval> removals;
  int alive = 0;
  int kept_by_class = 0;

  int to(int h) const { return fv[h / 3][(h % 3 + 1) % 3]; }
  // The next half-edge out of from(h), counter-clockwise.
  int next_out(int h) const { return twin[3 * (h / 3) + (h % 3 + 2) % 3]; }
  int apex(int h) const { return fv[h / 3][(h % 3 + 2) % 3]; }

  bool adjacent(int a, int b) const {
    if (valence[b] < valence[a]) std::swap(a, b);  // walk around the smaller star
    const int h0 = out_he[a];
    int h = h0;
    do {
      if (to(h) == b) return true;
      h = next_out(h);
    } while (h != h0);
    return false;
  }

  double cot_sum(int e) const {
    double s = 0.0;
    for (int h : {edge_he[e], twin[edge_he[e]]}) {
      const int f = h / 3, i = h % 3;
      s += cot_opposite(len[fe[f][i]], len[fe[f][(i + 1) % 3]], len[fe[f][(i + 2) % 3]]);
    }
    return s;
  }

  double angle_sum(int v) const {
    double s = 0.0;
    const int h0 = out_he[v];
    int h = h0;
    do {
      const int f = h / 3, i = h % 3;
      s += angle_opposite(len[fe[f][(i + 1) % 3]], len[fe[f][i]], len[fe[f][(i + 2) % 3]]);
      h = next_out(h);
    } while (h != h0);
    return s;
  }

  // The new diagonal's length if edge e can be flipped (both new triangles non-degenerate, no
  // edge doubled, no vertex left with fewer than 3 edges), else -1.
  double flip_length(int e) const {
    const int h = edge_he[e], t = twin[h];
    const int a = from(h), b = to(h), c = apex(h), d = apex(t);
    if (c == d || valence[a] <= 3 || valence[b] <= 3) return -1.0;
    const double L = len[e];
    const double lbc = len[fe[h / 3][(h % 3 + 1) % 3]], lca = len[fe[h / 3][(h % 3 + 2) % 3]];
    const double lad = len[fe[t / 3][(t % 3 + 1) % 3]], ldb = len[fe[t / 3][(t % 3 + 2) % 3]];
    const double cx = (L * L + lca * lca - lbc * lbc) / (2 * L), cy = std::sqrt(std::max(0.0, lca * lca - cx * cx));
    const double dx = (L * L + lad * lad - ldb * ldb) / (2 * L), dy = -std::sqrt(std::max(0.0, lad * lad - dx * dx));
    if (!(cy > 0.0 && dy < 0.0)) return -1.0;
    const double x = cx + (dx - cx) * cy / (cy - dy);  // where cd crosses ab
    if (!(x > kFlipMargin * L && x < (1.0 - kFlipMargin) * L)) return -1.0;
    if (adjacent(c, d)) return -1.0;  // last: the walk is the dearest test
    return std::hypot(cx - dx, cy - dy);
  }

  void set_out(int f) {
    for (int i = 0; i < 3; ++i) out_he[fv[f][i]] = 3 * f + i;
  }

  // Flips e (flip_length(e) = lcd >= 0), carrying the functions and logging it.
  void flip(int e, double lcd) {
    const int h = edge_he[e], t = twin[h];
    const int f0 = h / 3, i = h % 3, f1 = t / 3, j = t % 3;
    const int a = fv[f0][i], b = fv[f0][(i + 1) % 3], c = fv[f0][(i + 2) % 3];
    const int d = fv[f1][(j + 2) % 3];
    const int hx1 = 3 * f0 + (i + 1) % 3, hx2 = 3 * f0 + (i + 2) % 3;  // b->c, c->a
    const int hy1 = 3 * f1 + (j + 1) % 3, hy2 = 3 * f1 + (j + 2) % 3;  // a->d, d->b
    const int ex1 = edge(hx1), ex2 = edge(hx2), ey1 = edge(hy1), ey2 = edge(hy2);
    const int tx1 = twin[hx1], tx2 = twin[hx2], ty1 = twin[hy1], ty2 = twin[hy2];
    CoarseningOp op;
    op.edge = e, op.x1 = ex1, op.x2 = ex2, op.y1 = ey1, op.y2 = ey2;
    ops.push_back(op);
    for (auto& F : G) F[e] = std::max(0.0, std::max(F[ex1] + F[ey1], F[ex2] + F[ey2]) - F[e]);
    fv[f0] = {d, b, c};
    fe[f0] = {ey2, ex1, e};
    fv[f1] = {c, a, d};
    fe[f1] = {ex2, ey1, e};
    twin[3 * f0 + 0] = ty2, twin[ty2] = 3 * f0 + 0;
    twin[3 * f0 + 1] = tx1, twin[tx1] = 3 * f0 + 1;
    twin[3 * f1 + 0] = tx2, twin[tx2] = 3 * f1 + 0;
    twin[3 * f1 + 1] = ty1, twin[ty1] = 3 * f1 + 1;
    twin[3 * f0 + 2] = 3 * f1 + 2, twin[3 * f1 + 2] = 3 * f0 + 2;
    edge_he[ey2] = 3 * f0 + 0, edge_he[ex1] = 3 * f0 + 1, edge_he[e] = 3 * f0 + 2;
    edge_he[ex2] = 3 * f1 + 0, edge_he[ey1] = 3 * f1 + 1;
    len[e] = lcd;
    --valence[a], --valence[b], ++valence[c], ++valence[d];
    set_out(f0), set_out(f1);
  }

  // Flips v's spokes until it has 3 (crossed spokes first: that gathers the arcs that turn
  // around v into one face), then removes it if the removal rule holds.  Returns whether it did.
  bool reduce_and_remove(int v) {
    while (valence[v] > 3) {
      int best = -1, best_score = -1;
      double best_len = 0.0;
      const int h0 = out_he[v];
      int h = h0;
      do {
        const int e = edge(h);
        const double l = flip_length(e);
        if (l >= 0.0) {
          const int score = G.empty() || G[0][e] > tol[0] ? 1 : 0;
          if (score > best_score) best = e, best_score = score, best_len = l;
        }
        h = next_out(h);
      } while (h != h0);
      if (best < 0) return false;
      flip(best, best_len);
    }
    std::array<int, 3> hs, n, f, r, s, t;
    hs[0] = out_he[v];
    hs[1] = next_out(hs[0]);
    hs[2] = next_out(hs[1]);
    for (int k = 0; k < 3; ++k) {
      n[k] = to(hs[k]);
      f[k] = hs[k] / 3;  // (v, n[k], n[k+1])
      s[k] = edge(hs[k]);
      const int rim_he = 3 * f[k] + (hs[k] % 3 + 1) % 3;
      r[k] = edge(rim_he);
      t[k] = twin[rim_he];
    }
    for (int k = 0; k < 3; ++k)
      if (valence[n[k]] <= 3) return false;
    const double L1 = len[r[0]], L2 = len[r[1]], L3 = len[r[2]];  // n0n1, n1n2, n2n0
    if (!(L1 < (L2 + L3) * (1 - kFlipMargin) && L2 < (L1 + L3) * (1 - kFlipMargin) && L3 < (L1 + L2) * (1 - kFlipMargin)))
      return false;
    for (size_t i = 0; i < G.size(); ++i) {
      const auto& F = G[i];
      int tight = 0;
      for (int k = 0; k < 3; ++k) tight += (F[s[k]] + F[s[(k + 1) % 3]] - F[r[k]]) / 2.0 <= tol[i] ? 1 : 0;
      if (tight < 2) {
        ++kept_by_class;
        return false;
      }
    }
    // Where v was: laid out from its face (v, n0, n1), on n2's side of n0n1.
    const double x3 = (L1 * L1 + L3 * L3 - L2 * L2) / (2 * L1), y3 = std::sqrt(std::max(0.0, L3 * L3 - x3 * x3));
    const double d0 = len[s[0]], d1 = len[s[1]];
    const double xv = (L1 * L1 + d0 * d0 - d1 * d1) / (2 * L1), yv = std::sqrt(std::max(0.0, d0 * d0 - xv * xv));
    std::array<double, 3> lam{0, 0, 0};
    if (y3 > 0.0) {
      lam[2] = yv / y3;
      lam[1] = (xv - lam[2] * x3) / L1;
      lam[0] = 1.0 - lam[1] - lam[2];
    }
    double sum = 0.0;
    for (double& l : lam) l = std::clamp(l, 1e-3, 1.0), sum += l;
    for (double& l : lam) l /= sum;
    CoarseningOp op;
    op.vertex = v;
    op.removal = static_cast<int>(removals.size());
    ops.push_back(op);
    CoarseningRemoval rm;
    rm.corner = {n[0], n[1], n[2]};
    rm.rim = {r[1], r[2], r[0]};
    rm.spoke = {s[0], s[1], s[2]};
    rm.lambda = lam;
    removals.push_back(rm);
    // The merged face takes f[0]'s id: (n0, n1, n2) with sides r0, r1, r2.
    const int F = f[0];
    fv[F] = {n[0], n[1], n[2]};
    fe[F] = {r[0], r[1], r[2]};
    for (int k = 0; k < 3; ++k) {
      twin[3 * F + k] = t[k], twin[t[k]] = 3 * F + k;
      edge_he[r[k]] = 3 * F + k;
      edge_alive[s[k]] = 0;
      --valence[n[k]];
    }
    face_alive[f[1]] = face_alive[f[2]] = 0;
    vertex_alive[v] = 0;
    --alive;
    set_out(F);
    return true;
  }

  void delaunay() {
    std::vector<int> stack;
    std::vector<char> queued(edge_alive.size(), 0);
    for (int e = static_cast<int>(edge_alive.size()) - 1; e >= 0; --e)
      if (edge_alive[e]) stack.push_back(e), queued[e] = 1;
    long long cap = 100LL * static_cast<long long>(edge_alive.size()), flips = 0;
    while (!stack.empty() && flips < cap) {
      const int e = stack.back();
      stack.pop_back();
      queued[e] = 0;
      if (!edge_alive[e] || !(cot_sum(e) < -1e-12)) continue;
      const double l = flip_length(e);
      if (l < 0.0) continue;
      const int h = edge_he[e], t = twin[h];
      const std::array<int, 4> sides{fe[h / 3][(h % 3 + 1) % 3], fe[h / 3][(h % 3 + 2) % 3], fe[t / 3][(t % 3 + 1) % 3],
                                     fe[t / 3][(t % 3 + 2) % 3]};
      flip(e, l);
      ++flips;
      for (int x : sides)
        if (!queued[x]) queued[x] = 1, stack.push_back(x);
    }
  }

  // One pass: vertices in order of increasing |angle defect|, none next to one removed in it.
  int pass(int target) {
    std::vector<std::pair<double, int>> order;
    for (int v = 0; v < static_cast<int>(vertex_alive.size()); ++v)
      if (vertex_alive[v]) order.push_back({std::abs(kTwoPi - angle_sum(v)), v});
    std::stable_sort(order.begin(), order.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<char> locked(vertex_alive.size(), 0);
    std::vector<int> nbrs;
    int removed = 0;
    for (const auto& [defect, v] : order) {
      if (alive <= target) break;
      if (locked[v]) continue;
      nbrs.clear();
      const int h0 = out_he[v];
      int h = h0;
      do {
        nbrs.push_back(to(h));
        h = next_out(h);
      } while (h != h0);
      if (reduce_and_remove(v)) {
        ++removed;
        for (int u : nbrs) locked[u] = 1;
      }
    }
    return removed;
  }

  CoarseLevel level() const {
    CoarseLevel L;
    std::vector<int> vmap(vertex_alive.size(), -1), emap(edge_alive.size(), -1), fmap(face_alive.size(), -1);
    for (size_t v = 0; v < vertex_alive.size(); ++v)
      if (vertex_alive[v]) vmap[v] = static_cast<int>(L.vertex_id.size()), L.vertex_id.push_back(static_cast<int>(v));
    for (size_t e = 0; e < edge_alive.size(); ++e)
      if (edge_alive[e]) emap[e] = static_cast<int>(L.edge_id.size()), L.edge_id.push_back(static_cast<int>(e));
    std::vector<int> faces;
    for (size_t f = 0; f < face_alive.size(); ++f)
      if (face_alive[f]) fmap[f] = static_cast<int>(faces.size()), faces.push_back(static_cast<int>(f));
    Connectivity& c = L.conn;
    c.n_vertices = static_cast<int>(L.vertex_id.size());
    c.n_edges = static_cast<int>(L.edge_id.size());
    c.n_faces = static_cast<int>(faces.size());
    c.face_vertices.resize(c.n_faces);
    c.face_edges.resize(c.n_faces);
    for (int k = 0; k < c.n_faces; ++k) {
      const int f = faces[k];
      for (int i = 0; i < 3; ++i) {
        c.face_vertices[k][i] = vmap[fv[f][i]];
        c.face_edges[k][i] = emap[fe[f][(i + 1) % 3]];
      }
    }
    c.edge_vertices.resize(c.n_edges);
    c.edge_faces.resize(c.n_edges);
    L.length.resize(c.n_edges);
    for (int k = 0; k < c.n_edges; ++k) {
      const int e = L.edge_id[k], h = edge_he[e], t = twin[h];
      const int p = vmap[from(h)], q = vmap[to(h)];
      c.edge_vertices[k] = {std::min(p, q), std::max(p, q)};
      c.edge_faces[k] = {fmap[h / 3], fmap[t / 3]};
      L.length[k] = len[e];
    }
    c.star_begin.assign(c.n_vertices + 1, 0);
    for (int k = 0; k < c.n_vertices; ++k) c.star_begin[k + 1] = c.star_begin[k] + valence[L.vertex_id[k]];
    const int n_star = c.star_begin[c.n_vertices];
    c.star_spoke.resize(n_star);
    c.star_rim.resize(n_star);
    c.star_face.resize(n_star);
    c.star_nbr.resize(n_star);
    for (int k = 0; k < c.n_vertices; ++k) {
      const int h0 = out_he[L.vertex_id[k]];
      int h = h0, j = c.star_begin[k];
      do {
        if (j >= c.star_begin[k + 1]) throw SolverError("coarsen_intrinsic: a vertex star is broken");
        const int f = h / 3, i = h % 3;
        c.star_spoke[j] = emap[fe[f][i]];
        c.star_rim[j] = emap[fe[f][(i + 1) % 3]];
        c.star_face[j] = fmap[f];
        c.star_nbr[j] = vmap[fv[f][(i + 1) % 3]];
        ++j;
        h = next_out(h);
      } while (h != h0);
      if (j != c.star_begin[k + 1]) throw SolverError("coarsen_intrinsic: a vertex star is broken");
    }
    for (const auto& F : G) {
      std::vector<double> g(c.n_edges);
      for (int k = 0; k < c.n_edges; ++k) g[k] = F[L.edge_id[k]];
      L.functions.push_back(std::move(g));
    }
    return L;
  }
};

}  // namespace

Coarsening coarsen_intrinsic(const Connectivity& fine, const std::vector<double>& length,
                             const std::vector<std::vector<double>>& functions, const CoarseningOptions& opts) {
  if (static_cast<int>(length.size()) != fine.n_edges)
    throw InvalidInput("coarsen_intrinsic: " + std::to_string(length.size()) + " lengths for " +
                       std::to_string(fine.n_edges) + " edges");
  for (const auto& F : functions)
    if (static_cast<int>(F.size()) != fine.n_edges)
      throw InvalidInput("coarsen_intrinsic: a function with " + std::to_string(F.size()) + " values for " +
                         std::to_string(fine.n_edges) + " edges");
  State m;
  m.build(fine, length, "coarsen_intrinsic");
  m.G = functions;
  for (const auto& F : functions) {
    double mx = 0.0;
    for (double x : F) mx = std::max(mx, std::abs(x));
    m.tol.push_back(opts.tight_relative * mx);
  }
  m.out_he.assign(fine.n_vertices, -1);
  for (int f = 0; f < fine.n_faces; ++f) m.set_out(f);
  m.valence.resize(fine.n_vertices);
  for (int v = 0; v < fine.n_vertices; ++v) m.valence[v] = fine.valence(v);
  m.face_alive.assign(fine.n_faces, 1);
  m.edge_alive.assign(fine.n_edges, 1);
  m.vertex_alive.assign(fine.n_vertices, 1);
  m.alive = fine.n_vertices;
  m.ops.reserve(6 * static_cast<size_t>(fine.n_vertices));  // about 5.6 per vertex removed, measured
  m.removals.reserve(fine.n_vertices);

  Coarsening out;
  out.fine_edges = fine.n_edges;
  while (static_cast<int>(out.levels.size()) < opts.max_levels) {
    const int start = m.alive;
    const int target = static_cast<int>(start * opts.level_ratio);
    if (target < opts.min_vertices) break;
    const size_t ops_begin = m.ops.size();
    while (m.alive > target) {
      const int before = m.alive;
      const int removed = m.pass(target);
      m.delaunay();
      if (opts.keep_going && !opts.keep_going()) throw Cancelled("cancelled during coarse");
      if (removed == 0 || removed < 0.01 * before) break;
    }
    if (m.alive > 0.6 * start) break;  // it does not coarsen any more: no level
    CoarseLevel L = m.level();
    L.ops_begin = ops_begin;
    L.ops_end = m.ops.size();
    out.levels.push_back(std::move(L));
  }
  out.ops = std::move(m.ops);
  out.removals = std::move(m.removals);
  out.kept_by_class = m.kept_by_class;
  return out;
}

std::vector<double> prolong_intrinsic(const Coarsening& c, int k, const std::vector<double>& F, double tau) {
  if (k < 0 || k >= static_cast<int>(c.levels.size())) throw InvalidInput("prolong_intrinsic: no level " + std::to_string(k));
  const CoarseLevel& L = c.levels[k];
  if (F.size() != L.edge_id.size()) throw InvalidInput("prolong_intrinsic: wrong number of edge values");
  std::vector<double> G(c.fine_edges, 0.0);
  for (size_t e = 0; e < F.size(); ++e) G[L.edge_id[e]] = F[e];
  for (size_t o = L.ops_end; o-- > L.ops_begin;) {
    const CoarseningOp& fl = c.ops[o];
    if (fl.vertex < 0) {
      G[fl.edge] = std::max(0.0, std::max(G[fl.x1] + G[fl.y1], G[fl.x2] + G[fl.y2]) - G[fl.edge]);
      continue;
    }
    const CoarseningRemoval& op = c.removals[fl.removal];
    std::array<double, 3> w;
    for (int i = 0; i < 3; ++i)
      w[i] = std::max(0.0, (G[op.rim[(i + 1) % 3]] + G[op.rim[(i + 2) % 3]] - G[op.rim[i]]) / 2.0);
    int fam = 0;
    double s = 0.0;
    const int T = static_cast<int>(std::min_element(w.begin(), w.end()) - w.begin());
    if (w[T] <= tau) {  // closed: a local primitive u_X = 0, u_T = w_X, u_Y = w_X + w_Y
      const int X = (T + 1) % 3, Y = (T + 2) % 3;
      const double u = op.lambda[T] * w[X] + op.lambda[Y] * (w[X] + w[Y]);
      if (u <= w[X]) fam = X, s = u;
      else fam = Y, s = w[X] + w[Y] - u;
    } else {  // a zero face: halfway into its widest corner's family
      fam = static_cast<int>(std::max_element(w.begin(), w.end()) - w.begin());
      s = 0.5 * w[fam];
    }
    for (int i = 0; i < 3; ++i) G[op.spoke[i]] = i == fam ? s : w[fam] - s + w[i];
  }
  if (k == 0) return G;
  const CoarseLevel& P = c.levels[k - 1];
  std::vector<double> out(P.edge_id.size());
  for (size_t e = 0; e < out.size(); ++e) out[e] = G[P.edge_id[e]];
  return out;
}

}  // namespace hqd

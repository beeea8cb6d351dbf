#include "hqd/intrinsic.h"

#include "hqd/errors.h"
#include "halfedges.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hqd {

namespace {

using detail::cot_opposite;

// A mutable triangulation (detail::Halfedges) with its vertices' valences.
struct Mutable : detail::Halfedges {
  std::vector<int> valence;

  double cot_at(int h) const {  // the angle opposite half-edge h in its face
    const int f = h / 3, i = h % 3;
    return cot_opposite(len[fe[f][i]], len[fe[f][(i + 1) % 3]], len[fe[f][(i + 2) % 3]]);
  }
  double cot_sum(int e) const { return cot_at(edge_he[e]) + cot_at(twin[edge_he[e]]); }
};

}  // namespace

std::vector<double> edge_lengths(const TriMesh& mesh, const Connectivity& conn) {
  std::vector<double> len(conn.n_edges);
  for (int e = 0; e < conn.n_edges; ++e)
    len[e] = (mesh.point(OpenMesh::VertexHandle(conn.edge_vertices[e][0])) -
              mesh.point(OpenMesh::VertexHandle(conn.edge_vertices[e][1])))
                 .norm();
  return len;
}

std::vector<double> cotan_weights_from_lengths(const Connectivity& conn, const std::vector<double>& length) {
  std::vector<double> alpha(conn.n_edges, 0.0);
  for (int f = 0; f < conn.n_faces; ++f) {
    const auto& fe = conn.face_edges[f];  // fe[i] is opposite corner i
    for (int i = 0; i < 3; ++i)
      alpha[fe[i]] += 0.5 * cot_opposite(length[fe[i]], length[fe[(i + 1) % 3]], length[fe[(i + 2) % 3]]);
  }
  return alpha;
}

IntrinsicTriangulation intrinsic_delaunay(const Connectivity& conn, const std::vector<double>& length,
                                          const IntrinsicOptions& opts) {
  if (static_cast<int>(length.size()) != conn.n_edges)
    throw InvalidInput("intrinsic_delaunay: " + std::to_string(length.size()) + " lengths for " +
                       std::to_string(conn.n_edges) + " edges");
  Mutable m;
  m.build(conn, length, "intrinsic_delaunay");
  m.valence.assign(conn.n_vertices, 0);
  for (int v = 0; v < conn.n_vertices; ++v) m.valence[v] = conn.valence(v);

  IntrinsicTriangulation out;
  const long long cap = opts.max_flips > 0 ? opts.max_flips : 100LL * conn.n_edges;
  std::vector<int> stack(conn.n_edges);
  std::vector<char> queued(conn.n_edges, 1);
  for (int e = 0; e < conn.n_edges; ++e) stack[e] = conn.n_edges - 1 - e;
  std::vector<char> refused(conn.n_edges, 0);
  while (!stack.empty() && static_cast<long long>(out.flips.size()) < cap) {
    const int e = stack.back();
    stack.pop_back();
    queued[e] = 0;
    if (!(m.cot_sum(e) < -opts.delaunay_tolerance)) continue;
    const int h = m.edge_he[e], t = m.twin[h];
    const int f0 = h / 3, i = h % 3, f1 = t / 3, j = t % 3;
    const int a = m.fv[f0][i], b = m.fv[f0][(i + 1) % 3], c = m.fv[f0][(i + 2) % 3];
    const int d = m.fv[f1][(j + 2) % 3];
    if (c == d || m.valence[a] <= 3 || m.valence[b] <= 3) {
      refused[e] = 1;
      continue;
    }
    const int hx1 = 3 * f0 + (i + 1) % 3, hx2 = 3 * f0 + (i + 2) % 3;  // b->c, c->a
    const int hy1 = 3 * f1 + (j + 1) % 3, hy2 = 3 * f1 + (j + 2) % 3;  // a->d, d->b
    const int ex1 = m.edge(hx1), ex2 = m.edge(hx2), ey1 = m.edge(hy1), ey2 = m.edge(hy2);
    const int tx1 = m.twin[hx1], tx2 = m.twin[hx2], ty1 = m.twin[hy1], ty2 = m.twin[hy2];
    // New length |cd|: lay the quad out with a = (0, 0), b = (L, 0), c above, d below.
    const double L = m.len[e], lac = m.len[ex2], lbc = m.len[ex1], lad = m.len[ey1], lbd = m.len[ey2];
    const double cx = (L * L + lac * lac - lbc * lbc) / (2 * L), cy = std::sqrt(std::max(0.0, lac * lac - cx * cx));
    const double dx = (L * L + lad * lad - lbd * lbd) / (2 * L), dy = -std::sqrt(std::max(0.0, lad * lad - dx * dx));
    const double lcd = std::hypot(cx - dx, cy - dy);
    EdgeFlip flip{e, ex1, ex2, ey1, ey2, f0, f1, m.fv[f0], m.fv[f1]};
    // f0 = (d, b, c), f1 = (c, a, d); the new edge is side 2 of both.
    m.fv[f0] = {d, b, c};
    m.fe[f0] = {ey2, ex1, e};
    m.fv[f1] = {c, a, d};
    m.fe[f1] = {ex2, ey1, e};
    m.twin[3 * f0 + 0] = ty2, m.twin[ty2] = 3 * f0 + 0;
    m.twin[3 * f0 + 1] = tx1, m.twin[tx1] = 3 * f0 + 1;
    m.twin[3 * f1 + 0] = tx2, m.twin[tx2] = 3 * f1 + 0;
    m.twin[3 * f1 + 1] = ty1, m.twin[ty1] = 3 * f1 + 1;
    m.twin[3 * f0 + 2] = 3 * f1 + 2, m.twin[3 * f1 + 2] = 3 * f0 + 2;
    m.edge_he[ey2] = 3 * f0 + 0, m.edge_he[ex1] = 3 * f0 + 1, m.edge_he[e] = 3 * f0 + 2;
    m.edge_he[ex2] = 3 * f1 + 0, m.edge_he[ey1] = 3 * f1 + 1;
    m.len[e] = lcd;
    --m.valence[a], --m.valence[b], ++m.valence[c], ++m.valence[d];
    out.flips.push_back(flip);
    refused[e] = 0;
    for (int x : {ex1, ex2, ey1, ey2})
      if (!queued[x]) queued[x] = 1, stack.push_back(x);
  }

  // The connectivity of the result, in the layout every stage uses (mesh.h).
  Connectivity& c = out.conn;
  c.n_vertices = conn.n_vertices;
  c.n_edges = conn.n_edges;
  c.n_faces = conn.n_faces;
  c.face_vertices = m.fv;
  c.face_edges.resize(c.n_faces);
  for (int f = 0; f < c.n_faces; ++f)
    for (int i = 0; i < 3; ++i) c.face_edges[f][i] = m.fe[f][(i + 1) % 3];
  c.edge_vertices.resize(c.n_edges);
  c.edge_faces.resize(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) {
    const int h = m.edge_he[e], t = m.twin[h];
    const int p = m.from(h), q = m.from(t);
    c.edge_vertices[e] = {std::min(p, q), std::max(p, q)};
    c.edge_faces[e] = {h / 3, t / 3};
  }
  std::vector<int> out_he(c.n_vertices, -1);
  for (int h = 0; h < 3 * c.n_faces; ++h) out_he[m.from(h)] = h;
  c.star_begin.assign(c.n_vertices + 1, 0);
  for (int v = 0; v < c.n_vertices; ++v) c.star_begin[v + 1] = c.star_begin[v] + m.valence[v];
  const int n_star = c.star_begin[c.n_vertices];
  c.star_spoke.resize(n_star);
  c.star_rim.resize(n_star);
  c.star_face.resize(n_star);
  c.star_nbr.resize(n_star);
  for (int v = 0; v < c.n_vertices; ++v) {
    int h = out_he[v], k = c.star_begin[v];
    do {
      const int f = h / 3, i = h % 3;
      c.star_spoke[k] = m.fe[f][i];
      c.star_rim[k] = m.fe[f][(i + 1) % 3];
      c.star_face[k] = f;
      c.star_nbr[k] = m.fv[f][(i + 1) % 3];
      ++k;
      h = m.twin[3 * f + (i + 2) % 3];
    } while (h != out_he[v] && k < c.star_begin[v + 1]);
    if (h != out_he[v] || k != c.star_begin[v + 1])
      throw SolverError("intrinsic_delaunay: the star of vertex " + std::to_string(v) + " is broken");
  }
  out.length = m.len;
  out.alpha = cotan_weights_from_lengths(c, out.length);
  out.min_alpha = *std::min_element(out.alpha.begin(), out.alpha.end());
  for (int e = 0; e < c.n_edges; ++e) {
    out.refused_flips += refused[e];
    out.non_delaunay_edges += m.cot_sum(e) < -opts.delaunay_tolerance ? 1 : 0;
  }
  return out;
}

namespace {
void flip_value(std::vector<double>& F, const EdgeFlip& f) {
  F[f.edge] = std::max(0.0, std::max(F[f.x1] + F[f.y1], F[f.x2] + F[f.y2]) - F[f.edge]);
}
}  // namespace

std::vector<double> carry_forward(const IntrinsicTriangulation& t, std::vector<double> F) {
  if (static_cast<int>(F.size()) != t.conn.n_edges) throw InvalidInput("carry_forward: wrong number of edge values");
  for (const auto& f : t.flips) flip_value(F, f);
  return F;
}

std::vector<double> carry_back(const IntrinsicTriangulation& t, std::vector<double> F) {
  if (static_cast<int>(F.size()) != t.conn.n_edges) throw InvalidInput("carry_back: wrong number of edge values");
  for (auto it = t.flips.rbegin(); it != t.flips.rend(); ++it) flip_value(F, *it);
  return F;
}

}  // namespace hqd

#include "hqd/mesh.h"

#include "hqd/errors.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hqd {

int Connectivity::edge_between(int a, int b) const {
  for (int k = star_begin[a]; k < star_begin[a + 1]; ++k)
    if (star_nbr[k] == b) return star_spoke[k];
  return -1;
}

Connectivity build_connectivity(const TriMesh& mesh) {
  Connectivity c;
  c.n_vertices = static_cast<int>(mesh.n_vertices());
  c.n_edges = static_cast<int>(mesh.n_edges());
  c.n_faces = static_cast<int>(mesh.n_faces());

  c.edge_vertices.resize(c.n_edges);
  c.edge_faces.resize(c.n_edges);
  for (auto e : mesh.edges()) {
    if (e.is_boundary()) throw TopologyError("mesh is not closed: edge " + std::to_string(e.idx()) + " is on a boundary");
    int a = e.v0().idx(), b = e.v1().idx();
    c.edge_vertices[e.idx()] = {std::min(a, b), std::max(a, b)};
    c.edge_faces[e.idx()] = {e.h0().face().idx(), e.h1().face().idx()};
  }
  c.face_vertices.resize(c.n_faces);
  c.face_edges.resize(c.n_faces);
  for (auto f : mesh.faces()) {
    auto h = f.halfedge();
    for (int i = 0; i < 3; ++i) {
      // corner i is the from-vertex of h; the edge opposite it is next(h).
      c.face_vertices[f.idx()][i] = h.from().idx();
      c.face_edges[f.idx()][i] = h.next().edge().idx();
      h = h.next();
    }
  }

  c.star_begin.assign(c.n_vertices + 1, 0);
  for (auto v : mesh.vertices()) c.star_begin[v.idx() + 1] = static_cast<int>(v.valence());
  for (int v = 0; v < c.n_vertices; ++v) c.star_begin[v + 1] += c.star_begin[v];
  const int n_star = c.star_begin[c.n_vertices];
  c.star_spoke.resize(n_star);
  c.star_rim.resize(n_star);
  c.star_face.resize(n_star);
  c.star_nbr.resize(n_star);
  for (auto v : mesh.vertices()) {
    if (v.valence() < 3) throw TopologyError("vertex " + std::to_string(v.idx()) + " has valence below 3");
    // Counter-clockwise order: h_{k+1} = opp(prev(h_k)); face(h_k) lies between spokes k, k+1.
    auto h0 = v.halfedge();
    auto h = h0;
    int k = c.star_begin[v.idx()];
    do {
      c.star_spoke[k] = h.edge().idx();
      c.star_rim[k] = h.next().edge().idx();
      c.star_face[k] = h.face().idx();
      c.star_nbr[k] = h.to().idx();
      ++k;
      h = h.prev().opp();
    } while (h != h0 && k < c.star_begin[v.idx() + 1]);
    if (h != h0 || k != c.star_begin[v.idx() + 1])
      throw TopologyError("vertex " + std::to_string(v.idx()) + " is not manifold");
  }
  return c;
}

std::vector<double> cotan_weights(const TriMesh& mesh, const Connectivity& conn) {
  std::vector<double> alpha(conn.n_edges, 0.0);
  for (int f = 0; f < conn.n_faces; ++f) {
    const auto& fv = conn.face_vertices[f];
    for (int i = 0; i < 3; ++i) {
      const auto& p = mesh.point(OpenMesh::VertexHandle(fv[i]));
      const auto& q = mesh.point(OpenMesh::VertexHandle(fv[(i + 1) % 3]));
      const auto& r = mesh.point(OpenMesh::VertexHandle(fv[(i + 2) % 3]));
      const auto a = q - p, b = r - p;
      const double cross = OpenMesh::cross(a, b).norm();
      const double dot = OpenMesh::dot(a, b);
      // cot of the angle at corner i, half of it goes to the opposite edge.
      alpha[conn.face_edges[f][i]] += cross > 0.0 ? 0.5 * dot / cross : 0.0;
    }
  }
  return alpha;
}

}  // namespace hqd

#include "hqd/subdivision.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace hqd {

namespace {

// The fine vertex opposite `from` in the star of the valence-6 vertex m, or -1.
int opposite(const Connectivity& c, int m, int from) {
  if (c.valence(m) != 6) return -1;
  const int b = c.star_begin[m];
  for (int k = 0; k < 6; ++k)
    if (c.star_nbr[b + k] == from) return c.star_nbr[b + (k + 3) % 6];
  return -1;
}

// Labels grown from `seed` taken as even: 1 even, 2 odd; empty if the rules conflict.
std::vector<char> grow_labels(const Connectivity& c, int seed) {
  std::vector<char> label(c.n_vertices, 0);
  std::vector<int> queue{seed};
  label[seed] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int p = queue[head];
    for (int k = c.star_begin[p]; k < c.star_begin[p + 1]; ++k) {
      const int m = c.star_nbr[k];
      if (label[m] == 1) return {};
      label[m] = 2;
      const int q = opposite(c, m, p);
      if (q < 0 || label[q] == 2) return {};
      if (label[q] == 0) {
        label[q] = 1;
        queue.push_back(q);
      }
    }
  }
  for (char l : label)
    if (l == 0) return {};
  return label;
}


}  // namespace

std::optional<SubdivisionLevel> unsubdivide(const Connectivity& fine, const MeshSoup& fine_soup) {
  if (fine.n_faces % 4 != 0 || fine.n_vertices < 7) return std::nullopt;
  // A seed: vertex 0 is even, or one of its neighbours is (0 is then a midpoint).
  std::vector<int> seeds{0};
  if (fine.valence(0) == 6)  // else 0 cannot be a midpoint
    for (int k = fine.star_begin[0]; k < fine.star_begin[1]; ++k) seeds.push_back(fine.star_nbr[k]);
  for (int seed : seeds) {
    const std::vector<char> label = grow_labels(fine, seed);
    if (label.empty()) continue;
    SubdivisionLevel L;
    std::vector<int> coarse_of(fine.n_vertices, -1);
    for (int v = 0; v < fine.n_vertices; ++v)
      if (label[v] == 1) {
        coarse_of[v] = static_cast<int>(L.fine_vertex.size());
        L.fine_vertex.push_back(v);
        L.coarse.points.push_back(fine_soup.points[v]);
      }
    // Coarse faces from the fine faces whose corners are all midpoints, in their orientation:
    // the centre face (m_pq, m_qr, m_rp) of coarse face (p, q, r).
    auto ends = [&](int m) {
      std::array<int, 2> e{-1, -1};
      int n = 0;
      for (int k = fine.star_begin[m]; k < fine.star_begin[m + 1]; ++k)
        if (label[fine.star_nbr[k]] == 1 && n < 2) e[n++] = fine.star_nbr[k];
      return e;
    };
    auto shared = [](const std::array<int, 2>& a, const std::array<int, 2>& b) {
      for (int x : a)
        if (x >= 0 && (x == b[0] || x == b[1])) return x;
      return -1;
    };
    bool ok = true;
    for (int f = 0; f < fine.n_faces && ok; ++f) {
      const auto& fv = fine.face_vertices[f];
      if (label[fv[0]] != 2 || label[fv[1]] != 2 || label[fv[2]] != 2) continue;
      const auto e0 = ends(fv[0]), e1 = ends(fv[1]), e2 = ends(fv[2]);
      const int q = shared(e0, e1), r = shared(e1, e2), p = shared(e2, e0);
      if (p < 0 || q < 0 || r < 0 || p == q || q == r || r == p) ok = false;
      else L.coarse.triangles.push_back({coarse_of[q], coarse_of[r], coarse_of[p]});
    }
    if (!ok || static_cast<int>(L.coarse.triangles.size()) * 4 != fine.n_faces) continue;
    const MeshReport report = check_soup(L.coarse);
    const int fine_chi = fine.n_vertices - fine.n_edges + fine.n_faces;  // fine is closed and connected
    if (!report.closed_manifold() || 2 * report.genus != 2 - fine_chi) continue;
    // Accept only if splitting the coarse mesh gives back every fine face.
    const Connectivity cc = build_connectivity(build_mesh(L.coarse));
    L.midpoint.assign(cc.n_edges, -1);
    for (int e = 0; e < cc.n_edges && ok; ++e) {
      const int a = L.fine_vertex[cc.edge_vertices[e][0]], b = L.fine_vertex[cc.edge_vertices[e][1]];
      for (int k = fine.star_begin[a]; k < fine.star_begin[a + 1]; ++k) {
        const int m = fine.star_nbr[k];
        if (label[m] == 2 && opposite(fine, m, a) == b) L.midpoint[e] = m;
      }
      ok = L.midpoint[e] >= 0;
    }
    if (!ok || L.fine_vertex.size() + L.midpoint.size() != static_cast<size_t>(fine.n_vertices)) continue;
    // Every corner face and centre face of the split must be a fine face (4 per coarse face,
    // as many as the fine mesh has).
    auto has_face = [&](int a, int b, int c) {
      const int e = fine.edge_between(a, b);
      if (e < 0) return false;
      for (int f : fine.edge_faces[e]) {
        const auto& fv = fine.face_vertices[f];
        if (fv[0] == c || fv[1] == c || fv[2] == c) return true;
      }
      return false;
    };
    for (int f = 0; f < cc.n_faces && ok; ++f) {
      const auto& cv = cc.face_vertices[f];
      const auto& ce = cc.face_edges[f];  // ce[i] opposite corner i
      for (int i = 0; i < 3 && ok; ++i)
        ok = has_face(L.fine_vertex[cv[i]], L.midpoint[ce[(i + 1) % 3]], L.midpoint[ce[(i + 2) % 3]]);
      ok = ok && has_face(L.midpoint[ce[0]], L.midpoint[ce[1]], L.midpoint[ce[2]]);
    }
    if (ok) return L;
  }
  return std::nullopt;
}

std::vector<int> restrict_curve(const Connectivity& fine, const std::vector<int>& crossings,
                                const SubdivisionLevel& level, const Connectivity& coarse) {
  std::vector<int> coarse_of(fine.n_vertices, -1), edge_of(fine.n_vertices, -1);
  for (size_t v = 0; v < level.fine_vertex.size(); ++v) coarse_of[level.fine_vertex[v]] = static_cast<int>(v);
  for (size_t e = 0; e < level.midpoint.size(); ++e) edge_of[level.midpoint[e]] = static_cast<int>(e);
  // The coarse edge a fine edge is half of, or -1 (an edge inside a coarse face).
  auto coarse_edge = [&](int e) {
    for (int k = 0; k < 2; ++k) {
      const int p = coarse_of[fine.edge_vertices[e][k]], m = edge_of[fine.edge_vertices[e][1 - k]];
      if (p >= 0 && m >= 0 && (coarse.edge_vertices[m][0] == p || coarse.edge_vertices[m][1] == p)) return m;
    }
    return -1;
  };
  std::vector<int> word;  // freely reduced as it is built
  for (int e : crossings) {
    const int E = coarse_edge(e);
    if (E < 0) continue;
    if (!word.empty() && word.back() == E) word.pop_back();
    else word.push_back(E);
  }
  size_t b = 0, n = word.size();  // then cyclically: the two ends cancel too
  while (n - b >= 2 && word[b] == word[n - 1]) ++b, --n;
  return std::vector<int>(word.begin() + static_cast<long>(b), word.begin() + static_cast<long>(n));
}

std::vector<double> prolong_foliation(const Connectivity& coarse, const std::vector<double>& F,
                                      const SubdivisionLevel& level, const Connectivity& fine) {
  std::vector<double> Fs(fine.n_edges, 0.0);
  for (int e = 0; e < coarse.n_edges; ++e) {
    const int m = level.midpoint[e];
    for (int end : coarse.edge_vertices[e]) Fs[fine.edge_between(level.fine_vertex[end], m)] = F[e] / 2;
  }
  for (int f = 0; f < coarse.n_faces; ++f) {
    std::array<double, 3> len, x;  // len[i]: value of the edge opposite corner i
    for (int i = 0; i < 3; ++i) len[i] = F[coarse.face_edges[f][i]];
    for (int i = 0; i < 3; ++i) x[i] = std::max(0.0, (len[(i + 1) % 3] + len[(i + 2) % 3] - len[i]) / 2);
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      // Corner i's edges: towards k (opposite j) and towards j (opposite k).  The fine edge
      // joins their midpoints.
      const double to_k = len[j], to_j = len[k];
      const double value = std::abs(std::min(x[i], to_j / 2) - std::min(x[i], to_k / 2)) +
                           std::max(0.0, x[j] - to_j / 2) + std::max(0.0, x[k] - to_k / 2);
      Fs[fine.edge_between(level.midpoint[coarse.face_edges[f][j]], level.midpoint[coarse.face_edges[f][k]])] = value;
    }
  }
  return Fs;
}

MeshSoup subdivide_midpoints(const MeshSoup& mesh, const Connectivity& c) {
  MeshSoup s;
  s.points = mesh.points;
  const int V = c.n_vertices;
  for (int e = 0; e < c.n_edges; ++e) {
    const auto& a = mesh.points[c.edge_vertices[e][0]];
    const auto& b = mesh.points[c.edge_vertices[e][1]];
    s.points.push_back({(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2});
  }
  for (int f = 0; f < c.n_faces; ++f) {
    const auto& v = c.face_vertices[f];
    const auto& e = c.face_edges[f];  // e[i] opposite corner i
    const int m0 = V + e[0], m1 = V + e[1], m2 = V + e[2];  // m0 on v1v2, m1 on v2v0, m2 on v0v1
    s.triangles.push_back({v[0], m2, m1});
    s.triangles.push_back({v[1], m0, m2});
    s.triangles.push_back({v[2], m1, m0});
    s.triangles.push_back({m0, m1, m2});
  }
  return s;
}

}  // namespace hqd

#include "support.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace hqd::test {

std::optional<std::string> shared_mesh(const std::string& name) {
  const std::string path = std::string(HQD_SHARED_MESHES) + "/" + name;
  if (!std::filesystem::exists(path)) return std::nullopt;
  return path;
}

LoadedMesh load_tri_mesh(const TriMesh& mesh) { return load_mesh(soup_of(mesh)); }

Loop torus_meridian(int /*nu*/, int nv, int i0, double weight) {
  Loop L;
  for (int j = 0; j < nv; ++j) L.vertices.push_back(i0 * nv + j);
  L.weight = weight;
  return L;
}

std::vector<double> linear_torus_foliation(const Connectivity& c, const std::vector<double>& alpha, int nu, int nv,
                                           double w) {
  auto ring = [nv](int v) { return v / nv; };
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(c.n_vertices);
  std::vector<double> jump(c.n_edges, 0.0);
  for (int e = 0; e < c.n_edges; ++e) {
    const int a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
    // Oriented a -> b: crossing from ring nu-1 to ring 0 adds w.
    if (ring(a) == nu - 1 && ring(b) == 0) jump[e] = w;
    if (ring(a) == 0 && ring(b) == nu - 1) jump[e] = -w;
    trip.push_back({a, a, alpha[e]});
    trip.push_back({b, b, alpha[e]});
    trip.push_back({a, b, -alpha[e]});
    trip.push_back({b, a, -alpha[e]});
    rhs[a] += alpha[e] * jump[e];
    rhs[b] -= alpha[e] * jump[e];
  }
  trip.push_back({0, 0, 1.0});  // pin the constant
  Eigen::SparseMatrix<double> L(c.n_vertices, c.n_vertices);
  L.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  const Eigen::VectorXd u = solver.solve(rhs);
  std::vector<double> F(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) F[e] = std::abs(u[c.edge_vertices[e][1]] - u[c.edge_vertices[e][0]] + jump[e]);
  return F;
}

TriMesh sheared_torus(int nu, int nv, int shift, double R, double r) {
  TriMesh m;
  std::vector<TriMesh::VertexHandle> vh;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double th = 2 * M_PI * (i + double(shift) * j / nv) / nu, ph = 2 * M_PI * j / nv;
      vh.push_back(m.add_vertex({(R + r * std::cos(ph)) * std::cos(th), (R + r * std::cos(ph)) * std::sin(th), r * std::sin(ph)}));
    }
  auto id = [&](int i, int j) {  // j may be nv: the next turn, shifted
    if (j == nv) i += shift, j = 0;
    return vh[((i % nu) + nu) % nu * nv + j];
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const auto a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((m.point(a) - m.point(c)).norm() >= (m.point(b) - m.point(d)).norm()) {
        m.add_face(a, b, c);
        m.add_face(a, c, d);
      } else {
        m.add_face(a, b, d);
        m.add_face(b, c, d);
      }
    }
  return m;
}

std::vector<double> random_metric_foliation(const Connectivity& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<std::array<double, 3>> p(c.n_vertices);
  for (auto& x : p) x = {U(rng), U(rng), U(rng)};
  std::vector<double> F(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) {
    const auto& a = p[c.edge_vertices[e][0]];
    const auto& b = p[c.edge_vertices[e][1]];
    F[e] = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  }
  return F;
}

std::vector<std::vector<Loop>> loop_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                   int how_many, unsigned seed) {
  return admissible_configurations(mesh, c, genus, how_many, seed);
}

}  // namespace hqd::test

#include "support.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

namespace hqd::test {

std::optional<std::string> shared_mesh(const std::string& name) {
  const std::string path = std::string(HQD_SHARED_MESHES) + "/" + name;
  if (!std::filesystem::exists(path)) {
    // A test over several meshes goes on without this one; the log says so.
    std::cout << "  [shared mesh missing, not tested: " << path << "]\n";
    return std::nullopt;
  }
  return path;
}

LoadedMesh load_tri_mesh(const TriMesh& mesh) { return load_mesh(soup_of(mesh)); }

Loop torus_meridian(int /*nu*/, int nv, int i0, double weight) {
  Loop L;
  for (int j = 0; j < nv; ++j) L.vertices.push_back(i0 * nv + j);
  L.weight = weight;
  return L;
}

namespace {

// |du| per edge for the u minimising sum alpha (u_b - u_a + jump_ab)^2 (edges oriented from their
// lower to their higher vertex), by an Eigen LDLT solve with one vertex pinned.
std::vector<double> harmonic_with_jump(const Connectivity& c, const std::vector<double>& alpha,
                                       const std::vector<double>& jump) {
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(c.n_vertices);
  for (int e = 0; e < c.n_edges; ++e) {
    const int a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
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

}  // namespace

std::vector<double> linear_torus_foliation(const Connectivity& c, const std::vector<double>& alpha, int nu, int nv,
                                           double w) {
  auto ring = [nv](int v) { return v / nv; };
  std::vector<double> jump(c.n_edges, 0.0);
  for (int e = 0; e < c.n_edges; ++e) {
    const int a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
    // Oriented a -> b: crossing from ring nu-1 to ring 0 adds w.
    if (ring(a) == nu - 1 && ring(b) == 0) jump[e] = w;
    if (ring(a) == 0 && ring(b) == nu - 1) jump[e] = -w;
  }
  return harmonic_with_jump(c, alpha, jump);
}

std::vector<double> linear_one_loop_foliation(const Connectivity& c, const std::vector<double>& alpha,
                                              const std::vector<double>& F0, double w) {
  // The rungs (F0 > 0) carry the jump; orient them so that it sums to 0 around every face: a
  // strip face holds two rungs, and the second one's orientation follows from the first's.
  auto along = [&](int f, int e) {  // +1 if e, oriented low -> high vertex, runs with face f
    for (int i = 0; i < 3; ++i)  // face_edges[f][i] runs from corner i + 1 to corner i + 2
      if (c.face_edges[f][i] == e) return c.face_vertices[f][(i + 1) % 3] == c.edge_vertices[e][0] ? 1.0 : -1.0;
    return 0.0;
  };
  std::vector<double> jump(c.n_edges, 0.0);
  std::vector<int> todo;
  for (int e = 0; e < c.n_edges && todo.empty(); ++e)
    if (F0[e] > 0.0) jump[e] = w, todo.push_back(e);
  while (!todo.empty()) {
    const int e = todo.back();
    todo.pop_back();
    for (int f : c.edge_faces[e]) {
      int other = -1, rungs = 0;
      for (int x : c.face_edges[f])
        if (F0[x] > 0.0) ++rungs, other = x == e ? other : x;
      EXPECT_EQ(rungs, 2) << "F0 is not one loop's strip";
      if (rungs != 2) continue;
      const double want = -jump[e] * along(f, e) / along(f, other);
      if (jump[other] == 0.0) jump[other] = want, todo.push_back(other);
      else EXPECT_EQ(jump[other], want) << "the strip's rungs cannot be oriented";
    }
  }
  for (int e = 0; e < c.n_edges; ++e)
    EXPECT_EQ(F0[e] > 0.0, jump[e] != 0.0) << "a rung of F0 was not reached from the first";
  return harmonic_with_jump(c, alpha, jump);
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

std::vector<Loop> overlapping_strip_pair(const TriMesh& mesh, const Connectivity& c, int genus) {
  const auto candidates = candidate_loops(mesh, c);
  for (size_t i = 0; i < candidates.size(); ++i)
    for (size_t j = i + 1; j < candidates.size(); ++j) {
      std::vector<Loop> pair{{candidates[i], 1.0}, {candidates[j], 1.5}};
      try {
        validate_loops(c, genus, pair);
        initial_foliation(c, genus, pair, {false});
      } catch (const TopologyError& e) {
        if (std::string(e.what()).find("shares triangles with another loop's strip") != std::string::npos) return pair;
      }
    }
  return {};
}

std::vector<std::vector<Loop>> loop_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                   int how_many, unsigned seed) {
  return admissible_configurations(mesh, c, genus, how_many, seed);
}

namespace {

int corner_in(const Connectivity& c, int f, int v) {
  for (int i = 0; i < 3; ++i)
    if (c.face_vertices[f][i] == v) return i;
  return -1;
}

}  // namespace

double uv_angle_sum(const Connectivity& c, const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, int v) {
  double sum = 0.0;
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
    const int f = c.star_face[k], i = corner_in(c, f, v);
    const auto& q = corner_uv[f];
    const double ax = q[(i + 1) % 3][0] - q[i][0], ay = q[(i + 1) % 3][1] - q[i][1];
    const double bx = q[(i + 2) % 3][0] - q[i][0], by = q[(i + 2) % 3][1] - q[i][1];
    sum += std::atan2(ax * by - ay * bx, ax * bx + ay * by);
  }
  return sum;
}

int flipped_around(const Connectivity& c, const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, int v) {
  int n = 0;
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
    const auto& q = corner_uv[c.star_face[k]];
    n += (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]) < 0.0;
  }
  return n;
}

int expect_cone_angles(const Connectivity& c, const NaturalCoordsResult& r) {
  std::vector<int> index(c.n_vertices, 0);
  for (const OutputZero& z : r.output_zeros) index[z.vertex] += z.index;
  int short_of = 0;
  for (int v = 0; v < c.n_vertices; ++v) {
    const double expected = (2 - index[v]) * M_PI, sum = uv_angle_sum(c, r.corner_uv, v);
    const double turns = (expected - sum) / (2.0 * M_PI);
    const double j = std::round(turns);
    const int flipped = flipped_around(c, r.corner_uv, v);
    EXPECT_NEAR(turns, j, 1e-6) << "vertex " << v << ": UV angle sum " << sum / M_PI << " pi, expected "
                                << expected / M_PI << " pi less a multiple of 2 pi";
    EXPECT_GE(j, 0.0) << "vertex " << v << ": UV angle sum " << sum / M_PI << " pi, above " << expected / M_PI << " pi";
    EXPECT_LE(j, flipped) << "vertex " << v << ": UV angle sum " << sum / M_PI << " pi, expected " << expected / M_PI
                          << " pi with " << flipped << " flipped faces";
    short_of += j != 0.0;
  }
  return short_of;
}

}  // namespace hqd::test

// UVs computed on an intrinsic Delaunay triangulation, written back onto the input faces
// (uv_transfer.h): the flip log replays, charts are carried exactly, seams keep their transitions.
#include "support.h"

#include "hqd/generate.h"
#include "hqd/intrinsic.h"
#include "hqd/uv_transfer.h"

#include <cmath>

using namespace hqd;

namespace {

using Uv = std::array<double, 2>;

// A torus grid whose rows are sheared by `shift` quads per turn, each quad split along its LONG
// diagonal (as in test_intrinsic.cpp): hundreds of flips to Delaunay.  Vertex (i, j) = i * nv + j.
TriMesh sheared_torus(int nu, int nv, int shift, double R = 1.0, double r = 0.4) {
  TriMesh m;
  std::vector<TriMesh::VertexHandle> vh;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double th = 2 * M_PI * (i + double(shift) * j / nv) / nu, ph = 2 * M_PI * j / nv;
      vh.push_back(m.add_vertex({(R + r * std::cos(ph)) * std::cos(th), (R + r * std::cos(ph)) * std::sin(th), r * std::sin(ph)}));
    }
  auto id = [&](int i, int j) {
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

constexpr int kNu = 40, kNv = 16, kShift = 16;

// The angle coordinates of vertex v, (theta, phi) in [0, 2 pi)^2.
Uv angles(int v) {
  const int i = v / kNv, j = v % kNv;
  return {2 * M_PI * (i + double(kShift) * j / kNv) / kNu, 2 * M_PI * j / kNv};
}

// Per-corner angle coordinates on any triangulation of the sheared torus: each face unwrapped
// around its first corner (every face is small), and the seam of that chart as one-edge arcs
// (translations by multiples of 2 pi).
void angle_charts(const Connectivity& c, std::vector<std::array<Uv, 3>>& uv, std::vector<SeamArc>& arcs) {
  uv.assign(c.n_faces, {});
  for (int f = 0; f < c.n_faces; ++f) {
    const Uv a0 = angles(c.face_vertices[f][0]);
    for (int k = 0; k < 3; ++k) {
      Uv z = angles(c.face_vertices[f][k]);
      for (int d = 0; d < 2; ++d) z[d] -= 2 * M_PI * std::round((z[d] - a0[d]) / (2 * M_PI));
      uv[f][k] = z;
    }
  }
  arcs.clear();
  for (int e = 0; e < c.n_edges; ++e) {
    // Left face: holds the half-edge face_vertices[(k+1)%3] -> [(k+2)%3] with face_edges[f][k] == e.
    const int L = c.edge_faces[e][0], R = c.edge_faces[e][1];
    int k = 0;
    while (c.face_edges[L][k] != e) ++k;
    const int a = c.face_vertices[L][(k + 1) % 3], b = c.face_vertices[L][(k + 2) % 3];
    auto at = [&](int f, int v) {
      for (int i = 0; i < 3; ++i)
        if (c.face_vertices[f][i] == v) return uv[f][i];
      ADD_FAILURE() << "vertex not in face";
      return Uv{0, 0};
    };
    const Uv t = {at(R, a)[0] - at(L, a)[0], at(R, a)[1] - at(L, a)[1]};
    if (std::hypot(t[0], t[1]) < 1e-9) continue;
    SeamArc arc;
    arc.vertices = {a, b};
    arc.edges = {e};
    arc.sign = 1;
    arc.offset = t;
    arcs.push_back(arc);
  }
}

}  // namespace

TEST(UvTransfer, CarriesChartsThroughEveryFlip) {
  const auto L = test::load_tri_mesh(sheared_torus(kNu, kNv, kShift));
  const Connectivity c = build_connectivity(L.mesh);
  const IntrinsicTriangulation t = intrinsic_delaunay(c, edge_lengths(L.mesh, c));
  ASSERT_GT(t.flips.size(), 200u);
  std::vector<std::array<Uv, 3>> uv;
  std::vector<SeamArc> arcs;
  angle_charts(t.conn, uv, arcs);
  ASSERT_FALSE(arcs.empty());
  const TransferredUv out = transfer_uv_to_input(c, t, uv, arcs, {});
  ASSERT_EQ(static_cast<int>(out.corner_uv.size()), c.n_faces);
  // Every input corner holds its vertex's angles up to a whole turn, and each face is one chart.
  for (int f = 0; f < c.n_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const Uv z = out.corner_uv[f][k], a = angles(c.face_vertices[f][k]), z0 = out.corner_uv[f][0];
      for (int d = 0; d < 2; ++d) {
        const double turns = (z[d] - a[d]) / (2 * M_PI);
        EXPECT_NEAR(turns, std::round(turns), 1e-12) << "face " << f;
        EXPECT_LT(std::abs(z[d] - z0[d]), M_PI) << "face " << f;
      }
    }
  // Across a non-seam edge the corners are bit-identical; across a seam they differ by the arc's
  // translation, a whole number of turns.
  std::vector<char> seam(c.n_edges, 0);
  for (int e : out.seam_edges) seam[e] = 1;
  int seam_count = 0;
  for (int e = 0; e < c.n_edges; ++e) {
    const int F0 = c.edge_faces[e][0], F1 = c.edge_faces[e][1];
    for (int v : c.edge_vertices[e]) {
      int k0 = 0, k1 = 0;
      while (c.face_vertices[F0][k0] != v) ++k0;
      while (c.face_vertices[F1][k1] != v) ++k1;
      const Uv z0 = out.corner_uv[F0][k0], z1 = out.corner_uv[F1][k1];
      if (!seam[e]) {
        EXPECT_EQ(z0, z1) << "edge " << e;
      } else {
        for (int d = 0; d < 2; ++d) {
          const double turns = (z1[d] - z0[d]) / (2 * M_PI);
          EXPECT_NEAR(turns, std::round(turns), 1e-12);
        }
      }
    }
    seam_count += seam[e];
  }
  EXPECT_GT(seam_count, 0);
  // Each arc's transition holds at both ends of every edge (SeamArc convention).
  for (const auto& arc : out.seam_arcs)
    for (size_t i = 0; i < arc.edges.size(); ++i) {
      const int e = arc.edges[i], a = arc.vertices[i], b = arc.vertices[i + 1];
      int Lf = -1, Rf = -1;
      for (int f : c.edge_faces[e])
        for (int k = 0; k < 3; ++k)
          if (c.face_vertices[f][k] == a && c.face_vertices[f][(k + 1) % 3] == b) Lf = f;
      Rf = c.edge_faces[e][0] == Lf ? c.edge_faces[e][1] : c.edge_faces[e][0];
      ASSERT_GE(Lf, 0);
      for (int v : {a, b}) {
        int kl = 0, kr = 0;
        while (c.face_vertices[Lf][kl] != v) ++kl;
        while (c.face_vertices[Rf][kr] != v) ++kr;
        for (int d = 0; d < 2; ++d)
          EXPECT_NEAR(out.corner_uv[Rf][kr][d], arc.sign * out.corner_uv[Lf][kl][d] + arc.offset[d], 1e-12);
      }
    }
  // The seam of the angle chart cuts the torus open into one disk.
  std::vector<char> cut(c.n_edges, 0);
  for (int e : out.seam_edges) cut[e] = 1;
  EXPECT_TRUE(check_cut(c, cut).is_disk());
}

// With no flip the transfer is the identity.
TEST(UvTransfer, NoFlipsNoChange) {
  const auto L = test::load_tri_mesh(make_torus(12, 6));
  const Connectivity c = build_connectivity(L.mesh);
  IntrinsicTriangulation t = intrinsic_delaunay(c, edge_lengths(L.mesh, c));
  ASSERT_TRUE(t.flips.empty());
  std::vector<std::array<Uv, 3>> uv(c.n_faces);
  for (int f = 0; f < c.n_faces; ++f)
    for (int k = 0; k < 3; ++k) uv[f][k] = {double(c.face_vertices[f][k]), 0.5 * c.face_vertices[f][k]};
  const TransferredUv out = transfer_uv_to_input(c, t, uv, {}, {});
  for (int f = 0; f < c.n_faces; ++f) EXPECT_EQ(out.corner_uv[f], uv[f]);
  EXPECT_TRUE(out.seam_edges.empty());
}

TEST(UvTransfer, RejectsMismatchedInput) {
  const auto L = test::load_tri_mesh(make_torus(12, 6));
  const Connectivity c = build_connectivity(L.mesh);
  const IntrinsicTriangulation t = intrinsic_delaunay(c, edge_lengths(L.mesh, c));
  EXPECT_NE(test::error_of([&] { transfer_uv_to_input(c, t, {}, {}, {}); }).find("faces of UVs"), std::string::npos);
  std::vector<std::array<Uv, 3>> uv(c.n_faces);
  uv[3][1][0] = std::nan("");
  EXPECT_NE(test::error_of([&] { transfer_uv_to_input(c, t, uv, {}, {}); }).find("not finite"), std::string::npos);
}

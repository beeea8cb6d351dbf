// OBJ with per-corner UVs keeps the input's vertices and faces; the SVG shows every face.
#include "support.h"

#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/uv_output.h"

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hqd;

namespace {

// Torus grid UVs: corner (i, j) -> (i / nu, j / nv), unwrapped per face so each face is whole.
CornerUvs grid_uvs(const Connectivity& c, int nu, int nv) {
  CornerUvs uv(c.n_faces);
  for (int f = 0; f < c.n_faces; ++f) {
    const auto& fv = c.face_vertices[f];
    const int i0 = fv[0] / nv, j0 = fv[0] % nv;
    for (int k = 0; k < 3; ++k) {
      int i = fv[k] / nv, j = fv[k] % nv;
      if (i - i0 > 1) i -= nu;
      if (i0 - i > 1) i += nu;
      if (j - j0 > 1) j -= nv;
      if (j0 - j > 1) j += nv;
      uv[f][k] = {2.0 * i / nu, 1.0 * j / nv};
    }
  }
  return uv;
}

std::string temp(const std::string& name) { return (std::filesystem::temp_directory_path() / ("hqd_uv_" + name)).string(); }

}  // namespace

TEST(UvOutput, ObjKeepsVerticesAndFacesAndAddsNormalizedUvs) {
  const int nu = 12, nv = 6;
  const auto mesh = make_torus(nu, nv);
  const auto c = build_connectivity(mesh);
  const auto uv = grid_uvs(c, nu, nv);
  const auto path = temp("torus.obj");
  write_obj_with_uvs(path, mesh, uv);
  std::ifstream in(path);
  std::string line;
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<double, 2>> vt;
  std::vector<std::array<int, 6>> f;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      ss >> p[0] >> p[1] >> p[2];
      v.push_back(p);
    } else if (tag == "vt") {
      std::array<double, 2> t{};
      ss >> t[0] >> t[1];
      vt.push_back(t);
    } else if (tag == "f") {
      std::array<int, 6> x{};
      char slash;
      for (int k = 0; k < 3; ++k) ss >> x[2 * k] >> slash >> x[2 * k + 1];
      f.push_back(x);
    }
  }
  ASSERT_EQ(v.size(), mesh.n_vertices());
  ASSERT_EQ(f.size(), mesh.n_faces());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(v[i][0], mesh.point(OpenMesh::VertexHandle(static_cast<int>(i)))[0]);
  const auto norm = normalized_uvs(uv);
  double umax = 0, vmax = 0;
  for (size_t k = 0; k < f.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(f[k][2 * i] - 1, c.face_vertices[k][i]);
      const auto& t = vt[f[k][2 * i + 1] - 1];
      EXPECT_DOUBLE_EQ(t[0], norm[k][i][0]);
      EXPECT_DOUBLE_EQ(t[1], norm[k][i][1]);
      umax = std::max(umax, t[0]);
      vmax = std::max(vmax, t[1]);
    }
  EXPECT_DOUBLE_EQ(umax, 1.0);  // the longer side fills the square
  double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
  for (const auto& face : uv)
    for (const auto& p : face)
      for (int i = 0; i < 2; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  EXPECT_NEAR(vmax, (hi[1] - lo[1]) / (hi[0] - lo[0]), 1e-12);  // aspect kept
  EXPECT_LT(vt.size(), 3 * mesh.n_faces());  // corners with equal UVs share a vt
}

TEST(UvOutput, SvgDrawsFacesSeamsAndZeros) {
  const int nu = 12, nv = 6;
  const auto mesh = make_torus(nu, nv);
  const auto c = build_connectivity(mesh);
  SvgOptions o;
  o.seam_edges = {c.edge_between(0, 1), c.edge_between(1, 2)};
  o.zero_vertices = {7};
  const auto path = temp("torus.svg");
  write_uv_svg(path, c, grid_uvs(c, nu, nv), o);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<path"), static_cast<size_t>(c.n_faces));
  EXPECT_EQ(count("<line"), 4u);  // two seam edges, each seen from its two faces
  EXPECT_EQ(count("<circle"), 1u);
}

TEST(UvOutput, NonFiniteOrDegenerateUvsAreRefused) {
  const auto mesh = make_torus(6, 4);
  CornerUvs uv(mesh.n_faces());
  EXPECT_THROW(normalized_uvs(uv), InvalidInput);  // all zero: degenerate
  uv[0][0] = {std::nan(""), 0.0};
  EXPECT_THROW(write_obj_with_uvs(temp("nan.obj"), mesh, uv), InvalidInput);
}

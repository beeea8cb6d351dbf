// Mesh input and checks: counts, genus, and every defect named by its own error.
#include "support.h"

#include "hqd/errors.h"
#include "hqd/generate.h"

#include <filesystem>
#include <fstream>

using namespace hqd;

namespace {

MeshSoup tetrahedron() {
  MeshSoup s;
  s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return s;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("hqd_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

using test::error_of;

}  // namespace

TEST(MeshIo, TetrahedronIsClosedGenusZeroAndRefused) {
  const auto r = check_soup(tetrahedron());
  EXPECT_EQ(r.vertices, 4);
  EXPECT_EQ(r.edges, 6);
  EXPECT_EQ(r.faces, 4);
  EXPECT_EQ(r.genus, 0);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_NE(error_of([&] { require_parameterizable(r); }).find("genus 0"), std::string::npos);
}

TEST(MeshIo, OpenMeshIsNamed) {
  auto s = tetrahedron();
  s.triangles.pop_back();
  const auto r = check_soup(s);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.boundary_edges, 3);
  EXPECT_NE(error_of([&] { require_parameterizable(r); }).find("open"), std::string::npos);
}

TEST(MeshIo, NonManifoldEdgeAndVertex) {
  auto s = tetrahedron();
  s.points.push_back({1, 1, 1});
  s.triangles.push_back({0, 1, 4});  // a third face on edge 0-1
  auto r = check_soup(s);
  EXPECT_EQ(r.non_manifold_edges, 1);
  EXPECT_NE(error_of([&] { require_parameterizable(r); }).find("not manifold"), std::string::npos);

  // Two tetrahedra sharing only vertex 0: a non-manifold vertex.
  MeshSoup two = tetrahedron();
  for (int i = 1; i < 4; ++i) {
    const auto p = tetrahedron().points[i];
    two.points.push_back({-p[0], -p[1], -p[2]});
  }
  for (auto t : tetrahedron().triangles) {
    std::array<int, 3> u{};
    for (int i = 0; i < 3; ++i) u[i] = t[i] == 0 ? 0 : t[i] + 3;
    two.triangles.push_back(u);
  }
  r = check_soup(two);
  EXPECT_EQ(r.non_manifold_vertices, 1);
  EXPECT_EQ(r.components, 1);
}

TEST(MeshIo, DegenerateFacesAreCounted) {
  auto s = tetrahedron();
  s.points.push_back({0.5, 0, 0});
  s.triangles.push_back({0, 1, 4});  // zero area
  s.triangles.push_back({1, 1, 2});  // repeated corner
  const auto r = check_soup(s);
  EXPECT_EQ(r.degenerate_faces, 2);
  EXPECT_NE(error_of([&] { require_parameterizable(r); }).find("degenerate"), std::string::npos);
}

TEST(MeshIo, FileErrorsAreInvalidInput) {
  EXPECT_THROW(read_soup("/nonexistent/mesh.obj"), InvalidInput);
  const auto bad = write_temp("bad.off", "OFF\n3 1 0\n0 0 0\n1 0\n");
  EXPECT_THROW(read_soup(bad), InvalidInput);
  const auto unknown = write_temp("mesh.xyz", "1 2 3\n");
  EXPECT_THROW(read_soup(unknown), InvalidInput);
}

TEST(MeshIo, ObjWithQuadsAndTexcoordsIsTriangulatedInOrder) {
  // A cube of quads, with texture coordinates the reader must ignore.
  std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvt 0 0\n";
  obj += "f 1/1 4/1 3/1 2/1\nf 5/1 6/1 7/1 8/1\nf 1/1 2/1 6/1 5/1\nf 2/1 3/1 7/1 6/1\nf 3/1 4/1 8/1 7/1\nf 4/1 1/1 5/1 8/1\n";
  const auto soup = read_soup(write_temp("cube.obj", obj));
  EXPECT_EQ(soup.points.size(), 8u);
  EXPECT_EQ(soup.triangles.size(), 12u);
  EXPECT_EQ(soup.polygons_triangulated, 6);
  EXPECT_EQ(soup.triangles[0], (std::array<int, 3>{0, 3, 2}));
  const auto r = check_soup(soup);
  EXPECT_TRUE(r.closed_manifold());
  EXPECT_EQ(r.genus, 0);
}

TEST(MeshIo, GeneratedSurfacesHaveTheirGenus) {
  for (int g = 1; g <= 6; ++g) {
    const auto mesh = generate_surface({g, 10});
    const auto r = check_soup(soup_of(mesh));
    EXPECT_TRUE(r.closed_manifold()) << "genus " << g;
    EXPECT_EQ(r.genus, g);
  }
  const auto t = check_soup(soup_of(make_torus(16, 8)));
  EXPECT_EQ(t.genus, 1);
  EXPECT_EQ(t.vertices, 128);
}

TEST(MeshIo, SharedMeshesMatchTheirManifest) {
  struct Expect {
    const char* file;
    int genus, vertices, faces;
  };
  const Expect all[] = {{"trefoil_knot_1k.off", 1, 1440, 2880}, {"eight_5k.off", 2, 5544, 11092},
                        {"3holes_4k.off", 3, 3596, 7200},      {"fertility_4k.off", 4, 4494, 9000},
                        {"kitten_53k.obj", 1, 53123, 106246},  {"spot_3k.off", 0, 2930, 5856}};
  int found = 0;
  for (const auto& e : all) {
    const auto path = test::shared_mesh(e.file);
    if (!path) continue;
    ++found;
    const auto r = check_soup(read_soup(*path));
    EXPECT_EQ(r.genus, e.genus) << e.file;
    EXPECT_EQ(r.vertices, e.vertices) << e.file;
    EXPECT_EQ(r.faces, e.faces) << e.file;
    EXPECT_TRUE(r.closed_manifold()) << e.file;
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

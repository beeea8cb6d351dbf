#include "support.h"

#include <algorithm>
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

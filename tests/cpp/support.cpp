#include "support.h"

#include <algorithm>
#include <filesystem>
#include <set>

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
  const auto candidates = candidate_loops(mesh, c);
  std::mt19937 rng(seed);
  std::vector<std::vector<Loop>> out;
  std::set<std::vector<std::vector<int>>> seen;
  const int max_count = genus == 1 ? 1 : 3 * genus - 3;
  for (int attempt = 0; attempt < 20 * how_many && static_cast<int>(out.size()) < how_many; ++attempt) {
    std::vector<int> order(candidates.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    if (attempt > 0) std::shuffle(order.begin(), order.end(), rng);
    const int count = 1 + attempt % max_count;
    auto loops = greedy_admissible(c, genus, candidates, order, count, 1.0);
    if (static_cast<int>(loops.size()) != count) continue;
    std::vector<std::vector<int>> key;
    for (const auto& L : loops) key.push_back(L.vertices);
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) continue;
    // Varied weights, as a user would set them.
    for (size_t i = 0; i < loops.size(); ++i) loops[i].weight = 1.0 + 0.5 * static_cast<double>(i);
    out.push_back(std::move(loops));
  }
  return out;
}

}  // namespace hqd::test

// Benchmark of the diffusion (not a test): three-step versus GTP.
//
//   bench_diffusion scaling  [--cap MOVES] [--tol T] MESH_OR_GENERATOR...
//   bench_diffusion robustness [--configs N] [--tol T] [--cap MOVES] MESH...
//
// A mesh argument is a file, or "gen:G:RES" for generate_surface({G, RES}).
// `scaling` uses the first automatic loop of each mesh; it prints a Markdown table of vertices,
// moves, energy, seconds, poles and zeros per method.  `robustness` runs N automatic loop
// configurations per mesh and counts how many end with poles under each method.
#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/loop_search.h"
#include "hqd/pipeline.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace hqd;

namespace {

LoadedMesh load(const std::string& arg) {
  if (arg.rfind("gen:", 0) == 0) {
    int g = 0, res = 0;
    if (std::sscanf(arg.c_str(), "gen:%d:%d", &g, &res) != 2) throw InvalidInput("bad generator spec " + arg);
    return load_mesh(soup_of(generate_surface({g, res})));
  }
  return load_mesh(arg);
}

std::string label(const std::string& arg) {
  const auto slash = arg.find_last_of('/');
  return slash == std::string::npos ? arg : arg.substr(slash + 1);
}

std::vector<std::vector<Loop>> configurations(const LoadedMesh& m, int how_many, unsigned seed) {
  return admissible_configurations(m.mesh, build_connectivity(m.mesh), m.report.genus, how_many, seed);
}

FoliateResult run(const LoadedMesh& m, const std::vector<Loop>& loops, DiffusionMethod method, double tol, long long cap) {
  FoliateOptions o;
  o.diffusion.method = method;
  o.diffusion.tolerance = tol;
  o.diffusion.max_moves = cap;
  return foliate(m.mesh, m.report, loops, o);
}

int scaling(const std::vector<std::string>& meshes, double tol, long long cap) {
  std::printf("| mesh | genus | vertices | method | moves | moves/vertex | energy | seconds | converged | poles | zeros |\n");
  std::printf("|---|---:|---:|---|---:|---:|---:|---:|---|---:|---:|\n");
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, 1, 1);
    if (configs.empty()) continue;
    for (auto method : {DiffusionMethod::ThreeStep, DiffusionMethod::Gtp}) {
      const auto r = run(m, configs[0], method, tol, cap);
      std::printf("| %s | %d | %d | %s | %lld | %.0f | %.9g | %.2f | %s | %zu | %zu |\n", label(arg).c_str(),
                  m.report.genus, m.report.vertices, method == DiffusionMethod::Gtp ? "gtp" : "three-step",
                  r.diffusion.moves, static_cast<double>(r.diffusion.moves) / m.report.vertices, r.diffusion.energy,
                  r.seconds_total, r.diffusion.converged ? "yes" : (cap > 0 && r.diffusion.moves >= cap ? "no (cap)" : "no (stalled)"), r.singularities.poles.size(),
                  r.singularities.zeros.size());
      std::fflush(stdout);
    }
  }
  return 0;
}

int robustness(const std::vector<std::string>& meshes, int n, double tol, long long cap) {
  std::printf("| mesh | genus | configurations | three-step with poles | GTP with poles | three-step not converged | GTP not converged | GTP energy above three-step (>1e-4 rel.) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  int total = 0, tp = 0, gp = 0;
  for (const auto& arg : meshes) {
    const auto m = load(arg);
    const auto configs = configurations(m, n, 7);
    int t_poles = 0, g_poles = 0, t_nc = 0, g_nc = 0, g_higher = 0;
    for (const auto& loops : configs) {
      const auto t = run(m, loops, DiffusionMethod::ThreeStep, tol, cap);
      const auto g = run(m, loops, DiffusionMethod::Gtp, tol, cap);
      t_poles += !t.singularities.poles.empty();
      g_poles += !g.singularities.poles.empty();
      t_nc += !t.diffusion.converged;
      g_nc += !g.diffusion.converged;
      g_higher += g.diffusion.energy > t.diffusion.energy * (1 + 1e-4);
    }
    std::printf("| %s | %d | %zu | %d | %d | %d | %d | %d |\n", label(arg).c_str(), m.report.genus, configs.size(), t_poles,
                g_poles, t_nc, g_nc, g_higher);
    std::fflush(stdout);
    total += static_cast<int>(configs.size());
    tp += t_poles;
    gp += g_poles;
  }
  std::printf("| **all** | | %d | %d | %d | | | |\n", total, tp, gp);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_diffusion scaling|robustness [--configs N] [--tol T] [--cap MOVES] MESH...\n");
    return 2;
  }
  const std::string mode = argv[1];
  double tol = 1e-5;
  long long cap = 0;
  int n = 10;
  std::vector<std::string> meshes;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tol") && i + 1 < argc) tol = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--cap") && i + 1 < argc) cap = std::atoll(argv[++i]);
    else if (!std::strcmp(argv[i], "--configs") && i + 1 < argc) n = std::atoi(argv[++i]);
    else meshes.push_back(argv[i]);
  }
  try {
    if (mode == "scaling") return scaling(meshes, tol, cap);
    if (mode == "robustness") return robustness(meshes, n, tol, cap);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
  return 2;
}

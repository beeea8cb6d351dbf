#include "hqd/parameterize.h"

#include "hqd/errors.h"

#include <chrono>

namespace hqd {

namespace {

// Reports a stage boundary through the diffusion's callback (so one callback sees every stage).
void announce(const ParameterizeOptions& o, const std::string& stage, double fraction) {
  const auto& cb = o.foliate.diffusion.progress;
  if (!cb) return;
  Progress p;
  p.stage = stage;
  p.fraction = fraction;
  if (!cb(p)) throw Cancelled("cancelled during " + stage);
}

}  // namespace

ParameterizeResult parameterize(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                                const ParameterizeOptions& opts) {
  const auto t0 = std::chrono::steady_clock::now();
  ParameterizeResult r;
  r.mesh_report = report;
  if (loops.empty()) {
    announce(opts, "loops", 0.0);
    r.loops = automatic_loops(mesh, build_connectivity(mesh), report.genus, opts.auto_loops);
    r.automatic_loops = true;
  } else {
    r.loops = loops;
  }
  const Connectivity conn = build_connectivity(mesh);
  std::vector<int> uncut;
  for (const auto& [a, b] : opts.uncut_edges) {
    const int e = (a >= 0 && a < conn.n_vertices && b >= 0 && b < conn.n_vertices) ? conn.edge_between(a, b) : -1;
    if (e < 0) throw InvalidInput("uncut edge (" + std::to_string(a) + ", " + std::to_string(b) + ") is not an edge of the mesh");
    uncut.push_back(e);
  }
  r.foliation = foliate(mesh, report, r.loops, opts.foliate);
  r.warnings = r.foliation.warnings;
  const auto& s = r.foliation.singularities;
  if (!s.poles.empty())
    throw SolverError(std::to_string(s.poles.size()) +
                      " poles remain after the diffusion: the foliation is not harmonic, no natural coordinates");
  announce(opts, "natural coordinates", 0.0);
  NaturalCoordsOptions co = opts.coords;
  co.uncut_edges.insert(co.uncut_edges.end(), uncut.begin(), uncut.end());
  // The paper's v is the Hodge dual for the weights F is harmonic for (on the input's edges).
  if (co.dual_weights.empty() && !(r.foliation.intrinsic && !r.foliation.working.flips.empty()))
    co.dual_weights = r.foliation.alpha;
  r.coords = natural_coordinates(mesh, r.foliation.conn, r.foliation.diffusion.values, s.zeros, r.foliation.tau, co);
  r.warnings.insert(r.warnings.end(), r.coords.warnings.begin(), r.coords.warnings.end());
  {
    std::vector<char> on_seam(conn.n_edges, 0);
    for (int e : r.coords.seam_edges) on_seam[e] = 1;
    int crossed = 0;
    for (int e : uncut) crossed += on_seam[e];
    if (crossed > 0)
      r.warnings.push_back("the seam runs along " + std::to_string(crossed) + " of the edges marked uncut");
  }
  if (r.coords.metrics.qc_max > 1e3)
    r.warnings.push_back("some faces are nearly degenerate in UV (qc_max " + std::to_string(r.coords.metrics.qc_max) +
                         "): two zeros very close together");
  announce(opts, "natural coordinates", 1.0);
  r.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ParameterizeResult parameterize(const MeshSoup& soup, const std::vector<Loop>& loops, const ParameterizeOptions& opts) {
  validate_soup(soup);
  const LoadedMesh loaded = load_mesh(soup);
  return parameterize(loaded.mesh, loaded.report, loops, opts);
}

}  // namespace hqd

#include "binding_core.h"

#include "hqd/errors.h"
#include "hqd/loop_search.h"
#include "hqd/report.h"

#include <cmath>

namespace hqd::binding {

MeshSoup soup_from_arrays(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles) {
  MeshSoup soup;
  soup.points.resize(static_cast<size_t>(n_vertices));
  for (long long i = 0; i < n_vertices; ++i)
    soup.points[i] = {vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]};
  soup.triangles.resize(static_cast<size_t>(n_triangles));
  for (long long f = 0; f < n_triangles; ++f)
    for (int k = 0; k < 3; ++k) {
      const long long x = triangles[3 * f + k];
      if (x < 0 || x >= n_vertices)
        throw InvalidInput("triangle " + std::to_string(f) + " refers to vertex " + std::to_string(x) + ", but there are " +
                           std::to_string(n_vertices) + " vertices");
      soup.triangles[f][k] = static_cast<int>(x);
    }
  return soup;
}

std::vector<Loop> loops_from(const std::vector<std::vector<long long>>* loops, const std::vector<double>* weights,
                             size_t n_vertices) {
  std::vector<Loop> out;
  if (!loops) {
    if (weights && !weights->empty()) throw InvalidInput("weights given without loops");
    return out;
  }
  if (weights && weights->size() != loops->size())
    throw InvalidInput(std::to_string(weights->size()) + " weights for " + std::to_string(loops->size()) + " loops");
  for (size_t i = 0; i < loops->size(); ++i) {
    Loop L;
    for (long long x : (*loops)[i]) {
      if (x < 0 || x >= static_cast<long long>(n_vertices))
        throw InvalidInput("loop " + std::to_string(i) + " refers to vertex " + std::to_string(x) + ", but there are " +
                           std::to_string(n_vertices) + " vertices");
      L.vertices.push_back(static_cast<int>(x));
    }
    L.weight = weights ? (*weights)[i] : 1.0;
    out.push_back(std::move(L));
  }
  return out;
}

ParameterizeOptions parameterize_options(const ParameterizeArgs& a, size_t n_vertices) {
  ParameterizeOptions o;
  o.auto_loops.mode = parse_auto_loop_mode(a.auto_mode);
  if (a.v_method == "lsq") o.coords.v_method = VMethod::Lsq;
  else if (a.v_method == "dual") o.coords.v_method = VMethod::Dual;
  else throw InvalidInput("v_method must be 'lsq' or 'dual', got '" + a.v_method + "'");
  if (a.diffusion == "three-step") o.foliate.diffusion.method = DiffusionMethod::ThreeStep;
  else if (a.diffusion == "gtp") o.foliate.diffusion.method = DiffusionMethod::Gtp;
  else throw InvalidInput("diffusion must be 'three-step' or 'gtp', got '" + a.diffusion + "'");
  o.foliate.diffusion.tolerance = a.tolerance;  // checked by the library (check_diffusion_options)
  o.foliate.diffusion.max_moves = a.max_moves;
  if (a.solver == "fast") o.foliate.diffusion.solver = DiffusionSolver::Fast;
  else if (a.solver == "whitehead") o.foliate.diffusion.solver = DiffusionSolver::Whitehead;
  else throw InvalidInput("solver must be 'fast' or 'whitehead', got '" + a.solver + "'");
  if (a.triangulation == "clamp") o.foliate.triangulation = Triangulation::Clamp;
  else if (a.triangulation == "intrinsic") o.foliate.triangulation = Triangulation::IntrinsicDelaunay;
  else if (a.triangulation == "auto") o.foliate.triangulation = Triangulation::Auto;
  else throw InvalidInput("triangulation must be 'auto', 'intrinsic' or 'clamp', got '" + a.triangulation + "'");
  if (a.coarse_to_fine == "auto") o.foliate.coarse_to_fine = true;
  else if (a.coarse_to_fine == "subdivision") o.foliate.coarse_to_fine = true, o.foliate.coarse_intrinsic = false;
  else if (a.coarse_to_fine == "off") o.foliate.coarse_to_fine = false;
  else throw InvalidInput("coarse_to_fine must be 'auto', 'subdivision' or 'off', got '" + a.coarse_to_fine + "'");
  if (a.poles == "cones") o.poles = PolePolicy::Cones;
  else if (a.poles == "error") o.poles = PolePolicy::Error;
  else throw InvalidInput("poles must be 'cones' or 'error', got '" + a.poles + "'");
  for (const auto& e : a.uncut_edges) {
    for (long long x : e)
      if (x < 0 || x >= static_cast<long long>(n_vertices))
        throw InvalidInput("uncut edge refers to vertex " + std::to_string(x) + ", but there are " +
                           std::to_string(n_vertices) + " vertices");
    o.uncut_edges.push_back({static_cast<int>(e[0]), static_cast<int>(e[1])});
  }
  return o;
}

ParameterizeOutput run_parameterize(const MeshSoup& soup, const std::vector<Loop>& loops, const ParameterizeOptions& o) {
  validate_soup(soup);
  const LoadedMesh loaded = load_mesh(soup);
  ParameterizeOutput out;
  out.result = parameterize(loaded.mesh, loaded.report, loops, o);
  const ParameterizeResult& r = out.result;
  out.report_json = parameterize_report_json(loaded.mesh, r, o).dump();
  const auto& c = r.foliation.conn;
  out.corner_uv = corners_in_soup_order(soup, c, r.coords.corner_uv);
  out.corner_uv_unit = corners_in_soup_order(soup, c, normalized_uvs(r.coords.corner_uv));
  for (int e : r.coords.seam_edges) out.seam_edges.push_back({c.edge_vertices[e][0], c.edge_vertices[e][1]});
  for (const auto& e : c.edge_vertices) out.edges.push_back({e[0], e[1]});
  return out;
}

FoundLoops run_automatic_loops(const MeshSoup& soup, const std::string& mode, bool allow_fewer) {
  AutoLoopOptions o;
  o.mode = parse_auto_loop_mode(mode);
  validate_soup(soup);
  const LoadedMesh loaded = load_mesh(soup);
  const Connectivity c = build_connectivity(loaded.mesh);
  AutoLoops found = allow_fewer ? automatic_loops_or_fewer(loaded.mesh, c, loaded.report.genus, o)
                                : AutoLoops{automatic_loops(loaded.mesh, c, loaded.report.genus, o), {}};
  FoundLoops out;
  for (auto& L : found.loops) out.cycles.push_back(std::move(L.vertices));
  out.shortfall = std::move(found.shortfall);
  return out;
}

std::string run_check_mesh(const MeshSoup& soup) {
  validate_soup(soup);
  return mesh_report_json(check_soup(soup)).dump();
}

}  // namespace hqd::binding

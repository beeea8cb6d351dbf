#include "hqd/parameterize.h"

#include "hqd/errors.h"
#include "hqd/uv_transfer.h"

#include <chrono>
#include <string>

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
  check_diffusion_options(opts.foliate.diffusion);  // before the loop search
  const auto t0 = std::chrono::steady_clock::now();
  ParameterizeResult r;
  r.mesh_report = report;
  std::string shortfall;
  if (loops.empty()) {
    announce(opts, "loops", 0.0);
    AutoLoops found = automatic_loops_or_fewer(mesh, build_connectivity(mesh), report.genus, opts.auto_loops);
    r.loops = std::move(found.loops);
    shortfall = std::move(found.shortfall);
    r.automatic_loops = true;
    r.seconds_loops = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
  // Automatic loops' weights are the library's to choose: where their run keeps poles, the
  // loops nearest them are lowered (pipeline.h, PoleRelief); r.loops gets the weights used.
  r.foliation = r.automatic_loops ? foliate_with_pole_relief(mesh, report, r.loops, opts.foliate, opts.pole_relief)
                                  : foliate(mesh, report, r.loops, opts.foliate);
  r.warnings = r.foliation.warnings;
  if (!shortfall.empty()) r.warnings.insert(r.warnings.begin(), shortfall);
  // Auto's redo on the input triangulation (below) is given the loops found, so it says nothing
  // about how they were found: that is added back here, before why it was redone.
  auto redone_on_input = [&](ParameterizeResult& clamped, const std::string& why) {
    clamped.automatic_loops = r.automatic_loops;
    clamped.warnings.insert(clamped.warnings.begin(), why);
    if (!shortfall.empty()) clamped.warnings.insert(clamped.warnings.begin(), shortfall);
    clamped.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return std::move(clamped);
  };
  // With flips, the natural coordinates are computed where the foliation lives (the intrinsic
  // triangulation) and written back onto the input's faces (uv_transfer.h).
  const FoliateResult& fr = r.foliation;
  const bool on_working = fr.intrinsic && !fr.working.flips.empty();
  const auto& s = on_working ? fr.working_singularities : fr.singularities;
  std::string pole_where;
  // The cone points of the map: the zeros, and (PolePolicy::Cones, poles_can_be_cones) the poles.
  std::vector<Singularity> cones = s.zeros;
  const bool mapped = opts.poles == PolePolicy::Cones && poles_can_be_cones(fr);
  if (mapped) cones.insert(cones.end(), s.poles.begin(), s.poles.end());
  if (!s.poles.empty()) {
    // Where they are, so that loops can be moved away from them: input vertex ids (the working
    // triangulation has the same vertices; its faces are not the input's).
    std::string where;
    int shown = 0, in_faces = 0;
    for (const auto& p : s.poles) {
      if (p.is_face) {
        ++in_faces;
      } else if (shown < 8) {
        where += (shown++ ? ", " : "") + std::to_string(p.id);
      }
    }
    const int more = static_cast<int>(s.poles.size()) - in_faces - shown;
    if (shown)
      where = (shown + more == 1 ? "at vertex " : "at vertices ") + where +
              (more > 0 ? " and " + std::to_string(more) + " more" : "");
    if (in_faces) where += (shown ? "; " : "") + std::to_string(in_faces) + " inside faces";
    // Only a converged run's one-prong vertex poles are stuck points of a balanced foliation; an
    // unconverged run's are unfinished work, and a pole face breaks the integration.
    const bool converged = fr.diffusion.converged;
    if (!mapped)
      throw SolverError(std::to_string(s.poles.size()) + " poles remain after the diffusion (" + where + ")" +
                        (converged ? ""
                         : fr.diffusion.hit_move_cap ? ", which stopped at the move cap (" + std::to_string(fr.diffusion.moves) +
                                                           " moves; raise max_moves, --max-moves)"
                                                     : ", which did not converge") +
                        ": the foliation is not harmonic, no natural coordinates");
    pole_where = where;  // the warning, once the natural coordinates say what became of them
  }
  announce(opts, "natural coordinates", 0.0);
  const auto t_coords = std::chrono::steady_clock::now();
  NaturalCoordsOptions co = opts.coords;
  co.vertex_poles_as_cones = opts.poles == PolePolicy::Cones;
  co.uncut_edges.insert(co.uncut_edges.end(), uncut.begin(), uncut.end());
  // The paper's v is the Hodge dual for the weights F is harmonic for.
  if (co.dual_weights.empty()) co.dual_weights = fr.alpha;
  // The diffusion's elimination order, on the triangulation the coordinates are computed on.
  if (co.vertex_order.empty()) co.vertex_order = fr.diffusion.elimination_order;
  if (!on_working) {
    r.coords = natural_coordinates(mesh, fr.conn, fr.diffusion.values, cones, fr.tau, co);
  } else {
    const IntrinsicTriangulation& W = fr.working;
    // An edge id that was never flipped still joins the same vertices; flipped ones are not input
    // edges any more, so only the others can be kept off the cut there.
    std::vector<char> flipped(conn.n_edges, 0);
    for (const auto& f : W.flips) flipped[f.edge] = 1;
    std::vector<int> kept;
    for (int e : co.uncut_edges)
      if (e >= 0 && e < conn.n_edges && !flipped[e]) kept.push_back(e);
    co.uncut_edges = kept;
    std::vector<std::array<double, 3>> positions(mesh.n_vertices());
    for (int v = 0; v < conn.n_vertices; ++v) {
      const auto p = mesh.point(OpenMesh::VertexHandle(v));
      positions[v] = {p[0], p[1], p[2]};
    }
    NaturalCoordsResult w;
    try {
      w = natural_coordinates(W.conn, W.length, positions, fr.working_values, cones, fr.tau, co);
    } catch (const SolverError& e) {
      if (opts.foliate.triangulation != Triangulation::Auto) throw;
      // Auto: the input triangulation instead, saying why.
      ParameterizeOptions o = opts;
      o.foliate.triangulation = Triangulation::Clamp;
      ParameterizeResult clamped = parameterize(mesh, report, r.loops, o);
      return redone_on_input(clamped, std::string("natural coordinates on the intrinsic Delaunay triangulation failed (") +
                                          e.what() + "); the input triangulation with clamped weights was used");
    }
    std::vector<int> zero_vertices;
    for (const auto& z : w.output_zeros) zero_vertices.push_back(z.vertex);
    TransferredUv t = transfer_uv_to_input(conn, W, w.corner_uv, w.seam_arcs, zero_vertices, uncut);
    r.coords = std::move(w);
    r.coords.corner_uv = std::move(t.corner_uv);
    r.coords.seam_edges = std::move(t.seam_edges);
    r.coords.seam_arc_of_edge = std::move(t.seam_arc_of_edge);
    r.coords.seam_arcs = std::move(t.seam_arcs);
    r.coords.metrics = uv_metrics(mesh, conn, r.coords.corner_uv, r.coords.seam_arcs);
    std::vector<char> cut(conn.n_edges, 0);
    for (int e : r.coords.seam_edges) cut[e] = 1;
    r.coords.cut = check_cut(conn, cut);
    if (!r.coords.cut.is_disk())
      r.warnings.push_back((r.coords.cut.components == 1
                                ? std::string("the seam on the input leaves one piece that is not a disk")
                                : "the seam on the input cuts it into " + std::to_string(r.coords.cut.components) +
                                      " pieces") +
                           " (Euler characteristic " + std::to_string(r.coords.cut.euler_characteristic) +
                           ", a disk has 1): written back from the intrinsic triangulation");
  }
  if (mapped && !s.poles.empty()) {
    // The foliation's warning says how many remain; this one says where and what they became:
    // cone points of angle pi, or (merged with a coincident simple zero) regular points.
    int cones_made = 0, merged = 0;
    for (const OutputZero& oz : r.coords.output_zeros)
      for (int m : oz.members)
        if (r.coords.zeros[m].index > 0) (oz.index > 0 ? cones_made : merged) += 1;
    const int total = static_cast<int>(s.poles.size());
    const bool one = total == 1;
    auto made = [](int k) {
      return std::string(k == 1 ? "made a cone point" : "made cone points") + " of angle pi in the UVs, besides the zeros";
    };
    auto joined = [](int k) {
      return std::string(k == 1 ? "merged with a zero into a regular point" : "merged with zeros into regular points");
    };
    std::string what;
    if (merged == 0) what = made(total);
    else if (cones_made == 0) what = joined(total);
    else what = std::to_string(cones_made) + " " + made(cones_made) + ", " + std::to_string(merged) + " " + joined(merged);
    r.warnings.push_back(std::to_string(s.poles.size()) + (one ? " pole (" : " poles (") + pole_where + ") left by the diffusion: " +
                         what + "; moving or adding loops there, a lower weight on the loop nearest " + (one ? "it" : "them") +
                         ", or another loop mode, may avoid " + (one ? "it" : "them"));
  }
  r.warnings.insert(r.warnings.end(), r.coords.warnings.begin(), r.coords.warnings.end());
  {
    std::vector<char> on_seam(conn.n_edges, 0);
    for (int e : r.coords.seam_edges) on_seam[e] = 1;
    int crossed = 0;
    for (int e : uncut) crossed += on_seam[e];
    // Auto: the seam written back from the intrinsic triangulation may run along an edge the
    // caller needs uncut (a quad's diagonal); then the input triangulation is used instead.
    if (crossed > 0 && opts.foliate.triangulation == Triangulation::Auto && on_working) {
      ParameterizeOptions o = opts;
      o.foliate.triangulation = Triangulation::Clamp;
      ParameterizeResult clamped = parameterize(mesh, report, r.loops, o);
      return redone_on_input(clamped, "the seam from the intrinsic Delaunay triangulation ran along " +
                                          std::to_string(crossed) +
                                          " edges marked uncut; the input triangulation with clamped weights was used");
    }
    if (crossed > 0)
      r.warnings.push_back("the seam runs along " + std::to_string(crossed) + " of the edges marked uncut");
  }
  if (r.coords.metrics.qc_max > 1e3)
    r.warnings.push_back("some faces are nearly degenerate in UV (qc_max " + std::to_string(r.coords.metrics.qc_max) +
                         "): two zeros very close together");
  announce(opts, "natural coordinates", 1.0);
  r.seconds_coords = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_coords).count();
  r.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ParameterizeResult parameterize(const MeshSoup& soup, const std::vector<Loop>& loops, const ParameterizeOptions& opts) {
  validate_soup(soup);
  const LoadedMesh loaded = load_mesh(soup);
  return parameterize(loaded.mesh, loaded.report, loops, opts);
}

}  // namespace hqd

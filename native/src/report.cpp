#include "hqd/report.h"

namespace hqd {

nlohmann::json mesh_report_json(const MeshReport& r) {
  return {{"vertices", r.vertices},
          {"faces", r.faces},
          {"edges", r.edges},
          {"genus", r.genus},
          {"components", r.components},
          {"boundary_loops", r.boundary_loops},
          {"boundary_edges", r.boundary_edges},
          {"non_manifold_edges", r.non_manifold_edges},
          {"non_manifold_vertices", r.non_manifold_vertices},
          {"inconsistent_edges", r.inconsistent_edges},
          {"degenerate_faces", r.degenerate_faces},
          {"unreferenced_vertices", r.unreferenced_vertices},
          {"non_delaunay_edges", r.non_delaunay_edges},
          {"polygons_triangulated", r.polygons_triangulated}};
}

static nlohmann::json singularities_json(const TriMesh& mesh, const Connectivity& c,
                                         const std::vector<Singularity>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : list) {
    const auto p = singularity_position(mesh, c, s);
    out.push_back({{"element", s.is_face ? "face" : "vertex"}, {"id", s.id}, {"index", s.index}, {"position", p}});
  }
  return out;
}

nlohmann::json foliate_report_json(const TriMesh& mesh, const MeshReport& report, const FoliateResult& r,
                                   const std::string& diffusion) {
  nlohmann::json loops = nlohmann::json::array();
  for (const auto& L : r.loops)
    loops.push_back({{"length", L.vertices.size()}, {"weight", L.weight}, {"side", L.side == Side::Left ? "left" : "right"}});
  const auto& d = r.diffusion;
  // The foliation lives on the triangulation the diffusion ran on: with the intrinsic one, its
  // zeros and poles are those (face ids are intrinsic faces, positions their corners' centroid);
  // the values carried back onto the input's edges are summarised under "carried_back".
  const bool on_working = r.intrinsic && !r.working.flips.empty();
  const Connectivity& wc = on_working ? r.working.conn : r.conn;
  const Classification& sing = on_working ? r.working_singularities : r.singularities;
  nlohmann::json fol = {{"energy", d.energy},
                        {"moves", d.moves},
                        {"converged", d.converged},
                        {"max_gradient", d.max_gradient},
                        {"index_sum", sing.index_sum},
                        {"invalid_faces", sing.invalid_faces},
                        {"zeros", singularities_json(mesh, wc, sing.zeros)},
                        {"poles", singularities_json(mesh, wc, sing.poles)},
                        {"clamped_edges", r.clamped_edges},
                        {"solves", d.solves},
                        {"rounds", d.rounds},
                        {"fell_back_to_whitehead", d.fell_back},
                        {"pole_repairs", d.pole_repairs},
                        {"escaped_poles", d.escaped_poles},
                        {"local_rounds", d.local_rounds},
                        {"coarse_levels", r.coarse_levels},
                        {"coarse_redone", r.coarse_redone},
                        {"coarse_attempts", r.coarse_attempts},
                        {"triangulation", r.intrinsic ? "intrinsic-delaunay" : "input"},
                        {"input_non_delaunay_edges", r.input_non_delaunay_edges},
                        {"intrinsic_flips", r.working.flips.size()},
                        {"intrinsic_non_delaunay_edges", r.working.non_delaunay_edges},
                        {"intrinsic_min_weight", r.intrinsic ? r.working.min_alpha : 0.0},
                        {"carried_back",
                         {{"zeros", r.singularities.zeros.size()},
                          {"poles", r.singularities.poles.size()},
                          {"invalid_faces", r.singularities.invalid_faces}}}};
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : d.stages) stages.push_back({{"moves", s.moves}, {"seconds", s.seconds}, {"energy", s.energy}});
  fol["stages"] = stages;
  return {{"mesh", {{"vertices", report.vertices}, {"faces", report.faces}, {"genus", report.genus}}},
          {"diffusion", diffusion},
          {"loops", loops},
          {"foliation", fol},
          {"timings_s",
           {{"stage1", d.stages[0].seconds},
            {"stage2", d.stages[1].seconds},
            {"stage3", d.stages[2].seconds},
            {"coarse_start", r.seconds_start},
            {"intrinsic", r.seconds_intrinsic},
            {"diffusion", r.seconds_diffusion},
            {"total", r.seconds_total}}},
          {"warnings", r.warnings}};
}

nlohmann::json foliation_values_json(const FoliateResult& r) {
  nlohmann::json edges = nlohmann::json::array();
  for (const auto& e : r.conn.edge_vertices) edges.push_back({e[0], e[1]});
  return {{"edges", edges}, {"values", r.diffusion.values}};
}

nlohmann::json uv_report_json(const NaturalCoordsResult& nc, const std::string& v_method) {
  const auto& m = nc.metrics;
  nlohmann::json zeros = nlohmann::json::array();
  for (const auto& z : nc.zeros)
    zeros.push_back({{"output_vertex", z.vertex},
                     {"element", z.in_face ? "face" : "vertex"},
                     {"face", z.face},
                     {"index", z.index},
                     {"position", z.position},
                     {"uv", z.uv}});
  nlohmann::json merged = nlohmann::json::array();
  for (const auto& z : nc.output_zeros)
    merged.push_back({{"output_vertex", z.vertex}, {"index", z.index}, {"members", z.members}, {"uv", z.uv}});
  return {{"v_method", v_method},
          {"output_zeros", merged},
          {"warnings", nc.warnings},
          {"qc_mean", m.qc_mean},
          {"qc_p95", m.qc_p95},
          {"qc_max", m.qc_max},
          {"flipped_faces", m.flipped_faces},
          {"seam_edges", m.seam_edges},
          {"seam_length_ratio_max", m.seam_length_ratio_max},
          {"seam_transition_error_max", m.seam_transition_error_max},
          {"area_distortion", m.area_distortion},
          {"zeros", zeros},
          {"cut_euler_characteristic", nc.cut.euler_characteristic},
          {"v_solves", nc.v_solves}};
}

const char* diffusion_method_name(DiffusionMethod m) { return m == DiffusionMethod::Gtp ? "gtp" : "three-step"; }
const char* v_method_name(VMethod m) { return m == VMethod::Dual ? "dual" : "lsq"; }

nlohmann::json parameterize_report_json(const TriMesh& mesh, const ParameterizeResult& r, const ParameterizeOptions& o) {
  auto j = foliate_report_json(mesh, r.mesh_report, r.foliation, diffusion_method_name(o.foliate.diffusion.method));
  j["loops_source"] = r.automatic_loops ? std::string("auto:") + auto_loop_mode_name(o.auto_loops.mode) : "given";
  j["uv"] = uv_report_json(r.coords, v_method_name(o.coords.v_method));
  j["warnings"] = r.warnings;
  j["timings_s"]["loops"] = r.seconds_loops;
  j["timings_s"]["natural_coordinates"] = r.seconds_coords;
  j["timings_s"]["total"] = r.seconds_total;
  return j;
}

}  // namespace hqd

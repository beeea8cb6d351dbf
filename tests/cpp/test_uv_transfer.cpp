// UVs computed on an intrinsic Delaunay triangulation, written back onto the input faces
// (uv_transfer.h): the flip log replays, charts are carried exactly, seams keep their transitions.
#include "support.h"

#include "hqd/generate.h"
#include "hqd/intrinsic.h"
#include "hqd/parameterize.h"
#include "hqd/pole_repair.h"
#include "hqd/uv_transfer.h"

#include <cmath>
#include <algorithm>
#include <random>

using namespace hqd;

namespace {

using Uv = std::array<double, 2>;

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


int corner(const Connectivity& c, int f, int v) {
  for (int i = 0; i < 3; ++i)
    if (c.face_vertices[f][i] == v) return i;
  ADD_FAILURE() << "vertex " << v << " not in face " << f;
  return 0;
}

// Bit-identical corners across every edge off the seam; across each seam edge, both endpoints
// obey the arc's transition (SeamArc convention) to `tol` times the UV box's diagonal; every seam
// edge is on one arc.
void expect_seamless(const Connectivity& c, const std::vector<std::array<Uv, 3>>& uv, const std::vector<int>& seam_edges,
                     const std::vector<SeamArc>& arcs, double tol) {
  std::vector<char> seam(c.n_edges, 0), on_arc(c.n_edges, 0);
  for (int e : seam_edges) seam[e] = 1;
  double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
  for (const auto& f : uv)
    for (const auto& z : f)
      for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], z[d]), hi[d] = std::max(hi[d], z[d]);
  const double diag = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  for (int e = 0; e < c.n_edges; ++e) {
    if (seam[e]) continue;
    const int F0 = c.edge_faces[e][0], F1 = c.edge_faces[e][1];
    for (int v : c.edge_vertices[e]) EXPECT_EQ(uv[F0][corner(c, F0, v)], uv[F1][corner(c, F1, v)]) << "edge " << e;
  }
  for (const auto& arc : arcs)
    for (size_t i = 0; i < arc.edges.size(); ++i) {
      const int e = arc.edges[i], a = arc.vertices[i], b = arc.vertices[i + 1];
      EXPECT_TRUE(seam[e]);
      on_arc[e] = 1;
      int Lf = -1;
      for (int f : c.edge_faces[e])
        for (int k = 0; k < 3; ++k)
          if (c.face_vertices[f][k] == a && c.face_vertices[f][(k + 1) % 3] == b) Lf = f;
      ASSERT_GE(Lf, 0);
      const int Rf = c.edge_faces[e][0] == Lf ? c.edge_faces[e][1] : c.edge_faces[e][0];
      for (int v : {a, b})
        for (int d = 0; d < 2; ++d)
          EXPECT_NEAR(uv[Rf][corner(c, Rf, v)][d], arc.sign * uv[Lf][corner(c, Lf, v)][d] + arc.offset[d], tol * diag);
    }
  for (int e : seam_edges) EXPECT_TRUE(on_arc[e]) << "seam edge " << e << " is on no arc";
}

}  // namespace

TEST(UvTransfer, CarriesChartsThroughEveryFlip) {
  const auto L = test::load_tri_mesh(test::sheared_torus(kNu, kNv, kShift));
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
  for (int e : out.seam_edges) {
    const int F0 = c.edge_faces[e][0], F1 = c.edge_faces[e][1];
    for (int v : c.edge_vertices[e])
      for (int d = 0; d < 2; ++d) {
        const double turns = (out.corner_uv[F1][corner(c, F1, v)][d] - out.corner_uv[F0][corner(c, F0, v)][d]) / (2 * M_PI);
        EXPECT_NEAR(turns, std::round(turns), 1e-12);
      }
  }
  EXPECT_FALSE(out.seam_edges.empty());
  expect_seamless(c, out.corner_uv, out.seam_edges, out.seam_arcs, 1e-13);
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

// ---------------------------------------------------------------------------------------------
// The whole pipeline on a deliberately non-Delaunay input, against a good triangulation of the
// same surface: parameterize() with the intrinsic triangulation (issue: "any triangulation").

namespace {

// The same polyhedral surface triangulated badly: a third of the edges of a good mesh split at
// 30% of their length.  The new vertex lies on the edge, so the surface does not change at all,
// but each split leaves two slivers per side, angles near 180 degrees and negative cotangent
// weights.  (Flipping edges in place, as test_intrinsic.cpp does, changes the surface: creases
// that no triangulation undoes.)  New vertices come after the old ones, whose ids stay.  (Split
// nearer an end, the diffusion can end with poles on either triangulation: see
// Pipeline.AutoKeepsTheClampedRunOnlyWhereItIsPoleFree.)
TriMesh split_copy(TriMesh m, unsigned seed, double at = 0.3) {
  std::mt19937 rng(seed);
  std::vector<TriMesh::EdgeHandle> chosen;
  for (auto e : m.edges())
    if (rng() % 3 == 0) chosen.push_back(e);
  for (auto e : chosen) {
    const auto h = m.halfedge_handle(e, 0);
    const auto p = m.point(m.from_vertex_handle(h)), q = m.point(m.to_vertex_handle(h));
    m.split(e, m.add_vertex(p + at * (q - p)));
  }
  return m;
}

ParameterizeOptions intrinsic_options(Triangulation t = Triangulation::IntrinsicDelaunay) {
  ParameterizeOptions o;
  o.foliate.diffusion.tolerance = 1e-8;
  o.foliate.triangulation = t;
  return o;
}

void expect_clean_output(const Connectivity& c, const ParameterizeResult& r) {
  ASSERT_EQ(static_cast<int>(r.coords.corner_uv.size()), c.n_faces);
  for (const auto& f : r.coords.corner_uv)
    for (const auto& z : f) ASSERT_TRUE(std::isfinite(z[0]) && std::isfinite(z[1]));
  expect_seamless(c, r.coords.corner_uv, r.coords.seam_edges, r.coords.seam_arcs, 1e-12);
  EXPECT_LT(r.coords.metrics.seam_transition_error_max, 1e-12);
  test::expect_cone_angles(c, r.coords);
  // Every output zero is on the seam.
  std::vector<char> on_seam(c.n_vertices, 0);
  for (int e : r.coords.seam_edges)
    for (int v : c.edge_vertices[e]) on_seam[v] = 1;
  int index_sum = 0;
  for (const auto& z : r.coords.output_zeros) {
    EXPECT_TRUE(on_seam[z.vertex]) << "zero at vertex " << z.vertex << " is not on the seam";
    index_sum += z.index;
  }
  EXPECT_EQ(index_sum, 4 - 4 * r.mesh_report.genus);
}

}  // namespace

TEST(UvTransfer, BadTorusGetsTheGoodTorusMap) {
  const int nu = 40, nv = 16;
  const auto Lb = test::load_tri_mesh(test::sheared_torus(nu, nv, 16));
  Loop ring;
  for (int i = 0; i < nu; ++i) ring.vertices.push_back(i * nv);
  const auto rb = parameterize(Lb.mesh, Lb.report, {ring}, intrinsic_options());
  const Connectivity cb = build_connectivity(Lb.mesh);
  ASSERT_GT(rb.foliation.working.flips.size(), 200u);
  expect_clean_output(cb, rb);
  EXPECT_TRUE(rb.coords.cut.is_disk());
  // The same torus of revolution on a regular grid (Delaunay) and the bad one clamped.
  const auto Lg = test::load_tri_mesh(make_torus(nu, nv));
  const auto rg = parameterize(Lg.mesh, Lg.report, {test::torus_meridian(nu, nv, 0)}, intrinsic_options());
  const auto rc = parameterize(Lb.mesh, Lb.report, {ring}, intrinsic_options(Triangulation::Clamp));
  const auto& mb = rb.coords.metrics;
  RecordProperty("qc_mean_bad_intrinsic", std::to_string(mb.qc_mean));
  RecordProperty("qc_mean_good", std::to_string(rg.coords.metrics.qc_mean));
  RecordProperty("qc_mean_bad_clamped", std::to_string(rc.coords.metrics.qc_mean));
  EXPECT_LE(mb.qc_mean, 1.1 * rg.coords.metrics.qc_mean) << "intrinsic " << mb.qc_mean << " good " << rg.coords.metrics.qc_mean;
  EXPECT_LE(mb.flipped_faces, rg.coords.metrics.flipped_faces + cb.n_faces / 1000);
  EXPECT_LT(mb.qc_mean, rc.coords.metrics.qc_mean) << "clamped " << rc.coords.metrics.qc_mean;
}

TEST(UvTransfer, BadGenus2GetsTheGoodMapWithZerosInPlace) {
  const TriMesh good = generate_surface({2, 12});
  const auto Lg = test::load_tri_mesh(good);
  const auto Lb = test::load_tri_mesh(split_copy(good, 11));
  ASSERT_GT(Lb.report.non_delaunay_edges, 300);
  const Connectivity cg = build_connectivity(Lg.mesh), cb = build_connectivity(Lb.mesh);
  const auto loops = automatic_loops(Lg.mesh, cg, 2);
  const auto rg = parameterize(Lg.mesh, Lg.report, loops, intrinsic_options());
  // The good mesh's loops are paths on the bad one too (split edges become two edges).
  std::vector<Loop> loops_bad;
  for (const auto& L : loops) {
    Loop b = L;
    b.vertices.clear();
    for (size_t i = 0; i < L.vertices.size(); ++i) {
      const int u = L.vertices[i], v = L.vertices[(i + 1) % L.vertices.size()];
      b.vertices.push_back(u);
      if (cb.edge_between(u, v) < 0) {  // split: the new vertex is the common neighbour on the old edge
        int mid = -1;
        for (int k = cb.star_begin[u]; k < cb.star_begin[u + 1]; ++k) {
          const int x = cb.star_nbr[k];
          if (x >= Lg.report.vertices && cb.edge_between(x, v) >= 0) mid = x;
        }
        ASSERT_GE(mid, 0);
        b.vertices.push_back(mid);
      }
    }
    loops_bad.push_back(b);
  }
  const auto rb = parameterize(Lb.mesh, Lb.report, loops_bad, intrinsic_options());
  ASSERT_GT(rb.foliation.working.flips.size(), 300u);
  expect_clean_output(cb, rb);
  const auto& mg = rg.coords.metrics;
  const auto& mb = rb.coords.metrics;
  RecordProperty("qc_mean_good", std::to_string(mg.qc_mean));
  RecordProperty("qc_mean_bad_intrinsic", std::to_string(mb.qc_mean));
  EXPECT_LE(mb.qc_mean, 1.1 * mg.qc_mean) << "bad " << mb.qc_mean << " good " << mg.qc_mean;
  EXPECT_LE(mb.flipped_faces, static_cast<int>(1.1 * mg.flipped_faces) + cb.n_faces / 1000)
      << "bad " << mb.flipped_faces << " good " << mg.flipped_faces;
  // The clamped input weights do worse, or leave poles (then there is no map at all).
  try {
    ParameterizeOptions clamp = intrinsic_options(Triangulation::Clamp);
    clamp.foliate.diffusion.max_moves = 2000000;  // it ends with a pole; the Whitehead rerun would take 30 s
    const auto rc = parameterize(Lb.mesh, Lb.report, loops_bad, clamp);
    RecordProperty("qc_mean_bad_clamped", std::to_string(rc.coords.metrics.qc_mean));
    EXPECT_LT(mb.qc_mean, rc.coords.metrics.qc_mean) << "clamped " << rc.coords.metrics.qc_mean;
  } catch (const SolverError& e) {
    RecordProperty("bad_clamped", e.what());
  }
  // Output zeros within one ring of the good mesh's (the old vertices keep their ids).
  for (const auto& z : rb.coords.output_zeros) {
    bool near = false;
    for (const auto& y : rg.coords.output_zeros) {
      near = near || y.vertex == z.vertex;
      for (int k = cb.star_begin[y.vertex]; k < cb.star_begin[y.vertex + 1]; ++k) near = near || cb.star_nbr[k] == z.vertex;
      for (int k = cg.star_begin[y.vertex]; k < cg.star_begin[y.vertex + 1]; ++k) near = near || cg.star_nbr[k] == z.vertex;
    }
    EXPECT_TRUE(near) << "zero at vertex " << z.vertex << " has no zero of the good mesh within one ring";
  }
}

// fertility_4k (genus 4, 1434 negative input weights, 1722 flips): the UVs written back form
// one disk (before the pieces were joined, 6 islands of 5 to 13 faces came back next to
// junctions of the intrinsic seam), exactly seamless, with the intrinsic map's quality.
// deckel_5k (genus 4, 5 flips): its seam came back in 3 parts (paths of the intrinsic cut with
// the identity transition are no seam on the input), one piece of Euler characteristic -1,
// until the parts were joined.
TEST(UvTransfer, SharedMeshComesBackAsOneDisk) {
  struct Case {
    const char* file;
    double qc_mean;
    size_t flips;
  };
  int found = 0;
  for (const Case& k : {Case{"fertility_4k.off", 1.15, 1000}, Case{"deckel_5k.off", 1.35, 0}}) {
    const auto path = test::shared_mesh(k.file);
    if (!path) continue;
    ++found;
    const auto L = load_mesh(*path);
    const Connectivity c = build_connectivity(L.mesh);
    const auto r = parameterize(L.mesh, L.report, automatic_loops(L.mesh, c, L.report.genus), intrinsic_options());
    ASSERT_GT(r.foliation.working.flips.size(), k.flips) << k.file;
    expect_clean_output(c, r);
    EXPECT_TRUE(r.coords.cut.is_disk()) << k.file << ": " << r.coords.cut.components << " pieces, chi "
                                        << r.coords.cut.euler_characteristic;
    EXPECT_TRUE(r.warnings.empty()) << k.file << ": " << r.warnings.front();
    EXPECT_LT(r.coords.metrics.qc_mean, k.qc_mean) << k.file;
    EXPECT_LE(r.coords.metrics.flipped_faces, c.n_faces / 1000) << k.file;
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not found";
}

// Triangulation::Auto (pipeline.h): when the intrinsic diffusion leaves poles it is redone on the
// input triangulation with clamped weights, and the clamped run is kept only if it leaves none
// (else the intrinsic one, the more conformal, whose poles parameterize() makes cone points).
// Two slivered copies of the genus-2 surface (a third of the edges split at 2%, the moves
// capped so that both runs end with what they have) where the two triangulations disagree:
// seed 13 leaves poles only on the intrinsic one, seed 14 more on the clamped one.  (Fewer but
// some poles on the clamped one: wheel_28k from its handles, 3 against 2, too slow for here.)
TEST(Pipeline, AutoKeepsTheClampedRunOnlyWhereItIsPoleFree) {
  bool kept_clamped = false, kept_intrinsic = false;
  for (unsigned seed : {13u, 14u}) {
    const auto L = test::load_tri_mesh(split_copy(generate_surface({2, 12}), seed, 0.02));
    const Connectivity c = build_connectivity(L.mesh);
    const auto loops = automatic_loops(L.mesh, c, 2);
    auto run = [&](Triangulation t) {
      FoliateOptions o;
      o.triangulation = t;
      o.diffusion.max_moves = 300000;
      o.coarse_to_fine = false;  // the fixtures' poles are the runs' from F(0) (the coarse start avoids them)
      return foliate(L.mesh, L.report, loops, o);
    };
    const FoliateResult in = run(Triangulation::IntrinsicDelaunay), cl = run(Triangulation::Clamp),
                        au = run(Triangulation::Auto);
    const size_t poles_in = in.working_singularities.poles.size(), poles_cl = cl.singularities.poles.size();
    const std::string name = "seed " + std::to_string(seed);
    // Both runs are deterministic; if a change removes these poles, pick other seeds.
    ASSERT_GT(poles_in, 0u) << name << ": the fixture no longer leaves intrinsic poles";
    ASSERT_NE(poles_in, poles_cl) << name;
    ASSERT_FALSE(au.warnings.empty()) << name;
    if (poles_cl == 0) {
      kept_clamped = true;
      EXPECT_FALSE(au.intrinsic) << name;
      EXPECT_EQ(au.singularities.poles.size(), poles_cl) << name;
      EXPECT_EQ(au.diffusion.values, cl.diffusion.values) << name;
      EXPECT_NE(au.warnings[0].find("clamped weights was used"), std::string::npos) << au.warnings[0];
    } else {
      kept_intrinsic = true;
      EXPECT_TRUE(au.intrinsic) << name;
      EXPECT_EQ(au.working_singularities.poles.size(), poles_in) << name;
      EXPECT_EQ(au.diffusion.values, in.diffusion.values) << name;
      EXPECT_NE(au.warnings[0].find("the intrinsic one was kept"), std::string::npos) << au.warnings[0];
    }
  }
  EXPECT_TRUE(kept_clamped && kept_intrinsic) << "the fixtures must exercise both outcomes";
}

// The class test's odd sets (FoliateResult::loop_odd_edges) on the intrinsic triangulation of a
// slivered input (hundreds of flips): one per loop, each a cocycle (an even number of odd edges
// on every face, so "odd" is a property of the closed path, not of the edges it runs along),
// with measure the loop's weight on F(0).  With disjoint strips they are the sets read off F(0);
// with a pair whose strips share triangles F(0) alone joins them, the carried sets do not.
TEST(Pipeline, ClassTestSetsAreCarriedLoopByLoop) {
  const auto L = test::load_tri_mesh(split_copy(generate_surface({2, 12}), 1, 0.3));
  const Connectivity c = build_connectivity(L.mesh);
  FoliateOptions o;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  o.diffusion.max_moves = 1;  // only F(0) and the sets are looked at
  auto check = [&](const std::vector<Loop>& loops, const std::string& what) -> std::vector<std::vector<int>> {
    SCOPED_TRACE(what);
    const FoliateResult r = foliate(L.mesh, L.report, loops, o);
    EXPECT_TRUE(r.intrinsic && !r.working.flips.empty());
    const Connectivity& wc = r.working.conn;
    EXPECT_EQ(r.loop_odd_edges.size(), loops.size());
    if (r.loop_odd_edges.size() != loops.size()) return {};
    for (size_t i = 0; i < loops.size(); ++i) {
      std::vector<int> odd(wc.n_edges, 0);
      for (int e : r.loop_odd_edges[i]) odd[e] = 1;
      for (int f = 0; f < wc.n_faces; ++f)
        EXPECT_EQ((odd[wc.face_edges[f][0]] + odd[wc.face_edges[f][1]] + odd[wc.face_edges[f][2]]) % 2, 0) << f;
      EXPECT_NEAR(odd_path_measure(wc, r.initial, r.loop_odd_edges[i]), loops[i].weight, 1e-12);
    }
    return class_floors(wc, r.initial, r.tau).odd_edges;
  };
  const auto handles = automatic_loops(L.mesh, c, 2);
  auto read = check(handles, "handle loops");
  ASSERT_EQ(read.size(), handles.size());
  const FoliateResult r = foliate(L.mesh, L.report, handles, o);
  auto given = r.loop_odd_edges;
  for (auto& s : read) std::sort(s.begin(), s.end());
  std::sort(read.begin(), read.end());
  std::sort(given.begin(), given.end());
  EXPECT_EQ(read, given);
  const auto pair = test::overlapping_strip_pair(L.mesh, c, 2);
  ASSERT_FALSE(pair.empty()) << "no candidate pair needs overlapping strips: the test needs a new case";
  EXPECT_EQ(check(pair, "overlapping pair").size(), 1u);
}

// On a slivered input the values carried back onto the input's edges can show a pole that the
// foliation on the intrinsic triangulation does not have (a third of the edges split at 15%, seed
// 2: none there, one carried back).  The warning names it as such instead of "poles remain", and
// the map, made on the intrinsic triangulation, is clean.
TEST(Pipeline, PolesOnlyInTheCarriedBackValuesAreNamedSo) {
  const auto L = test::load_tri_mesh(split_copy(generate_surface({2, 12}), 2, 0.15));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = automatic_loops(L.mesh, c, 2);
  const auto o = intrinsic_options();
  const FoliateResult f = foliate(L.mesh, L.report, loops, o.foliate);
  ASSERT_TRUE(f.working_singularities.poles.empty()) << "the fixture changed: pick another seed";
  ASSERT_FALSE(f.singularities.poles.empty()) << "the fixture changed: pick another seed";
  bool named = false;
  for (const auto& w : f.warnings) {
    EXPECT_EQ(w.find("poles remain"), std::string::npos) << w;
    named = named || w.find("carried back onto the input's edges show") != std::string::npos;
  }
  EXPECT_TRUE(named);
  const auto r = parameterize(L.mesh, L.report, loops, o);
  expect_clean_output(c, r);
}

// The paths that join zeros and parts of the seam carry the identity transition, so they may run
// anywhere, but a caller's uncut edges (the add-on's quad diagonals) cannot hold a seam: the
// paths keep off them.  deckel_5k with its triangles paired into quads at random: before, those
// paths ran along 1 to 8 diagonals and Auto fell back to the input triangulation.
TEST(UvTransfer, JoiningPathsKeepOffUncutEdges) {
  const auto path = test::shared_mesh("deckel_5k.off");
  if (!path) GTEST_SKIP() << "shared meshes not found";
  const auto L = load_mesh(*path);
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = automatic_loops(L.mesh, c, L.report.genus);
  for (unsigned seed = 1; seed <= 4; ++seed) {
    std::mt19937 rng(seed);
    std::vector<int> order(c.n_faces);
    for (int f = 0; f < c.n_faces; ++f) order[f] = f;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<char> paired(c.n_faces, 0);
    ParameterizeOptions o;
    std::vector<char> diagonal(c.n_edges, 0);
    for (int f : order) {
      if (paired[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int e = c.face_edges[f][k];
        const int g = c.edge_faces[e][0] == f ? c.edge_faces[e][1] : c.edge_faces[e][0];
        if (paired[g]) continue;
        paired[f] = paired[g] = 1;
        diagonal[e] = 1;
        o.uncut_edges.push_back({c.edge_vertices[e][0], c.edge_vertices[e][1]});
        break;
      }
    }
    const auto r = parameterize(L.mesh, L.report, loops, o);
    const std::string name = "seed " + std::to_string(seed);
    EXPECT_TRUE(r.foliation.intrinsic) << name << ": fell back to the input triangulation";
    for (const auto& w : r.warnings) EXPECT_EQ(w.find("uncut"), std::string::npos) << name << ": " << w;
    int on_diagonals = 0;
    for (int e : r.coords.seam_edges) on_diagonals += diagonal[e];
    EXPECT_EQ(on_diagonals, 0) << name;
    EXPECT_TRUE(r.coords.cut.is_disk()) << name;
    expect_seamless(c, r.coords.corner_uv, r.coords.seam_edges, r.coords.seam_arcs, 1e-12);
    test::expect_cone_angles(c, r.coords);
  }
}

// The rule parameterize() maps poles by, and Auto chooses a run by (pipeline.h): only a converged
// run's one-prong vertex poles (index 1) can be cone points; none at all is fine.
TEST(Pipeline, OnlyAConvergedRunsOneProngVertexPolesCanBeCones) {
  FoliateResult r;
  r.diffusion.converged = true;
  EXPECT_TRUE(poles_can_be_cones(r)) << "no pole";
  r.singularities.poles = {Singularity{false, 7, 1}, Singularity{false, 9, 1}};
  EXPECT_TRUE(poles_can_be_cones(r));
  r.diffusion.converged = false;
  EXPECT_FALSE(poles_can_be_cones(r)) << "an unconverged run's poles are unfinished work";
  r.diffusion.converged = true;
  r.singularities.poles.push_back(Singularity{false, 11, 2});
  EXPECT_FALSE(poles_can_be_cones(r)) << "index 2: u extremal, not an angle-pi cone";
  r.singularities.poles = {Singularity{true, 3, 1}};
  EXPECT_FALSE(poles_can_be_cones(r)) << "a pole face";
  // On an intrinsic triangulation with flips, the working triangulation's poles count.
  r.singularities.poles.clear();
  r.intrinsic = true;
  r.working.flips.resize(1);
  r.working_singularities.poles = {Singularity{true, 3, 1}};
  EXPECT_FALSE(poles_can_be_cones(r));
  r.working_singularities.poles = {Singularity{false, 5, 1}};
  EXPECT_TRUE(poles_can_be_cones(r));
}

// Auto's choice between its two runs (pipeline.h), once the intrinsic one has left poles: the
// clamped run only where it is pole-free or where only its poles can be mapped; fewer poles
// alone do not make it the better map (wheel_28k: 2 clamped against 3 intrinsic, both mappable,
// the intrinsic map the more conformal; docs/algorithm-notes.md Sec. 9).
TEST(Pipeline, AutoKeepsTheClampedRunOnlyWhereItIsPoleFreeOrAloneMappable) {
  FoliateResult in, cl;
  in.diffusion.converged = cl.diffusion.converged = true;
  in.intrinsic = true;
  in.working.flips.resize(1);
  in.working_singularities.poles = {Singularity{false, 1, 1}, Singularity{false, 2, 1}, Singularity{false, 3, 1}};
  EXPECT_TRUE(auto_keeps_clamped(in, cl)) << "a pole-free clamped run";
  cl.singularities.poles = {Singularity{false, 4, 1}, Singularity{false, 5, 1}};
  EXPECT_FALSE(auto_keeps_clamped(in, cl)) << "fewer poles, both mappable: the intrinsic run stays";
  in.diffusion.converged = false;
  EXPECT_TRUE(auto_keeps_clamped(in, cl)) << "only the clamped run's poles can be mapped";
  cl.singularities.poles.push_back(Singularity{false, 7, 1});
  cl.singularities.poles.push_back(Singularity{false, 8, 1});
  EXPECT_TRUE(auto_keeps_clamped(in, cl)) << "more poles, but only the clamped run's can be mapped";
  cl.diffusion.converged = false;
  EXPECT_FALSE(auto_keeps_clamped(in, cl)) << "neither can be mapped: the more conformal run stays";
  cl.diffusion.converged = true;
  cl.singularities.poles = {Singularity{true, 6, 1}};
  EXPECT_FALSE(auto_keeps_clamped(in, cl)) << "a pole face cannot be mapped either";
  cl.singularities.poles = {Singularity{false, 6, 2}};
  EXPECT_FALSE(auto_keeps_clamped(in, cl)) << "nor a vertex pole of index 2";
}

// Intrinsic Delaunay working triangulation (issue: any triangulation): flips, the foliation
// carried across them, the diffusion on it against an independent linear solve, and the whole
// pipeline on deliberately bad triangulations against good ones of the same surface.
#include "support.h"

#include "hqd/generate.h"
#include "hqd/intrinsic.h"
#include "hqd/natural_coords.h"
#include "hqd/parameterize.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <random>

using namespace hqd;

namespace {

// Harmonic u with jump w across the row seam (edges between row nv-1 and row 0), on any
// triangulation of the sheared torus's vertices; |du + jump| per edge.
std::vector<double> linear_solve(const Connectivity& c, const std::vector<double>& alpha, int nv, double w) {
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(c.n_vertices);
  std::vector<double> jump(c.n_edges, 0.0);
  for (int e = 0; e < c.n_edges; ++e) {
    const int a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
    const int ja = a % nv, jb = b % nv;
    if (ja - jb > nv / 2) jump[e] = w;   // a -> b goes from the last row over to row 0
    if (jb - ja > nv / 2) jump[e] = -w;
    trip.push_back({a, a, alpha[e]});
    trip.push_back({b, b, alpha[e]});
    trip.push_back({a, b, -alpha[e]});
    trip.push_back({b, a, -alpha[e]});
    rhs[a] += alpha[e] * jump[e];
    rhs[b] -= alpha[e] * jump[e];
  }
  trip.push_back({0, 0, 1.0});
  Eigen::SparseMatrix<double> L(c.n_vertices, c.n_vertices);
  L.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
  const Eigen::VectorXd u = solver.solve(rhs);
  std::vector<double> F(c.n_edges);
  for (int e = 0; e < c.n_edges; ++e) F[e] = std::abs(u[c.edge_vertices[e][1]] - u[c.edge_vertices[e][0]] + jump[e]);
  return F;
}

void expect_consistent(const Connectivity& c) {
  for (int v = 0; v < c.n_vertices; ++v) {
    ASSERT_GE(c.valence(v), 3);
    const int b = c.star_begin[v], n = c.valence(v);
    for (int k = 0; k < n; ++k) {
      const int f = c.star_face[b + k], e0 = c.star_spoke[b + k], e1 = c.star_spoke[b + (k + 1) % n];
      const auto& fe = c.face_edges[f];
      auto has = [&](int e) { return fe[0] == e || fe[1] == e || fe[2] == e; };
      EXPECT_TRUE(has(e0) && has(e1) && has(c.star_rim[b + k])) << "vertex " << v;
      const auto& ev = c.edge_vertices[e0];
      EXPECT_TRUE((ev[0] == v && ev[1] == c.star_nbr[b + k]) || (ev[1] == v && ev[0] == c.star_nbr[b + k]));
    }
  }
}

}  // namespace

TEST(Intrinsic, FlipsABadTorusToDelaunayAndCarriesFoliationsExactly) {
  const auto L = test::load_tri_mesh(test::sheared_torus(40, 16, 16));
  const auto c = build_connectivity(L.mesh);
  const auto input_alpha = cotan_weights(L.mesh, c);
  int negative = 0;
  for (double a : input_alpha) negative += a < -1e-9;
  EXPECT_GT(negative, 200);
  const auto t = intrinsic_delaunay(c, edge_lengths(L.mesh, c));
  EXPECT_GT(t.flips.size(), 200u);
  EXPECT_EQ(t.refused_flips, 0);
  EXPECT_EQ(t.non_delaunay_edges, 0);
  EXPECT_GT(t.min_alpha, -1e-9);
  expect_consistent(t.conn);
  // carry_back inverts carry_forward.
  std::mt19937 rng(3);
  const auto F = test::random_metric_foliation(c, rng);
  const auto there = carry_forward(t, F);
  const auto back = carry_back(t, there);
  double d = 0.0;
  for (int e = 0; e < c.n_edges; ++e) d = std::max(d, std::abs(back[e] - F[e]));
  EXPECT_LT(d, 1e-12);
  // A closed foliation stays valid and closed across the flips.
  const Loop ring = [] {
    Loop l;
    for (int i = 0; i < 40; ++i) l.vertices.push_back(i * 16);
    return l;
  }();
  const auto init = initial_foliation(c, 1, {ring});
  const auto carried = carry_forward(t, init.values);
  EXPECT_EQ(classify(t.conn, carried, 1e-12).invalid_faces, 0);
}

TEST(Intrinsic, DiffusionOnTheBadTorusMatchesALinearSolveOnItsDelaunayTriangulation) {
  const int nu = 40, nv = 16;
  const auto L = test::load_tri_mesh(test::sheared_torus(nu, nv, 16));
  Loop ring;
  for (int i = 0; i < nu; ++i) ring.vertices.push_back(i * nv);  // row j = 0
  ring.weight = 1.3;
  FoliateOptions o;
  o.diffusion.tolerance = 1e-12;
  // The paper's moves: this checks the triangulation, not the solver (Fast reaches the same
  // energy here but leaves edge values 1e-4 off on the near-zero-weight cocircular edges).
  o.diffusion.solver = DiffusionSolver::Whitehead;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  const auto r = foliate(L.mesh, L.report, {ring}, o);
  ASSERT_TRUE(r.intrinsic);
  EXPECT_GT(r.working.flips.size(), 200u);
  EXPECT_TRUE(r.singularities.poles.empty());
  EXPECT_TRUE(r.singularities.zeros.empty());
  EXPECT_EQ(r.singularities.invalid_faces, 0);
  const auto lin = linear_solve(r.working.conn, r.alpha, nv, ring.weight);
  const double e_lin = dirichlet_energy(r.alpha, lin);
  EXPECT_NEAR(r.diffusion.energy, e_lin, 1e-6 * e_lin);
  double d = 0.0;
  for (int e = 0; e < r.working.conn.n_edges; ++e) d = std::max(d, std::abs(r.working_values[e] - lin[e]));
  EXPECT_LT(d, 1e-5 * ring.weight);
  // The clamped input weights give a different (higher) energy: the old behaviour is a choice.
  FoliateOptions clamp = o;
  clamp.triangulation = Triangulation::Clamp;
  const auto rc = foliate(L.mesh, L.report, {ring}, clamp);
  EXPECT_FALSE(rc.intrinsic);
  EXPECT_GT(rc.clamped_edges, 200);
}

TEST(Intrinsic, DelaunayMeshesAreNotFlippedAndGiveTheSameResult) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const auto loops = automatic_loops(L.mesh, build_connectivity(L.mesh), 2);
  FoliateOptions a, b;
  a.diffusion.tolerance = b.diffusion.tolerance = 1e-6;
  a.triangulation = Triangulation::IntrinsicDelaunay;
  b.triangulation = Triangulation::Clamp;
  const auto ra = foliate(L.mesh, L.report, loops, a);
  const auto rb = foliate(L.mesh, L.report, loops, b);
  EXPECT_EQ(ra.working.flips.size(), 0u);
  EXPECT_EQ(ra.diffusion.values, rb.diffusion.values);
  EXPECT_EQ(ra.diffusion.energy, rb.diffusion.energy);
}

// The same smooth surface triangulated well (the generator) and badly (a third of its edges
// flipped in place: long thin triangles, negative weights).  On the intrinsic Delaunay
// triangulation the bad one gives the good one's foliation: the same energy (the flips change
// the surface by less than 1%) and its zeros at the same places; the clamped input weights do
// not.  (Carried back onto the bad input's edges, a double zero can come out as a pole beside
// three simple zeros, which the natural coordinates refuse: docs/algorithm-notes.md Sec. 7.)
TEST(Intrinsic, BadAndGoodTriangulationsOfOneSurfaceGiveTheSameFoliation) {
  TriMesh good = generate_surface({2, 12});
  TriMesh bad = good;
  std::mt19937 rng(11);
  int flipped = 0;
  for (auto e : bad.edges()) {
    if (rng() % 3 != 0 || !bad.is_flip_ok(e)) continue;
    // Keep the flipped edge short enough that the surface stays the same to first order.
    const auto h = bad.halfedge_handle(e, 0);
    const auto p = bad.point(bad.to_vertex_handle(bad.next_halfedge_handle(h)));
    const auto q = bad.point(bad.to_vertex_handle(bad.next_halfedge_handle(bad.opposite_halfedge_handle(h))));
    if ((p - q).norm() > 2.0 * bad.calc_edge_length(e)) continue;
    bad.flip(e);
    ++flipped;
  }
  bad.garbage_collection();
  const auto Lg = test::load_tri_mesh(good);
  const auto Lb = test::load_tri_mesh(bad);
  ASSERT_GT(flipped, 300);
  EXPECT_GT(Lb.report.non_delaunay_edges, 300);
  FoliateOptions o;
  o.diffusion.tolerance = 1e-7;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  const auto cg = build_connectivity(Lg.mesh);
  const auto rg = foliate(Lg.mesh, Lg.report, automatic_loops(Lg.mesh, cg, 2), o);
  const auto loops_bad = automatic_loops(Lb.mesh, build_connectivity(Lb.mesh), 2);
  const auto rb = foliate(Lb.mesh, Lb.report, loops_bad, o);
  EXPECT_EQ(rg.working.flips.size(), 0u);
  EXPECT_GT(rb.working.flips.size(), 300u);
  // Only refused flips (a vertex would keep fewer than 3 edges) leave non-Delaunay edges.
  EXPECT_LE(rb.working.non_delaunay_edges, rb.working.refused_flips);
  EXPECT_LT(rb.working.non_delaunay_edges, 0.001 * Lb.report.edges + 5);
  const auto& wz = rb.working_singularities;
  EXPECT_TRUE(wz.poles.empty());
  EXPECT_EQ(wz.index_sum, -4);
  EXPECT_NEAR(rb.diffusion.energy, rg.diffusion.energy, 0.01 * rg.diffusion.energy);
  // Zeros at the same places, within one ring of a zero of the good mesh.
  for (const auto& z : wz.zeros) {
    std::vector<int> zv{z.id};  // the working zero's vertices (a vertex, or an intrinsic face's corners)
    if (z.is_face) zv.assign(rb.working.conn.face_vertices[z.id].begin(), rb.working.conn.face_vertices[z.id].end());
    bool near = false;
    for (const auto& y : rg.singularities.zeros) {
      std::vector<int> ring{y.id};
      if (y.is_face) ring.assign(cg.face_vertices[y.id].begin(), cg.face_vertices[y.id].end());
      const std::vector<int> core = ring;
      for (int v : core)
        for (int k = cg.star_begin[v]; k < cg.star_begin[v + 1]; ++k) ring.push_back(cg.star_nbr[k]);
      for (int v : zv) near = near || std::find(ring.begin(), ring.end(), v) != ring.end();
    }
    EXPECT_TRUE(near) << "working zero at " << (z.is_face ? "face " : "vertex ") << z.id
                      << " has no zero of the good mesh within one ring";
  }
  // The clamped input weights give another foliation (energy 1.6 against 1.03 here).
  FoliateOptions clamp = o;
  clamp.triangulation = Triangulation::Clamp;
  const auto rc = foliate(Lb.mesh, Lb.report, loops_bad, clamp);
  EXPECT_GT(rc.diffusion.energy, 1.2 * rg.diffusion.energy);
}

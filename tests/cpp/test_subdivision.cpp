// Coarse-to-fine starts (subdivision.h): the 1-to-4 split is found exactly and only where it
// is, a foliation prolonged onto the split mesh is valid with the same class, loops off the
// coarse edges restrict to normal coordinates with the same measures, and the pipeline's
// coarse-to-fine run reaches the same harmonic foliation as the run from F(0) (and the linear
// solve on a torus).
#include "support.h"

#include "hqd/foliation.h"
#include "hqd/generate.h"
#include "hqd/subdivision.h"

#include <algorithm>
#include <cmath>

using namespace hqd;

namespace {

MeshSoup split(const MeshSoup& s) { return subdivide_midpoints(s, build_connectivity(build_mesh(s))); }

FoliateOptions tight(bool coarse_to_fine, double tol = 1e-10) {
  FoliateOptions o;
  o.diffusion.tolerance = tol;
  o.coarse_to_fine = coarse_to_fine;
  return o;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b, double w) {
  double d = 0.0;
  for (size_t e = 0; e < a.size(); ++e) d = std::max(d, std::abs(a[e] - b[e]) / w);
  return d;
}

}  // namespace

TEST(Subdivision, FindsTheCoarseMeshOfAMidpointSplit) {
  const MeshSoup coarse = soup_of(generate_surface({2, 10}));
  const MeshSoup fine = split(coarse);
  const Connectivity cf = build_connectivity(build_mesh(fine));
  const auto level = unsubdivide(cf, fine);
  ASSERT_TRUE(level.has_value());
  ASSERT_EQ(level->coarse.points.size(), coarse.points.size());
  ASSERT_EQ(level->coarse.triangles.size(), coarse.triangles.size());
  const Connectivity cc = build_connectivity(build_mesh(level->coarse));
  for (size_t v = 0; v < coarse.points.size(); ++v) {
    EXPECT_EQ(level->fine_vertex[v], static_cast<int>(v));
    EXPECT_EQ(level->coarse.points[v], coarse.points[v]);
  }
  for (int e = 0; e < cc.n_edges; ++e) EXPECT_EQ(level->midpoint[e], static_cast<int>(coarse.points.size()) + e);
  // Twice split: found twice.
  const MeshSoup fine2 = split(fine);
  const auto level2 = unsubdivide(build_connectivity(build_mesh(fine2)), fine2);
  ASSERT_TRUE(level2.has_value());
  EXPECT_EQ(level2->coarse.points.size(), fine.points.size());
}

TEST(Subdivision, RefusesMeshesThatAreNoSplit) {
  for (const TriMesh& m : {generate_surface({2, 10}), generate_surface({3, 8}), make_torus(15, 8)}) {
    const MeshSoup s = soup_of(m);
    EXPECT_FALSE(unsubdivide(build_connectivity(m), s).has_value());
  }
  // A regular torus grid with even sizes is the split of the half-size grid.
  const TriMesh grid = make_torus(16, 8);
  const auto level = unsubdivide(build_connectivity(grid), soup_of(grid));
  ASSERT_TRUE(level.has_value());
  EXPECT_EQ(level->coarse.points.size(), 32u);
  // One face changed (a split edge flipped in one coarse triangle's corner): refused.
  const TriMesh coarse = generate_surface({1, 8});
  MeshSoup s = split(soup_of(coarse));
  TriMesh m = build_mesh(s);
  const Connectivity c = build_connectivity(m);
  int flipped = 0;
  for (auto e : m.edges())
    if (!m.is_boundary(e) && m.is_flip_ok(e)) {
      const auto h = m.halfedge_handle(e, 0);
      const int a = m.from_vertex_handle(h).idx(), b = m.to_vertex_handle(h).idx();
      if (a >= c.n_vertices / 4 && b >= c.n_vertices / 4) {  // both midpoints
        m.flip(e);
        flipped = 1;
        break;
      }
    }
  ASSERT_EQ(flipped, 1);
  m.garbage_collection();
  const MeshSoup t = soup_of(m);
  EXPECT_FALSE(unsubdivide(build_connectivity(build_mesh(t)), t).has_value());
}

TEST(Subdivision, ProlongedFoliationIsValidWithTheSameMeasures) {
  const MeshSoup coarse = soup_of(generate_surface({2, 8}));
  const Connectivity cc = build_connectivity(build_mesh(coarse));
  const MeshSoup fine = split(coarse);
  const Connectivity cf = build_connectivity(build_mesh(fine));
  const auto level = unsubdivide(cf, fine);
  ASSERT_TRUE(level.has_value());
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const std::vector<double> F = test::random_metric_foliation(cc, rng);
    const std::vector<double> Fs = prolong_foliation(cc, F, *level, cf);
    double fmax = 0.0;
    for (double x : F) fmax = std::max(fmax, x);
    const Classification k = classify(cf, Fs, 1e-12 * fmax);
    EXPECT_EQ(k.invalid_faces, 0);
    EXPECT_EQ(k.index_sum, -4);
    // Each coarse edge is crossed as often as its two halves, and nothing needs reducing.
    const std::vector<double> back = restrict_foliation(cf, Fs, *level, cc);
    EXPECT_LT(max_diff(back, F, fmax), 1e-14);
  }
}

TEST(Subdivision, LoopsOffTheCoarseEdgesRestrictToTheirMeasures) {
  // Automatic handle loops of the split mesh (they need not follow coarse edges): restricted,
  // F(0) is valid on the coarse mesh and each loop's class-test measure is still its weight.
  const MeshSoup fine = split(soup_of(generate_surface({2, 10})));
  const auto L = load_mesh(fine);
  const Connectivity cf = build_connectivity(L.mesh);
  std::vector<Loop> loops = automatic_loops(L.mesh, cf, 2, {});
  ASSERT_EQ(loops.size(), 2u);
  loops[1].weight = 1.5;
  const InitialFoliation init = initial_foliation(cf, 2, loops);
  const auto level = unsubdivide(cf, fine);
  ASSERT_TRUE(level.has_value());
  const Connectivity cc = build_connectivity(build_mesh(level->coarse));
  const std::vector<double> F0c = restrict_foliation(cf, init.values, *level, cc);
  EXPECT_EQ(classify(cc, F0c, 1e-12).invalid_faces, 0);
  int off_coarse = 0;
  for (size_t i = 0; i < loops.size(); ++i) {
    std::vector<double> x(cf.n_edges, 0.0);
    for (int e : init.loops[i].rungs) x[e] = 1.0;
    const std::vector<double> xc = restrict_foliation(cf, x, *level, cc);
    std::vector<int> odd;
    for (int e = 0; e < cc.n_edges; ++e)
      if (std::llround(xc[e]) % 2 != 0) odd.push_back(e);
    EXPECT_NEAR(odd_path_measure(cc, F0c, odd), loops[i].weight, 1e-12) << "loop " << i;
    for (int v : loops[i].vertices) off_coarse += v >= static_cast<int>(level->fine_vertex.size());
  }
  EXPECT_GT(off_coarse, 0);  // the test means something only if some loop leaves the coarse vertices
}

TEST(Subdivision, CoarseToFineReachesTheSameHarmonicFoliation) {
  // Genus 2 split once, its automatic handle loops (weights 1 and 1.5): the same foliation as
  // the run from F(0), to the Fast-versus-Whitehead bounds of test_fast_diffusion.
  const auto L = load_mesh(split(soup_of(generate_surface({2, 12}))));
  const Connectivity c = build_connectivity(L.mesh);
  std::vector<Loop> loops = automatic_loops(L.mesh, c, 2, {});
  loops[1].weight = 1.5;
  const FoliateResult a = foliate(L.mesh, L.report, loops, tight(false));
  const FoliateResult b = foliate(L.mesh, L.report, loops, tight(true));
  EXPECT_EQ(a.coarse_levels, 0);
  EXPECT_EQ(b.coarse_levels, 1);
  for (const FoliateResult* r : {&a, &b}) {
    ASSERT_TRUE(r->diffusion.converged);
    const Classification& k = r->intrinsic ? r->working_singularities : r->singularities;
    EXPECT_TRUE(k.poles.empty());
    EXPECT_EQ(k.invalid_faces, 0);
    int zeros = 0;
    for (const auto& z : k.zeros) zeros += z.index;
    EXPECT_EQ(zeros, -4);
  }
  EXPECT_NEAR(b.diffusion.energy, a.diffusion.energy, 1e-8 * a.diffusion.energy);
  EXPECT_LT(max_diff(a.diffusion.values, b.diffusion.values, 1.5), 1e-6);
  EXPECT_LT(b.diffusion.solves, a.diffusion.solves);
  // The Whitehead solver never takes the coarse start.
  FoliateOptions w = tight(true, 1e-6);
  w.diffusion.solver = DiffusionSolver::Whitehead;
  w.diffusion.max_moves = 1000;  // only the start is looked at
  EXPECT_EQ(foliate(L.mesh, L.report, loops, w).coarse_levels, 0);
}

TEST(Subdivision, CoarseToFineOnATorusMatchesTheLinearSolve) {
  // make_torus(128, 64) is a twice-repeated split of make_torus(32, 16) (2048 vertices, used;
  // 512 below it, used too; 128 is below the size limit).
  const int nu = 128, nv = 64;
  const auto L = test::load_tri_mesh(make_torus(nu, nv));
  const double w = 1.3;
  const FoliateResult r = foliate(L.mesh, L.report, {test::torus_meridian(nu, nv, 0, w)}, tight(true));
  EXPECT_EQ(r.coarse_levels, 2);
  ASSERT_TRUE(r.diffusion.converged);
  EXPECT_TRUE(r.singularities.poles.empty());
  EXPECT_TRUE(r.singularities.zeros.empty());
  const std::vector<double> lin = test::linear_torus_foliation(r.conn, r.alpha, nu, nv, w);
  EXPECT_LT(max_diff(r.diffusion.values, lin, w), 1e-6);
  EXPECT_NEAR(r.diffusion.energy, dirichlet_energy(r.alpha, lin), 1e-9 * r.diffusion.energy);
  EXPECT_NEAR(odd_path_measure(r.conn, r.diffusion.values, r.loops[0].rungs), w, 1e-9 * w);
}

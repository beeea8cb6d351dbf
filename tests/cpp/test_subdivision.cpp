// Coarse-to-fine starts (subdivision.h): the 1-to-4 split is found exactly and only where it
// is, a foliation prolonged onto the split mesh is valid with the same singularities, loops off
// the coarse edges restrict to normal curves of the same class (against a linear solve on a
// torus, for a loop whose restriction read off edge values would change it), and the pipeline's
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
  o.coarse_intrinsic = false;  // the subdivision route alone (test_coarsening.cpp has the other)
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

TEST(Subdivision, ProlongedFoliationIsValidWithTheSameSingularities) {
  const MeshSoup coarse = soup_of(generate_surface({2, 8}));
  const Connectivity cc = build_connectivity(build_mesh(coarse));
  const MeshSoup fine = split(coarse);
  const Connectivity cf = build_connectivity(build_mesh(fine));
  const auto level = unsubdivide(cf, fine);
  ASSERT_TRUE(level.has_value());
  // Random metrics (every face a zero face), |du| of a random u (every face closed, poles at its
  // extrema) and a harmonic foliation (regular vertices, closed faces and a few zeros).
  std::mt19937 rng(7);
  std::vector<std::vector<double>> cases;
  for (int k = 0; k < 3; ++k) cases.push_back(test::random_metric_foliation(cc, rng));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<double> u(cc.n_vertices);
  for (double& x : u) x = U(rng);
  cases.emplace_back(cc.n_edges);
  for (int e = 0; e < cc.n_edges; ++e) cases.back()[e] = std::abs(u[cc.edge_vertices[e][0]] - u[cc.edge_vertices[e][1]]);
  const TriMesh cm = build_mesh(coarse);
  const InitialFoliation init = initial_foliation(cc, 2, automatic_loops(cm, cc, 2, {}));
  DiffusionOptions d;
  d.tolerance = 1e-9;
  const DiffusionResult h = diffuse(cc, cotan_weights(cm, cc), init.values, 1.0, d);
  ASSERT_TRUE(h.converged);
  cases.push_back(h.values);
  int zero_faces = 0, closed_faces = 0, vertex_zeros = 0;
  for (const std::vector<double>& F : cases) {
    const std::vector<double> Fs = prolong_foliation(cc, F, *level, cf);
    double fmax = 0.0;
    for (double x : F) fmax = std::max(fmax, x);
    const double tau = 1e-12 * fmax;
    EXPECT_EQ(classify(cf, Fs, tau).invalid_faces, 0);
    // Each coarse edge is crossed as often as its two halves.
    for (int e = 0; e < cc.n_edges; ++e) {
      double halves = 0.0;
      for (int end : cc.edge_vertices[e]) halves += Fs[cf.edge_between(level->fine_vertex[end], level->midpoint[e])];
      EXPECT_NEAR(halves, F[e], 1e-15 * fmax);
    }
    // The singularities stay where they were: every coarse vertex keeps its index, every
    // midpoint is regular, and the four sub-faces of a coarse face add up to its index (a zero
    // face's zero stays inside it).
    for (int v = 0; v < cc.n_vertices; ++v) {
      EXPECT_EQ(vertex_index(cf, Fs, level->fine_vertex[v], tau), vertex_index(cc, F, v, tau)) << "vertex " << v;
      vertex_zeros += vertex_index(cc, F, v, tau) < 0;
    }
    for (int e = 0; e < cc.n_edges; ++e) EXPECT_EQ(vertex_index(cf, Fs, level->midpoint[e], tau), 0) << "midpoint " << e;
    for (int f = 0; f < cc.n_faces; ++f) {
      const auto& cv = cc.face_vertices[f];
      const auto& ce = cc.face_edges[f];
      const int centre[3] = {level->midpoint[ce[0]], level->midpoint[ce[1]], level->midpoint[ce[2]]};
      int sum = 0;
      for (int k = 0; k < cf.n_faces; ++k) {  // the four fine faces inside f
        int inside = 0;
        for (int x : cf.face_vertices[k])
          inside += x == centre[0] || x == centre[1] || x == centre[2] || x == level->fine_vertex[cv[0]] ||
                    x == level->fine_vertex[cv[1]] || x == level->fine_vertex[cv[2]];
        if (inside == 3) sum += face_index(cf, Fs, k, tau);
      }
      const int want = face_index(cc, F, f, tau);
      EXPECT_EQ(sum, want) << "face " << f;
      (want < 0 ? zero_faces : closed_faces) += 1;
    }
  }
  EXPECT_GT(zero_faces, 0);
  EXPECT_GT(closed_faces, 0);
  EXPECT_GT(vertex_zeros, 0);
}

namespace {

// F(0) on the coarse mesh of `loops` on the fine one, through restrict_curve.
std::vector<double> coarse_initial(const Connectivity& cf, const InitialFoliation& init, const SubdivisionLevel& level,
                                   const Connectivity& cc, std::vector<std::vector<int>>* odd = nullptr) {
  std::vector<double> F(cc.n_edges, 0.0);
  for (const auto& L : init.loops) {
    const std::vector<int> word = restrict_curve(cf, L.rungs, level, cc);
    std::vector<int> count(cc.n_edges, 0);
    for (size_t k = 0; k < word.size(); ++k) {
      EXPECT_NE(word[k], word[(k + 1) % word.size()]) << "not reduced";
      ++count[word[k]];
    }
    if (odd) odd->emplace_back();
    for (int e = 0; e < cc.n_edges; ++e) {
      F[e] += L.weight * count[e];
      if (odd && count[e] % 2) odd->back().push_back(e);
    }
  }
  return F;
}

// A (2, 1) loop on make_torus(nu, nv) (nu, nv even), heading +i, with a detour around the
// midpoint (1, 2) of the coarse edge (0, 2)-(2, 2): its dual curve enters a coarse face and
// leaves it by the same side, beside another stretch of the loop that cuts that face's corner,
// so every coarse face satisfies the triangle inequalities before that arc is pushed back.
Loop detouring_loop(int nu, int nv) {
  std::vector<std::array<int, 2>> P = {{0, 2}, {0, 1}, {1, 1}, {2, 2}};
  auto go = [&](int i1, int j1) {
    auto [i, j] = P.back();
    int di = i1 - i, dj = j1 - j;
    while (di > 0 || dj > 0) {
      if (dj > 0 && (di == 0 || dj * 2 >= di)) {
        if (di > 0) ++i, --di;
        ++j, --dj;
      } else {
        ++i, --di;
      }
      P.push_back({i, j});
    }
  };
  go(nu - 1, nv);
  go(nu + 2, nv);
  go(2 * nu - 1, nv + 2);
  Loop L;
  for (auto [i, j] : P) L.vertices.push_back((i % nu) * nv + j % nv);
  return L;
}

}  // namespace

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
  std::vector<std::vector<int>> odd;
  const std::vector<double> F0c = coarse_initial(cf, init, *level, cc, &odd);
  EXPECT_EQ(classify(cc, F0c, 1e-12).invalid_faces, 0);
  int off_coarse = 0;
  for (size_t i = 0; i < loops.size(); ++i) {
    EXPECT_NEAR(odd_path_measure(cc, F0c, odd[i]), loops[i].weight, 1e-12) << "loop " << i;
    for (int v : loops[i].vertices) off_coarse += v >= static_cast<int>(level->fine_vertex.size());
  }
  EXPECT_GT(off_coarse, 0);  // the test means something only if some loop leaves the coarse vertices
}

TEST(Subdivision, AnArcBackToItsSideIsPushedAcrossNotMisread) {
  // The detouring (2, 1) loop's coarse F(0), diffused on the coarse torus, must reach the
  // harmonic foliation of a (2, 1) loop there: the linear solve of a straight coarse (2, 1)
  // loop.  Read off the edge values instead (each coarse edge as its two halves, faces left as
  // they are since all are valid), the arc that comes back to its side is misread and the
  // diffusion lands in another class, at a twentieth of that energy.
  const int nu = 48, nv = 20;
  const TriMesh m = make_torus(nu, nv);
  const Connectivity cf = build_connectivity(m);
  const InitialFoliation init = initial_foliation(cf, 1, {detouring_loop(nu, nv)});
  const auto level = unsubdivide(cf, soup_of(m));
  ASSERT_TRUE(level.has_value());
  const TriMesh coarse = build_mesh(level->coarse);
  const Connectivity cc = build_connectivity(coarse);
  const std::vector<double> F0c = coarse_initial(cf, init, *level, cc);
  ASSERT_EQ(classify(cc, F0c, 1e-12).invalid_faces, 0);
  const std::vector<double> alpha = cotan_weights(coarse, cc);
  DiffusionOptions d;
  d.tolerance = 1e-10;
  const DiffusionResult r = diffuse(cc, alpha, F0c, 1.0, d);
  ASSERT_TRUE(r.converged);
  Loop straight;  // (2, 1) on the coarse grid: 2 * 24 steps in i, 10 in j
  const int cu = nu / 2, cv = nv / 2;
  for (int k = 0, i = 0, j = 0; k < 2 * cu; ++k) {
    straight.vertices.push_back((i % cu) * cv + j % cv);
    if (((k + 1) * cv) / (2 * cu) > j) ++j;
    ++i;
  }
  const InitialFoliation is = initial_foliation(cc, 1, {straight});
  const double harmonic = dirichlet_energy(alpha, test::linear_one_loop_foliation(cc, alpha, is.values, 1.0));
  EXPECT_NEAR(r.energy, harmonic, 1e-6 * harmonic);
  // And the pipeline from the coarse start reaches the fine linear solve.
  const auto Lm = test::load_tri_mesh(m);
  const FoliateResult on = foliate(Lm.mesh, Lm.report, {detouring_loop(nu, nv)}, tight(true));
  EXPECT_EQ(on.coarse_levels, 1);
  const double fine_harmonic = dirichlet_energy(on.alpha, test::linear_one_loop_foliation(on.conn, on.alpha, on.initial, 1.0));
  EXPECT_NEAR(on.diffusion.energy, fine_harmonic, 1e-8 * fine_harmonic);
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

// The Fast solver (fast_diffusion.h) against the paper-faithful Whitehead solver: the same
// harmonic foliation (edge values, energy, zeros) on small meshes of genus 1 to 4 with several
// loop sets, never an invalid face or a pole, and the properties of one fixed-combinatorics solve.
#include "support.h"

#include "hqd/fast_diffusion.h"
#include "hqd/generate.h"
#include "hqd/loop_search.h"

#include <algorithm>
#include <cmath>

using namespace hqd;

namespace {

FoliateOptions options(DiffusionSolver solver, double tol) {
  FoliateOptions o;
  o.diffusion.method = DiffusionMethod::ThreeStep;
  o.diffusion.solver = solver;
  o.diffusion.tolerance = tol;
  return o;
}

double weight_max(const std::vector<Loop>& loops) {
  double w = 0.0;
  for (const auto& L : loops) w = std::max(w, L.weight);
  return w;
}

// The singularities on the triangulation the diffusion ran on.
const Classification& diffused(const FoliateResult& r) { return r.intrinsic ? r.working_singularities : r.singularities; }

std::vector<std::pair<bool, int>> zeros_of(const FoliateResult& r) {
  std::vector<std::pair<bool, int>> z;
  for (const auto& s : diffused(r).zeros) z.push_back({s.is_face, s.id});
  std::sort(z.begin(), z.end());
  return z;
}

// The largest edge-value difference between two runs, relative to the largest weight.
double edge_difference(const FoliateResult& a, const FoliateResult& b, double wmax) {
  double diff = 0.0;
  for (size_t e = 0; e < a.diffusion.values.size(); ++e)
    diff = std::max(diff, std::abs(a.diffusion.values[e] - b.diffusion.values[e]) / wmax);
  return diff;
}

// Fast and Whitehead, both to a tight tolerance, give the same foliation.
void expect_same_foliation(const LoadedMesh& L, const std::vector<Loop>& loops, const std::string& what) {
  SCOPED_TRACE(what);
  const double tol = 1e-10;
  const auto w = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Whitehead, tol));
  const auto f = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Fast, tol));
  ASSERT_TRUE(w.diffusion.converged);
  ASSERT_TRUE(f.diffusion.converged);
  EXPECT_FALSE(f.diffusion.fell_back);
  EXPECT_TRUE(diffused(f).poles.empty());
  EXPECT_EQ(diffused(f).invalid_faces, 0);
  EXPECT_LT(edge_difference(w, f, weight_max(loops)), 1e-6);
  EXPECT_NEAR(f.diffusion.energy, w.diffusion.energy, 1e-8 * w.diffusion.energy);
  EXPECT_EQ(zeros_of(f), zeros_of(w));
  // The zeros add up to 4 - 4g (no pole compensates).
  int sum = 0;
  for (const auto& z : diffused(f).zeros) sum += z.index;
  EXPECT_EQ(sum, 4 - 4 * L.report.genus);
}

}  // namespace

TEST(FastDiffusion, SameFoliationOnTheTorus) {
  const auto L = test::load_tri_mesh(make_torus(24, 10));
  expect_same_foliation(L, {test::torus_meridian(24, 10, 0, 1.3)}, "torus 24 x 10");
}

TEST(FastDiffusion, SameFoliationGenus2To4) {
  struct Case {
    int genus, resolution, configurations;
  };
  for (const Case k : {Case{2, 6, 3}, Case{3, 5, 2}, Case{4, 4, 2}}) {
    const auto L = test::load_tri_mesh(generate_surface({k.genus, k.resolution}));
    const Connectivity c = build_connectivity(L.mesh);
    const auto configs = test::loop_configurations(L.mesh, c, k.genus, k.configurations, 3);
    ASSERT_FALSE(configs.empty());
    for (size_t i = 0; i < configs.size(); ++i)
      expect_same_foliation(L, configs[i], "genus " + std::to_string(k.genus) + ", configuration " + std::to_string(i) +
                                               " (" + std::to_string(configs[i].size()) + " loops)");
  }
}

// Two loops whose strips share triangles (loops.h): the same foliation too.
TEST(FastDiffusion, SameFoliationWhereStripsOverlap) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = test::overlapping_strip_pair(L.mesh, c, 2);
  ASSERT_FALSE(loops.empty()) << "no candidate pair needs overlapping strips: the test needs a new case";
  expect_same_foliation(L, loops, "genus 2, overlapping strips");
}

// At the default tolerance, on a shared mesh and on generated ones with many loop sets: no
// invalid face, no pole, converged, and the zeros add up to 4 - 4g.
TEST(FastDiffusion, NeverAnInvalidFaceOrAPole) {
  std::vector<LoadedMesh> meshes;
  meshes.push_back(test::load_tri_mesh(generate_surface({2, 10})));
  meshes.push_back(test::load_tri_mesh(generate_surface({3, 8})));
  if (auto p = test::shared_mesh("3holes_4k.off")) meshes.push_back(load_mesh(*p));
  for (const auto& L : meshes) {
    const Connectivity c = build_connectivity(L.mesh);
    const auto configs = test::loop_configurations(L.mesh, c, L.report.genus, 4, 11);
    for (size_t i = 0; i < configs.size(); ++i) {
      SCOPED_TRACE("genus " + std::to_string(L.report.genus) + " V " + std::to_string(L.report.vertices) +
                   ", configuration " + std::to_string(i));
      const auto r = foliate(L.mesh, L.report, configs[i], options(DiffusionSolver::Fast, 1e-7));
      EXPECT_TRUE(r.diffusion.converged);
      EXPECT_FALSE(r.diffusion.fell_back);
      EXPECT_EQ(diffused(r).invalid_faces, 0);
      EXPECT_TRUE(diffused(r).poles.empty());
      int sum = 0;
      for (const auto& z : diffused(r).zeros) sum += z.index;
      EXPECT_EQ(sum, 4 - 4 * L.report.genus);
    }
  }
}

// Where Whitehead from F(0) cannot be run to convergence (30k vertices and more),
// `bench_diffusion polish` checks Fast's foliation with Whitehead's own moves instead: Fast
// stopped early (another foliation of the class), then the Whitehead solver's free diffusion
// (every vertex, descent moves only, no solve) from there (docs/benchmarks.md, "Whitehead's
// moves from Fast's result").  Here, where the Whitehead three-step run from F(0) converges too,
// the check gives that run's foliation (energy to 1e-8, zeros, edges to 1e-6, no pole), and so
// Fast's; and from Fast's tight result the moves find nothing to do.
TEST(FastDiffusion, WhiteheadMovesFromAnEarlyFastStopReachTheWhiteheadFoliation) {
  struct Case {
    int genus, resolution;
  };
  for (const Case k : {Case{2, 6}, Case{3, 5}, Case{4, 4}}) {
    SCOPED_TRACE("genus " + std::to_string(k.genus));
    const auto L = test::load_tri_mesh(generate_surface({k.genus, k.resolution}));
    const Connectivity c0 = build_connectivity(L.mesh);
    const auto loops = automatic_loops(L.mesh, c0, k.genus, {AutoLoopMode::Handles});
    const auto whitehead = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Whitehead, 1e-10));
    const auto tight = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Fast, 1e-10));
    const auto early = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Fast, 1e-3));
    ASSERT_TRUE(whitehead.diffusion.converged);
    ASSERT_TRUE(tight.diffusion.converged);
    EXPECT_FALSE(tight.diffusion.fell_back);
    // All three on one triangulation (Triangulation::Auto may keep the clamped input instead).
    for (const FoliateResult* r : {&tight, &early}) {
      ASSERT_EQ(r->intrinsic, whitehead.intrinsic);
      ASSERT_EQ(r->working.flips.size(), whitehead.working.flips.size());
    }
    const Connectivity& c = whitehead.intrinsic ? whitehead.working.conn : whitehead.conn;
    const auto& W = whitehead.intrinsic ? whitehead.working_values : whitehead.diffusion.values;
    const auto& F_early = early.intrinsic ? early.working_values : early.diffusion.values;
    const auto& F_tight = tight.intrinsic ? tight.working_values : tight.diffusion.values;
    const double wmax = weight_max(loops), E = whitehead.diffusion.energy;
    DiffusionOptions d;
    d.method = DiffusionMethod::Gtp;  // free Whitehead moves, every vertex
    d.solver = DiffusionSolver::Whitehead;
    d.tolerance = 1e-10;
    // The early stop is another foliation, further from the minimum.
    ASSERT_GT(dirichlet_energy(whitehead.alpha, F_early), E * (1 + 1e-8));
    const DiffusionResult p = diffuse(c, whitehead.alpha, F_early, wmax, d);
    EXPECT_TRUE(p.converged);
    EXPECT_NEAR(p.energy, E, 1e-8 * E);
    const Classification a = classify(c, p.values, whitehead.tau);
    EXPECT_TRUE(a.poles.empty());
    EXPECT_EQ(a.invalid_faces, 0);
    std::vector<std::pair<bool, int>> z;
    for (const auto& s : a.zeros) z.push_back({s.is_face, s.id});
    std::sort(z.begin(), z.end());
    EXPECT_EQ(z, zeros_of(whitehead));
    double diff = 0.0;
    for (size_t e = 0; e < W.size(); ++e) diff = std::max(diff, std::abs(p.values[e] - W[e]) / wmax);
    EXPECT_LT(diff, 1e-6);
    // From Fast's own result: every move's step is at rounding level, below the tolerance.
    const DiffusionResult q = diffuse(c, whitehead.alpha, F_tight, wmax, d);
    EXPECT_LT(q.moves, c.n_vertices);
    EXPECT_NEAR(q.energy, tight.diffusion.energy, 1e-12 * tight.diffusion.energy);
  }
}

// One solve with the combinatorics fixed: energy does not rise, every face stays valid, every
// vertex and face index stays, and the vertices that moved are coclosed (G = 0).  Not all of
// them exactly: when blocking vertices are pinned after the solve without solving again, their
// free neighbours keep values solved for the unpinned system (fast_diffusion.cpp).
TEST(FastDiffusion, FixedCombinatoricsStepKeepsIndicesAndBalancesFreeVertices) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const Connectivity c0 = build_connectivity(L.mesh);
  const auto loops = test::loop_configurations(L.mesh, c0, 2, 1, 1).at(0);
  FoliateOptions o = options(DiffusionSolver::Whitehead, 1e-3);
  const auto r = foliate(L.mesh, L.report, loops, o);
  const Connectivity& c = r.intrinsic ? r.working.conn : r.conn;
  std::vector<double> F = r.intrinsic ? r.working_values : r.diffusion.values;
  const double tau = r.tau;
  std::vector<int> vi(c.n_vertices), fi(c.n_faces);
  for (int v = 0; v < c.n_vertices; ++v) vi[v] = vertex_index(c, F, v, tau);
  for (int f = 0; f < c.n_faces; ++f) fi[f] = face_index(c, F, f, tau);
  const FixedCombinatoricsStep s = fixed_combinatorics_step(c, r.alpha, F, tau, 30);
  ASSERT_TRUE(s.taken);
  EXPECT_GT(s.free_vertices, c.n_vertices / 2);
  EXPECT_LE(s.energy_after, s.energy_before);
  EXPECT_NEAR(s.energy_after, dirichlet_energy(r.alpha, F), 1e-12 * s.energy_after);
  int balanced = 0;
  for (int f = 0; f < c.n_faces; ++f) {
    EXPECT_TRUE(face_valid(c, F, f, tau)) << "face " << f;
    EXPECT_EQ(face_index(c, F, f, tau), fi[f]) << "face " << f;
  }
  for (int v = 0; v < c.n_vertices; ++v) {
    EXPECT_EQ(vertex_index(c, F, v, tau), vi[v]) << "vertex " << v;
    // A regular vertex (two sectors) is coclosed iff A_1 = A_2, i.e. its move gradient is 0.
    if (vi[v] == 0 && sectors(c, F, v, tau).size() == 2) {
      const WhiteheadMove m = optimal_move(c, r.alpha, F, v, tau);
      if (!m.descent || m.gradient <= 1e-9 * m.weight_sum) ++balanced;
    }
  }
  EXPECT_GE(balanced, 0.9 * s.free_vertices);
}

// The patch solve of the local rounds: with every vertex in the patch it is the whole-mesh
// solve (a separately assembled system, the same step to rounding); with part of the mesh,
// nothing outside the patch moves, and the step keeps every index and lowers the energy.
TEST(FastDiffusion, PatchStepIsTheWholeStepRestricted) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const Connectivity c0 = build_connectivity(L.mesh);
  const auto loops = test::loop_configurations(L.mesh, c0, 2, 1, 1).at(0);
  const auto r = foliate(L.mesh, L.report, loops, options(DiffusionSolver::Whitehead, 1e-3));
  const Connectivity& c = r.intrinsic ? r.working.conn : r.conn;
  const std::vector<double> F0 = r.intrinsic ? r.working_values : r.diffusion.values;
  const double tau = r.tau, wmax = weight_max(loops);

  // The step over `patch` against the whole-mesh step from the same F; returns the latter.
  auto same_step = [wmax](const Connectivity& cc, const std::vector<double>& al, const std::vector<double>& F, double t,
                          const std::vector<int>& patch) {
    std::vector<double> whole = F, part = F;
    const FixedCombinatoricsStep a = fixed_combinatorics_step(cc, al, whole, t, 30);
    const FixedCombinatoricsStep b = fixed_combinatorics_step(cc, al, part, t, 30, &patch);
    EXPECT_TRUE(a.taken);
    EXPECT_TRUE(b.taken);
    EXPECT_EQ(a.free_vertices, b.free_vertices);
    EXPECT_EQ(a.pinned, b.pinned);
    EXPECT_EQ(a.solves, b.solves);
    double diff = 0.0, moved = 0.0;
    for (size_t e = 0; e < F.size(); ++e) {
      diff = std::max(diff, std::abs(whole[e] - part[e]) / wmax);
      moved = std::max(moved, std::abs(whole[e] - F[e]) / wmax);
    }
    EXPECT_GT(moved, 1e-4) << "the step must move something for the comparison to mean anything";
    EXPECT_LT(diff, 1e-10);
    return a;
  };
  std::vector<int> every(c.n_vertices);
  for (int v = 0; v < c.n_vertices; ++v) every[v] = v;
  const FixedCombinatoricsStep a = same_step(c, r.alpha, F0, tau, every);

  // Half the mesh: the vertices with the lower half of the ids.
  std::vector<int> half;
  std::vector<char> in(c.n_vertices, 0);
  for (int v = 0; v < c.n_vertices / 2; ++v) half.push_back(v), in[v] = 1;
  std::vector<double> F = F0;
  std::vector<int> vi(c.n_vertices), fi(c.n_faces);
  for (int v = 0; v < c.n_vertices; ++v) vi[v] = vertex_index(c, F, v, tau);
  for (int f = 0; f < c.n_faces; ++f) fi[f] = face_index(c, F, f, tau);
  const FixedCombinatoricsStep h = fixed_combinatorics_step(c, r.alpha, F, tau, 30, &half);
  ASSERT_TRUE(h.taken);
  EXPECT_GT(h.free_vertices, 0);
  EXPECT_LT(h.free_vertices, a.free_vertices);
  EXPECT_LT(h.energy_after, h.energy_before);
  for (int e = 0; e < c.n_edges; ++e)
    if (!in[c.edge_vertices[e][0]] && !in[c.edge_vertices[e][1]]) EXPECT_EQ(F[e], F0[e]) << "edge " << e;
  for (int f = 0; f < c.n_faces; ++f) {
    EXPECT_TRUE(face_valid(c, F, f, tau)) << "face " << f;
    EXPECT_EQ(face_index(c, F, f, tau), fi[f]) << "face " << f;
  }
  for (int v = 0; v < c.n_vertices; ++v) EXPECT_EQ(vertex_index(c, F, v, tau), vi[v]) << "vertex " << v;

  // Early in stage 1 (fast_diffuse solves over the vertices with a positive spoke while they are
  // less than half the mesh): those vertices hold every free one, so that is the whole step.
  std::vector<double> alpha0 = cotan_weights(L.mesh, c0);
  for (double& x : alpha0) x = std::max(x, 1e-3);
  DiffusionOptions o;
  o.max_moves = c0.n_vertices / 3;
  std::vector<char> visited(c0.n_vertices, 0);
  const std::vector<double> S =
      detail::whitehead_stages(c0, alpha0, initial_foliation(c0, 2, loops).values, wmax, o, 1, 1, &visited).values;
  const double tau0 = o.tight_tolerance * wmax;
  std::vector<int> live;
  for (int v = 0; v < c0.n_vertices; ++v)
    for (int k = c0.star_begin[v]; k < c0.star_begin[v + 1]; ++k)
      if (S[c0.star_spoke[k]] > tau0) {
        live.push_back(v);
        break;
      }
  ASSERT_LT(2 * live.size(), static_cast<size_t>(c0.n_vertices)) << "stage 1 went too far for the comparison";
  same_step(c0, alpha0, S, tau0, live);
}

// Local rounds (FastDiffusionOptions::local_rounds) change the route, not the result: the same
// foliation as whole-mesh rounds (edge values within 1e-6, energy within 1e-9, the same zeros)
// at tolerance 1e-10, on a mesh where they are taken, with not many more solves.
TEST(FastDiffusion, LocalRoundsReachTheSameFoliation) {
  const auto L = test::load_tri_mesh(generate_surface({2, 30}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = test::loop_configurations(L.mesh, c, 2, 1, 1).at(0);
  FoliateOptions with = options(DiffusionSolver::Fast, 1e-10);
  with.coarse_to_fine = false;  // from F(0), where the rounds are many; a coarse start needs 1 or 2
  FoliateOptions without = with;
  without.diffusion.fast.local_rounds = 0;
  const auto a = foliate(L.mesh, L.report, loops, with);
  const auto b = foliate(L.mesh, L.report, loops, without);
  ASSERT_TRUE(a.diffusion.converged);
  ASSERT_TRUE(b.diffusion.converged);
  EXPECT_GT(a.diffusion.local_rounds, 0) << "no local round was taken: the test needs a larger case";
  EXPECT_EQ(b.diffusion.local_rounds, 0);
  // A wrong patch solve would still end right (its steps are refused as no descent, and the
  // whole-mesh rounds finish the work), only slower: it must not cost many more solves.
  EXPECT_LE(a.diffusion.solves, 1.5 * b.diffusion.solves) << a.diffusion.solves << " against " << b.diffusion.solves;
  EXPECT_LE(a.diffusion.rounds, 1.5 * b.diffusion.rounds) << a.diffusion.rounds << " against " << b.diffusion.rounds;
  EXPECT_FALSE(a.diffusion.fell_back);
  EXPECT_TRUE(diffused(a).poles.empty());
  EXPECT_EQ(diffused(a).invalid_faces, 0);
  EXPECT_LT(edge_difference(a, b, weight_max(loops)), 1e-6);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-9 * b.diffusion.energy);
  EXPECT_EQ(zeros_of(a), zeros_of(b));
}

// The first round solves a patch too when few vertices still move before it: stage 1's last
// solve (from a coarse start, around the start's poles) was over the whole mesh, and another
// one would mostly repeat it.  On generate_surface({4, 25}) with its handles, every round of the
// run from its start is local (with the first round over the whole mesh, first_round_patch
// off, at most all but one are), and the run ends where whole-mesh rounds do.
TEST(FastDiffusion, TheFirstRoundSolvesAPatchWhenFewVerticesMove) {
  const auto L = test::load_tri_mesh(generate_surface({4, 25}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = automatic_loops(L.mesh, c, 4, {});
  FoliateOptions whole, first_whole;
  whole.diffusion.fast.local_rounds = 0;
  first_whole.diffusion.fast.first_round_patch = false;  // the first round over the whole mesh
  const auto a = foliate(L.mesh, L.report, loops, {});
  const auto b = foliate(L.mesh, L.report, loops, whole);
  const auto before = foliate(L.mesh, L.report, loops, first_whole);
  ASSERT_GE(a.coarse_attempts, 1) << "no coarse start: the test needs another case";
  ASSERT_FALSE(a.coarse_redone);
  ASSERT_TRUE(a.diffusion.converged);
  ASSERT_TRUE(b.diffusion.converged);
  ASSERT_GE(a.diffusion.rounds, 1) << "no round: the test needs another case";
  EXPECT_EQ(a.diffusion.local_rounds, a.diffusion.rounds) << "the first round solved the whole mesh";
  EXPECT_EQ(b.diffusion.local_rounds, 0);
  ASSERT_GE(before.diffusion.rounds, 1);
  EXPECT_LT(before.diffusion.local_rounds, before.diffusion.rounds);
  EXPECT_TRUE(diffused(a).poles.empty());
  EXPECT_EQ(diffused(a).invalid_faces, 0);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-6 * b.diffusion.energy);
  EXPECT_EQ(zeros_of(a), zeros_of(b));
}

// The CHOLMOD factorization (FastFactorization::Cholmod; EigenLdlt where the library is built
// without it) reaches the same foliation as the default one, local rounds included: its patch
// solves are numbered in an ordering computed apart from CHOLMOD's own.
TEST(FastDiffusion, CholmodFactorizationReachesTheSameFoliation) {
  const auto L = test::load_tri_mesh(generate_surface({2, 30}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = test::loop_configurations(L.mesh, c, 2, 1, 1).at(0);
  FoliateOptions eigen = options(DiffusionSolver::Fast, 1e-10), cholmod = eigen;
  cholmod.diffusion.fast.factorization = FastFactorization::Cholmod;
  const auto a = foliate(L.mesh, L.report, loops, cholmod);
  const auto b = foliate(L.mesh, L.report, loops, eigen);
  ASSERT_TRUE(a.diffusion.converged);
  ASSERT_TRUE(b.diffusion.converged);
  EXPECT_GT(a.diffusion.local_rounds, 0) << "no local round was taken: the test needs a larger case";
  EXPECT_FALSE(a.diffusion.fell_back);
  EXPECT_TRUE(diffused(a).poles.empty());
  EXPECT_EQ(diffused(a).invalid_faces, 0);
  EXPECT_LT(edge_difference(a, b, weight_max(loops)), 1e-6);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-9 * b.diffusion.energy);
  EXPECT_EQ(zeros_of(a), zeros_of(b));
}

// Regular vertices with zero spokes move in the solve.  On make_torus(20, 8) a function of the
// ring alone, u = w (i + p_i) / nu with p_i random, gives F = |du| with every edge inside a ring
// at 0: every vertex is regular with two zero spokes (the level set runs along its ring).  One
// solve must land on the harmonic function (an independent linear solve), every vertex moved;
// with the zero-spoke vertices held fixed (the first rule) nothing could move at all.
TEST(FastDiffusion, ZeroSpokeVerticesMoveInTheSolve) {
  const int nu = 20, nv = 8;
  const double w = 1.3;
  const auto L = test::load_tri_mesh(make_torus(nu, nv));
  const Connectivity c = build_connectivity(L.mesh);
  const std::vector<double> alpha = cotan_weights(L.mesh, c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.3, 0.3);
  std::vector<double> u(nu);
  for (int i = 0; i < nu; ++i) u[i] = w * (i + (i == 0 ? 0.0 : U(rng))) / nu;
  std::vector<double> F(c.n_edges);
  int zero_edges = 0;
  for (int e = 0; e < c.n_edges; ++e) {
    const int a = c.edge_vertices[e][0] / nv, b = c.edge_vertices[e][1] / nv;
    double d = u[b] - u[a];
    if (a == nu - 1 && b == 0) d += w;
    if (a == 0 && b == nu - 1) d -= w;
    F[e] = std::abs(d);
    zero_edges += a == b;
  }
  ASSERT_EQ(zero_edges, nu * nv);
  const double tau = 1e-12 * w;
  for (int v = 0; v < c.n_vertices; ++v) ASSERT_EQ(vertex_index(c, F, v, tau), 0);
  const FixedCombinatoricsStep s = fixed_combinatorics_step(c, alpha, F, tau, 30);
  ASSERT_TRUE(s.taken);
  EXPECT_EQ(s.free_vertices, c.n_vertices);
  EXPECT_EQ(s.pinned, 0);
  const std::vector<double> lin = test::linear_torus_foliation(c, alpha, nu, nv, w);
  double diff = 0.0;
  for (int e = 0; e < c.n_edges; ++e) diff = std::max(diff, std::abs(F[e] - lin[e]) / w);
  EXPECT_LT(diff, 1e-9);
  EXPECT_NEAR(s.energy_after, dirichlet_energy(alpha, lin), 1e-10 * s.energy_after);
  for (int v = 0; v < c.n_vertices; ++v) EXPECT_EQ(vertex_index(c, F, v, tau), 0) << "vertex " << v;
}

// A pole that a guarded chain of moves reaches with no descent move of its own is absorbed by a
// neighbour's move (DiffusionOptions::absorb_stuck_poles, on for Fast's Whitehead moves).  On
// this genus-5 surface (9305 vertices, the benchmark's loop) the Fast run without it stalls on
// a deferred move and would hand over to the Whitehead solver, which ends with hundreds of poles
// (docs/benchmarks.md); with it the Fast run converges, pole-free, at a lower energy.
TEST(FastDiffusion, AbsorbingStuckPolesLetsAStalledRunFinish) {
  const auto L = test::load_tri_mesh(generate_surface({5, 25}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto configs = admissible_configurations(L.mesh, c, 5, 1, 1);
  ASSERT_FALSE(configs.empty());
  FoliateOptions off = options(DiffusionSolver::Fast, 1e-7);
  off.diffusion.fast.absorb_stuck_poles = false;
  off.diffusion.fast.fallback = false;
  // With local rounds this case happens to finish without absorption too; the stall is the one
  // seen with whole-mesh rounds.
  off.diffusion.fast.local_rounds = 0;
  const auto stalled = foliate(L.mesh, L.report, configs[0], off);
  EXPECT_FALSE(stalled.diffusion.converged && diffused(stalled).poles.empty())
      << "the run no longer stalls without absorption: the test needs a new case";
  const auto r = foliate(L.mesh, L.report, configs[0], options(DiffusionSolver::Fast, 1e-7));
  EXPECT_TRUE(r.diffusion.converged);
  EXPECT_FALSE(r.diffusion.fell_back);
  EXPECT_TRUE(diffused(r).poles.empty());
  EXPECT_EQ(diffused(r).invalid_faces, 0);
  EXPECT_LE(r.diffusion.energy, stalled.diffusion.energy * (1.0 + 1e-12));
  int sum = 0;
  for (const auto& z : diffused(r).zeros) sum += z.index;
  EXPECT_EQ(sum, 4 - 4 * 5);
}

// The solves' elimination order computed apart (fast_elimination_order, as the pipeline does on
// a second thread) and passed in gives the very same run as the one the solver computes itself,
// and is the order the result reports.  Without METIS there is no such order: both runs order
// the mesh themselves.
TEST(FastDiffusion, AnEliminationOrderComputedApartGivesTheSameRun) {
  const auto L = test::load_tri_mesh(generate_surface({2, 24}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = test::loop_configurations(L.mesh, c, 2, 1, 1).at(0);
  FoliateOptions own = options(DiffusionSolver::Fast, 1e-9);
  own.triangulation = Triangulation::Clamp;  // the input's connectivity is the one diffused on
  own.coarse_to_fine = false;
  FoliateOptions given = own;
  given.diffusion.fast.elimination_order = fast_elimination_order(c);
  const auto a = foliate(L.mesh, L.report, loops, own);
  const auto b = foliate(L.mesh, L.report, loops, given);
  ASSERT_TRUE(a.diffusion.converged);
  EXPECT_EQ(a.diffusion.values, b.diffusion.values);  // bit for bit
  EXPECT_EQ(a.diffusion.moves, b.diffusion.moves);
  EXPECT_EQ(a.diffusion.solves, b.diffusion.solves);
  EXPECT_EQ(a.diffusion.elimination_order, given.diffusion.fast.elimination_order);
  if (!given.diffusion.fast.elimination_order.empty()) {
    std::vector<int> sorted = given.diffusion.fast.elimination_order;
    std::sort(sorted.begin(), sorted.end());
    for (int v = 0; v < c.n_vertices; ++v) ASSERT_EQ(sorted[v], v);
  }
  // Not a permutation of the vertices: ignored, the solver orders the mesh itself.
  FoliateOptions wrong = own;
  wrong.diffusion.fast.elimination_order.assign(c.n_vertices, 0);
  const auto w = foliate(L.mesh, L.report, loops, wrong);
  EXPECT_EQ(a.diffusion.values, w.diffusion.values);
}

// FastDiffusionOptions::stop_at_stage2_poles returns the values stage 2 left, unconverged and
// before any round, when they have a pole, and changes nothing otherwise.  sculpt_6k from F(0)
// with its first handle loop, no pole repair: stage 2 leaves a pole there.
TEST(FastDiffusion, StoppingAtStage2PolesReturnsWhatStage2Left) {
  const auto path = test::shared_mesh("sculpt_6k.off");
  if (!path) GTEST_SKIP() << "shared meshes not present";
  const auto m = load_mesh(*path);
  const Connectivity c = build_connectivity(m.mesh);
  const auto handles = automatic_loops(m.mesh, c, m.report.genus, {AutoLoopMode::Handles});
  ASSERT_FALSE(handles.empty());
  FoliateOptions run = options(DiffusionSolver::Fast, 1e-7);
  run.triangulation = Triangulation::IntrinsicDelaunay;
  run.coarse_to_fine = false;
  run.diffusion.fast.fallback = false;
  run.diffusion.fast.pole_repair_passes = 0;
  run.diffusion.keep_stage_values = true;
  FoliateOptions stop = run;
  stop.diffusion.fast.stop_at_stage2_poles = true;
  const auto whole = foliate(m.mesh, m.report, {handles[0]}, run);
  const auto cut = foliate(m.mesh, m.report, {handles[0]}, stop);
  const size_t poles2 = classify(whole.working.conn, whole.diffusion.after_stage2, whole.tau).poles.size();
  ASSERT_GT(poles2, 0u) << "stage 2 leaves no pole here: the test needs another case";
  EXPECT_TRUE(whole.diffusion.converged);
  EXPECT_GT(whole.diffusion.rounds, 0);
  EXPECT_FALSE(cut.diffusion.converged);
  EXPECT_EQ(cut.diffusion.rounds, 0);
  EXPECT_TRUE(cut.working_values == whole.diffusion.after_stage2);  // bit for bit
  EXPECT_EQ(cut.working_singularities.poles.size(), poles2);
  EXPECT_EQ(cut.working_singularities.invalid_faces, 0);
  EXPECT_NEAR(cut.diffusion.energy, dirichlet_energy(whole.alpha, whole.diffusion.after_stage2),
              1e-12 * cut.diffusion.energy);
}

// Where stage 2 leaves no pole, stop_at_stage2_poles changes nothing (the torus, one loop).
TEST(FastDiffusion, StoppingAtStage2PolesChangesNothingWithoutThem) {
  const auto torus = test::load_tri_mesh(generate_surface({1, 16}));
  const auto loops = automatic_loops(torus.mesh, build_connectivity(torus.mesh), 1, {});
  FoliateOptions plain = options(DiffusionSolver::Fast, 1e-7);
  plain.coarse_to_fine = false;
  FoliateOptions stopping = plain;
  stopping.diffusion.fast.stop_at_stage2_poles = true;
  const auto a = foliate(torus.mesh, torus.report, loops, plain);
  const auto b = foliate(torus.mesh, torus.report, loops, stopping);
  ASSERT_TRUE(a.diffusion.converged);
  EXPECT_TRUE(a.diffusion.values == b.diffusion.values);
}

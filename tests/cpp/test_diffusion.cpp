// Diffusion: agreement with an independent linear solve on the torus, the class test, the
// three-step intermediate states, homotopy invariance, and the two wrong move rules.
#include "support.h"

#include "hqd/errors.h"
#include "hqd/generate.h"

#include <cmath>
#include <limits>

using namespace hqd;

namespace {

constexpr int kNu = 20, kNv = 8;

FoliateOptions tight_options(DiffusionMethod m, double tol = 1e-12) {
  FoliateOptions o;
  o.diffusion.method = m;
  o.diffusion.tolerance = tol;
  o.diffusion.keep_stage_values = true;
  return o;
}

double max_rel_diff(const std::vector<double>& a, const std::vector<double>& b, double scale) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]) / scale);
  return d;
}

}  // namespace

class TorusDiffusion : public ::testing::TestWithParam<DiffusionMethod> {};

TEST_P(TorusDiffusion, MatchesLinearSolveAndKeepsItsClass) {
  const auto L = test::load_tri_mesh(make_torus(kNu, kNv));
  const double w = 1.7;
  const auto r = foliate(L.mesh, L.report, {test::torus_meridian(kNu, kNv, 0, w)}, tight_options(GetParam()));
  ASSERT_TRUE(r.diffusion.converged);
  EXPECT_TRUE(r.singularities.zeros.empty());
  EXPECT_TRUE(r.singularities.poles.empty());
  EXPECT_EQ(r.singularities.invalid_faces, 0);
  const auto lin = test::linear_torus_foliation(r.conn, r.alpha, kNu, kNv, w);
  EXPECT_LT(max_rel_diff(r.diffusion.values, lin, w), 1e-6);
  EXPECT_NEAR(r.diffusion.energy, dirichlet_energy(r.alpha, lin), 1e-9 * r.diffusion.energy);
  // Class test: crossing the loop once still costs exactly w.
  EXPECT_NEAR(odd_path_measure(r.conn, r.diffusion.values, r.loops[0].rungs), w, 1e-9 * w);
}

INSTANTIATE_TEST_SUITE_P(BothMethods, TorusDiffusion, ::testing::Values(DiffusionMethod::ThreeStep, DiffusionMethod::Gtp),
                         [](const auto& info) { return info.param == DiffusionMethod::Gtp ? "Gtp" : "ThreeStep"; });

TEST(Diffusion, ThreeStepIntermediateStates) {
  const auto L = test::load_tri_mesh(make_torus(kNu, kNv));
  const auto r = foliate(L.mesh, L.report, {test::torus_meridian(kNu, kNv, 0)}, tight_options(DiffusionMethod::ThreeStep, 1e-10));
  const auto& c = r.conn;
  // After stage 1 the untouched faces (all three corners unvisited) form a one-triangle-wide
  // closed strip: every such face has exactly two such neighbours, they are connected, and the
  // strip is an annulus (V - E + F = 0), not a disk.
  const auto& unvisited = r.diffusion.foliation_graph_vertices;
  std::vector<char> strip(c.n_faces, 0);
  int n_strip = 0;
  for (int f = 0; f < c.n_faces; ++f) {
    strip[f] = unvisited[c.face_vertices[f][0]] && unvisited[c.face_vertices[f][1]] && unvisited[c.face_vertices[f][2]];
    n_strip += strip[f];
  }
  ASSERT_GT(n_strip, 0);
  std::set<int> sv, se;
  for (int f = 0; f < c.n_faces; ++f) {
    if (!strip[f]) continue;
    int nbrs = 0;
    for (int e : c.face_edges[f]) {
      const int g = c.edge_faces[e][0] == f ? c.edge_faces[e][1] : c.edge_faces[e][0];
      nbrs += strip[g];
      se.insert(e);
    }
    for (int v : c.face_vertices[f]) sv.insert(v);
    EXPECT_EQ(nbrs, 2) << "face " << f;
  }
  EXPECT_EQ(static_cast<int>(sv.size()) - static_cast<int>(se.size()) + n_strip, 0);
  // It is homotopic to the loop: it meets every ring of the grid... of the other direction
  // (each tube circle j) exactly like the meridian does, so its vertices cover all j.
  std::set<int> js;
  for (int v : sv) js.insert(v % kNv);
  EXPECT_EQ(static_cast<int>(js.size()), kNv);
  // After stage 2 no vertex is a pole.
  for (int v = 0; v < c.n_vertices; ++v) EXPECT_LE(vertex_index(c, r.diffusion.after_stage2, v, r.tau), 0) << "vertex " << v;
}

TEST(Diffusion, HomotopicLoopsGiveTheSameFoliation) {
  const auto L = test::load_tri_mesh(make_torus(kNu, kNv));
  // A straight meridian, and a loop in the same class that steps over to the next ring along a
  // diagonal and comes back along a ring edge.
  Loop straight = test::torus_meridian(kNu, kNv, 5);
  Loop stair;
  for (int j = 0; j <= 2; ++j) stair.vertices.push_back(9 * kNv + j);
  for (int j = 3; j < kNv; ++j) stair.vertices.push_back(10 * kNv + j);
  stair.vertices.push_back(9 * kNv + kNv - 1);
  const auto a = foliate(L.mesh, L.report, {straight}, tight_options(DiffusionMethod::ThreeStep, 1e-10));
  const auto b = foliate(L.mesh, L.report, {stair}, tight_options(DiffusionMethod::ThreeStep, 1e-10));
  EXPECT_LT(max_rel_diff(a.diffusion.values, b.diffusion.values, 1.0), 1e-4);

}

TEST(Diffusion, GenusTwoClassTestAndZeros) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const auto configs = test::loop_configurations(L.mesh, build_connectivity(L.mesh), 2, 3, 7);
  ASSERT_FALSE(configs.empty());
  for (const auto& loops : configs) {
    const auto r = foliate(L.mesh, L.report, loops, tight_options(DiffusionMethod::ThreeStep, 1e-7));
    EXPECT_TRUE(r.diffusion.converged) << r.diffusion.moves << " moves, max step " << r.diffusion.max_gradient;
    EXPECT_TRUE(r.singularities.poles.empty()) << r.singularities.poles.size() << " poles, " << loops.size() << " loops";
    EXPECT_EQ(r.singularities.invalid_faces, 0);
    int zeros = 0;
    for (const auto& z : r.singularities.zeros) zeros += z.index;
    EXPECT_EQ(zeros, -4);
    // Class test with one loop: crossing it once costs its weight before and after.
    if (loops.size() == 1) {
      const auto& P = r.loops[0];
      EXPECT_NEAR(odd_path_measure(r.conn, r.initial, P.rungs), P.weight, 1e-12);
      EXPECT_NEAR(odd_path_measure(r.conn, r.diffusion.values, P.rungs), P.weight, 1e-6 * P.weight);
    }
  }
}

TEST(Diffusion, MoveCapReturnsAValidUnconvergedFoliation) {
  const auto L = test::load_tri_mesh(make_torus(kNu, kNv));
  for (auto method : {DiffusionMethod::ThreeStep, DiffusionMethod::Gtp}) {
    FoliateOptions o;
    o.diffusion.method = method;
    o.diffusion.max_moves = 500;
    const auto r = foliate(L.mesh, L.report, {test::torus_meridian(kNu, kNv, 0)}, o);
    EXPECT_FALSE(r.diffusion.converged);
    EXPECT_LE(r.diffusion.moves, 500 + 256);  // a stage-3 chain may finish past the cap
    EXPECT_EQ(r.singularities.invalid_faces, 0);
    EXPECT_EQ(r.singularities.index_sum, 0);
    EXPECT_FALSE(r.warnings.empty());
  }
}

TEST(Diffusion, ProgressReportsAndCancels) {
  const auto L = test::load_tri_mesh(make_torus(kNu, kNv));
  FoliateOptions o;
  o.diffusion.tolerance = 1e-10;
  o.diffusion.progress_every = 100;
  std::vector<Progress> seen;
  o.diffusion.progress = [&](const Progress& p) {
    seen.push_back(p);
    return true;
  };
  const auto r = foliate(L.mesh, L.report, {test::torus_meridian(kNu, kNv, 0)}, o);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().stage, "stage1");
  EXPECT_EQ(seen.back().stage, "stage3");
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i].energy, seen[i - 1].energy * (1 + 1e-12));
  for (const auto& p : seen) EXPECT_TRUE(p.fraction >= 0.0 && p.fraction <= 1.0);
  int calls = 0;
  o.diffusion.progress = [&](const Progress&) { return ++calls < 3; };
  EXPECT_THROW(foliate(L.mesh, L.report, {test::torus_meridian(kNu, kNv, 0)}, o), Cancelled);
  EXPECT_EQ(calls, 3);
}

TEST(Diffusion, HomotopicLoopsOnGenusTwoGiveTheSameFoliation) {
  // Two different candidate loops that validation calls homotopic (they bound an annulus):
  // each alone must diffuse to the same harmonic foliation (Theorem 5.2: unique in its class).
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const auto c = build_connectivity(L.mesh);
  const auto cand = candidate_loops(L.mesh, c);
  int compared = 0;
  for (size_t i = 0; i < cand.size() && compared < 2; ++i)
    for (size_t j = i + 1; j < cand.size() && compared < 2; ++j) {
      try {
        validate_loops(c, 2, {{cand[i], 1.0}, {cand[j], 1.0}});
        continue;
      } catch (const TopologyError& e) {
        if (std::string(e.what()).find("homotopic") == std::string::npos) continue;
      }
      const auto a = foliate(L.mesh, L.report, {{cand[i], 1.0}}, tight_options(DiffusionMethod::ThreeStep, 1e-10));
      const auto b = foliate(L.mesh, L.report, {{cand[j], 1.0}}, tight_options(DiffusionMethod::ThreeStep, 1e-10));
      EXPECT_TRUE(a.singularities.poles.empty() && b.singularities.poles.empty());
      EXPECT_LT(max_rel_diff(a.diffusion.values, b.diffusion.values, 1.0), 1e-4) << "candidates " << i << ", " << j;
      EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-6 * a.diffusion.energy);
      ++compared;
    }
  EXPECT_EQ(compared, 2);
}

// A loose tolerance must still give the pole-free foliation, only less converged: stage 1 runs
// to min(tolerance, stage1_tolerance) (diffusion.h).  Stopped at the loose tolerance itself
// (stage1_tolerance = 1), stage 1's front stops early on this genus-3 mesh with one loop, and
// the strips stage 2 lays over the wide unvisited region end in poles that no move removes.
TEST(Diffusion, LooseToleranceStillGivesAPoleFreeFoliation) {
  const auto L = test::load_tri_mesh(generate_surface({3, 20}));  // 3758 vertices
  const Connectivity c = build_connectivity(L.mesh);
  const auto configs = admissible_configurations(L.mesh, c, 3, 1, 1);
  ASSERT_FALSE(configs.empty());
  auto run = [&](DiffusionSolver solver, double tol, double stage1_tol) {
    FoliateOptions o;
    o.triangulation = Triangulation::Clamp;  // the diffusion's own result, on the input mesh
    o.diffusion.solver = solver;
    o.diffusion.tolerance = tol;
    o.diffusion.stage1_tolerance = stage1_tol;
    o.diffusion.fast.fallback = false;
    return foliate(L.mesh, L.report, configs[0], o);
  };
  EXPECT_THROW(run(DiffusionSolver::Fast, 1e-3, 0.0), InvalidInput);
  const auto early = run(DiffusionSolver::Fast, 1e-3, 1.0);
  ASSERT_FALSE(early.singularities.poles.empty()) << "stage 1 at 1e-3 no longer leaves poles here: the test needs a new case";
  double previous = std::numeric_limits<double>::infinity();
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    SCOPED_TRACE(tol);
    const auto r = run(DiffusionSolver::Fast, tol, DiffusionOptions{}.stage1_tolerance);
    EXPECT_TRUE(r.diffusion.converged);
    EXPECT_TRUE(r.singularities.poles.empty());
    EXPECT_EQ(r.singularities.invalid_faces, 0);
    int sum = 0;
    for (const auto& z : r.singularities.zeros) sum += z.index;
    EXPECT_EQ(sum, 4 - 4 * 3);
    EXPECT_LT(r.diffusion.energy, previous);  // tighter: lower energy
    previous = r.diffusion.energy;
  }
  // The paper's solver had the same fault (812 poles at 1e-3 with stage 1 at 1e-3).
  const auto w = run(DiffusionSolver::Whitehead, 1e-3, DiffusionOptions{}.stage1_tolerance);
  EXPECT_TRUE(w.diffusion.converged);
  EXPECT_TRUE(w.singularities.poles.empty());
}

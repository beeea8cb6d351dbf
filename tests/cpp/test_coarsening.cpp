// Intrinsic coarsening (coarsening.h): every level is a closed triangulation of the same surface
// carrying F(0) and the loops' crossing counts exactly (valid, whole counts, the same index sum);
// the removal rule keeps a vertex that a curve circles; on a torus (one harmonic foliation per
// class) the start from the coarse levels, and the round trip of the harmonic foliation down the
// coarsening and back, end at the independent linear solve; on genus 2 the start reaches the
// harmonic foliation of the run from F(0), with fewer solves.
#include "support.h"

#include "hqd/coarsening.h"
#include "hqd/foliation.h"
#include "hqd/generate.h"
#include "hqd/intrinsic.h"
#include "hqd/loops.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <string>
#include <vector>

using namespace hqd;

namespace {

struct Case {
  LoadedMesh L;
  Connectivity c;
  InitialFoliation init;
  std::vector<std::vector<double>> functions;  // F(0), then each loop's crossing counts
};

Case setup(const TriMesh& mesh, int genus) {
  Case s{test::load_tri_mesh(mesh), {}, {}, {}};
  s.c = build_connectivity(s.L.mesh);
  std::vector<Loop> loops = automatic_loops(s.L.mesh, s.c, genus, {});
  loops.back().weight = 1.5;
  s.init = initial_foliation(s.c, genus, loops);
  s.functions.push_back(s.init.values);
  for (const auto& loop : s.init.loops) {
    std::vector<double> count(s.c.n_edges, 0.0);
    for (int e : loop.rungs) count[e] += 1.0;
    s.functions.push_back(std::move(count));
  }
  return s;
}

}  // namespace

TEST(Coarsening, LevelsAreClosedTriangulationsCarryingTheLoopsExactly) {
  const Case s = setup(generate_surface({2, 40}), 2);
  const Coarsening cz = coarsen_intrinsic(s.c, edge_lengths(s.L.mesh, s.c), s.functions);
  ASSERT_GE(cz.levels.size(), 2u);
  int previous = s.c.n_vertices;
  for (const CoarseLevel& L : cz.levels) {
    const Connectivity& c = L.conn;
    EXPECT_LE(c.n_vertices, previous / 4 + 1);
    EXPECT_GE(c.n_vertices, 200);
    previous = c.n_vertices;
    EXPECT_EQ(c.n_vertices - c.n_edges + c.n_faces, -2);
    EXPECT_EQ(2 * c.n_edges, 3 * c.n_faces);
    for (int f = 0; f < c.n_faces; ++f) {
      const auto& fe = c.face_edges[f];
      const double a = L.length[fe[0]], b = L.length[fe[1]], d = L.length[fe[2]];
      EXPECT_TRUE(a < b + d && b < a + d && d < a + b) << "face " << f;
    }
    for (int e = 0; e < c.n_edges; ++e) EXPECT_NE(c.edge_faces[e][0], c.edge_faces[e][1]);
    // F(0) and every loop's counts: valid, whole numbers; each loop's class-test measure (the
    // shortest closed edge path crossing it an odd number of times) is its weight on F(0), as on
    // the fine mesh, and 1 on its own counts.
    for (size_t i = 0; i < L.functions.size(); ++i) {
      EXPECT_EQ(classify(c, L.functions[i], 1e-9).invalid_faces, 0) << "function " << i;
      if (i == 0) continue;
      for (double x : L.functions[i]) EXPECT_EQ(x, std::round(x));
      std::vector<int> odd;
      for (int e = 0; e < c.n_edges; ++e)
        if (std::llround(L.functions[i][e]) % 2 != 0) odd.push_back(e);
      EXPECT_NEAR(odd_path_measure(c, L.functions[0], odd), s.init.loops[i - 1].weight, 1e-12) << "loop " << i;
      EXPECT_NEAR(odd_path_measure(c, L.functions[i], odd), 1.0, 1e-12) << "loop " << i;
    }
    // F(0) is the weighted sum of the loops' counts, as on the fine mesh.
    for (int e = 0; e < c.n_edges; ++e)
      EXPECT_NEAR(L.functions[0][e], L.functions[1][e] + 1.5 * L.functions[2][e], 1e-12);
  }
  // The first level leaves no vertex beside a loop behind for lack of a rule: at most a few
  // percent of removals are refused by it.
  EXPECT_LT(cz.kept_by_class, s.c.n_vertices / 20);
}

TEST(Coarsening, AVertexACurveCirclesIsKept) {
  // The curve around one vertex v crosses each of its spokes once.  Removing v would leave a
  // curve around nothing (another class); the removal rule keeps it, and every level still
  // carries the curve exactly: 1 on v's spokes, 0 elsewhere.
  const TriMesh mesh = generate_surface({1, 24});
  const Connectivity c = build_connectivity(mesh);
  const int v = 37;
  std::vector<double> around(c.n_edges, 0.0);
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) around[c.star_spoke[k]] = 1.0;
  const Coarsening cz = coarsen_intrinsic(c, edge_lengths(mesh, c), {around});
  ASSERT_FALSE(cz.levels.empty());
  EXPECT_GT(cz.kept_by_class, 0);
  for (const CoarseLevel& L : cz.levels) {
    const auto it = std::find(L.vertex_id.begin(), L.vertex_id.end(), v);
    ASSERT_NE(it, L.vertex_id.end());
    const int cv = static_cast<int>(it - L.vertex_id.begin());
    std::vector<double> expect(L.conn.n_edges, 0.0);
    for (int k = L.conn.star_begin[cv]; k < L.conn.star_begin[cv + 1]; ++k) expect[L.conn.star_spoke[k]] = 1.0;
    for (int e = 0; e < L.conn.n_edges; ++e) EXPECT_EQ(L.functions[0][e], expect[e]) << "edge " << e;
  }
}

TEST(Coarsening, OnATorusTheStartAndTheRoundTripGiveTheLinearSolve) {
  // A torus has one harmonic foliation per class and no zeros: the linear solve of the
  // meridian's class (an independent Eigen solve).  make_torus(99, 41) is no 1-to-4 split, so
  // the pipeline's start comes from the intrinsic coarsening, and must end there; so must the
  // run from that foliation itself carried down the coarsening (with F(0), the removal rule
  // holding for both) and prolonged back up, which checks restriction and prolongation alone.
  const int nu = 99, nv = 41;
  const auto L = test::load_tri_mesh(make_torus(nu, nv));
  const double w = 1.3;
  FoliateOptions o;
  o.diffusion.tolerance = 1e-10;
  const FoliateResult r = foliate(L.mesh, L.report, {test::torus_meridian(nu, nv, 0, w)}, o);
  EXPECT_EQ(r.coarse_levels, 2);
  ASSERT_TRUE(r.diffusion.converged);
  ASSERT_TRUE(!r.intrinsic || r.working.flips.empty());
  EXPECT_TRUE(r.singularities.poles.empty());
  EXPECT_TRUE(r.singularities.zeros.empty());
  const std::vector<double> lin = test::linear_torus_foliation(r.conn, r.alpha, nu, nv, w);
  const auto max_diff = [&](const std::vector<double>& a) {
    double d = 0.0;
    for (size_t e = 0; e < a.size(); ++e) d = std::max(d, std::abs(a[e] - lin[e]) / w);
    return d;
  };
  EXPECT_LT(max_diff(r.diffusion.values), 1e-6);
  EXPECT_NEAR(r.diffusion.energy, dirichlet_energy(r.alpha, lin), 1e-9 * r.diffusion.energy);

  // The round trip of the linear solve.
  std::vector<double> count(r.conn.n_edges, 0.0);
  for (int e : r.loops[0].rungs) count[e] += 1.0;
  const Coarsening cz = coarsen_intrinsic(r.conn, edge_lengths(L.mesh, r.conn), {r.initial, count, lin});
  ASSERT_EQ(cz.levels.size(), 2u);
  const double tau = 1e-10 * w;
  std::vector<double> F = cz.levels.back().functions.back();
  for (int k = 1; k >= 0; --k) {
    EXPECT_EQ(classify(cz.levels[k].conn, cz.levels[k].functions.back(), tau).invalid_faces, 0);
    F = prolong_intrinsic(cz, k, F, tau);
    EXPECT_EQ(classify(k > 0 ? cz.levels[k - 1].conn : r.conn, F, tau).invalid_faces, 0) << "level " << k - 1;
  }
  DiffusionOptions d = o.diffusion;
  d.class_reference = r.initial;
  d.loop_odd_edges = r.loop_odd_edges;
  const DiffusionResult back = diffuse(r.conn, r.alpha, F, w, d);
  ASSERT_TRUE(back.converged);
  EXPECT_TRUE(classify(r.conn, back.values, tau).poles.empty());
  EXPECT_LT(max_diff(back.values), 1e-6);
  EXPECT_NEAR(back.energy, dirichlet_energy(r.alpha, lin), 1e-9 * back.energy);
}

TEST(Coarsening, StartFromTheCoarseLevelsReachesTheSameHarmonicFoliation) {
  // Not a subdivision mesh: the start comes from the intrinsic coarsening (two levels).
  const Case s = setup(generate_surface({2, 40}), 2);
  std::vector<Loop> loops;
  for (const auto& L : s.init.loops) loops.push_back({L.vertices, L.weight});
  FoliateOptions off, on;
  off.diffusion.tolerance = on.diffusion.tolerance = 1e-10;
  off.coarse_to_fine = false;
  const FoliateResult a = foliate(s.L.mesh, s.L.report, loops, off);
  const FoliateResult b = foliate(s.L.mesh, s.L.report, loops, on);
  EXPECT_EQ(a.coarse_levels, 0);
  EXPECT_GE(b.coarse_levels, 2);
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
  double diff = 0.0;
  for (size_t e = 0; e < a.diffusion.values.size(); ++e)
    diff = std::max(diff, std::abs(a.diffusion.values[e] - b.diffusion.values[e]) / 1.5);
  EXPECT_LT(diff, 1e-6);
  EXPECT_LT(b.diffusion.solves, a.diffusion.solves);
  EXPECT_EQ(b.diffusion.pole_repairs, 0);  // never from a coarse start
  // subdivision only: this mesh is no split, so no coarse start.
  FoliateOptions sub = on;
  sub.coarse_intrinsic = false;
  sub.diffusion.tolerance = 1e-6;
  EXPECT_EQ(foliate(s.L.mesh, s.L.report, loops, sub).coarse_levels, 0);
}

TEST(Coarsening, ProlongedRandomFoliationsAreValid) {
  // Random valid foliations on the coarsest level (distances between random points: generic
  // values, many zero faces): every face of every finer level is valid after prolongation, the
  // insertion formula in zero faces and closed ones and the flip undo alike.
  const Case s = setup(generate_surface({3, 24}), 3);
  const Coarsening cz = coarsen_intrinsic(s.c, edge_lengths(s.L.mesh, s.c), s.functions);
  ASSERT_GE(cz.levels.size(), 1u);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const int K = static_cast<int>(cz.levels.size());
    std::vector<double> F = test::random_metric_foliation(cz.levels[K - 1].conn, rng);
    int zero_faces = 0;
    for (const auto& z : classify(cz.levels[K - 1].conn, F, 1e-12).zeros) zero_faces += z.is_face ? 1 : 0;
    EXPECT_GT(zero_faces, 0);
    for (int k = K - 1; k >= 0; --k) {
      F = prolong_intrinsic(cz, k, F, 1e-12);
      const Connectivity& c = k > 0 ? cz.levels[k - 1].conn : s.c;
      EXPECT_EQ(classify(c, F, 1e-9).invalid_faces, 0) << "trial " << trial << ", level " << k - 1;
    }
  }
}

TEST(Coarsening, AStartThatEndsWithAPoleIsRedoneFromF0) {
  // Genus 4, its automatic handle loops, the first coarsening alone: a coarse level leaves a pole
  // stuck, the fine run from the start cannot lead it away without the pole repair (which a
  // coarse start never makes: docs/algorithm-notes.md Sec. 14) or the escape (off here; it takes
  // this pole away: PoleEscape tests), so it is redone from F(0) and ends exactly where F(0)
  // does.
  const auto L = test::load_tri_mesh(generate_surface({4, 30}));
  const auto loops = automatic_loops(L.mesh, build_connectivity(L.mesh), 4, {});
  FoliateOptions on, off;
  on.coarse_attempts = 1;
  on.escape_start_poles = false;
  off.coarse_to_fine = false;
  const FoliateResult a = foliate(L.mesh, L.report, loops, on);
  const FoliateResult b = foliate(L.mesh, L.report, loops, off);
  ASSERT_TRUE(a.coarse_redone) << "the start no longer ends with a pole here: the test needs another case";
  EXPECT_FALSE(b.coarse_redone);
  EXPECT_EQ(a.warnings, b.warnings);  // a redone start is no warning: the result is F(0)'s
  EXPECT_EQ(a.coarse_levels, 0);
  EXPECT_EQ(a.diffusion.values, b.diffusion.values);
  EXPECT_EQ(a.diffusion.energy, b.diffusion.energy);
}

// The same case with the other coarsenings tried (FoliateOptions::coarse_attempts, default;
// the escape off): the second one's start finishes pole-free, at F(0)'s energy, with the zeros
// of total index 4 - 4g and every loop's class-test measure still its weight.
TEST(Coarsening, AnotherCoarseningFinishesWhereTheFirstEndsWithAPole) {
  const auto L = test::load_tri_mesh(generate_surface({4, 30}));
  const auto loops = automatic_loops(L.mesh, build_connectivity(L.mesh), 4, {});
  FoliateOptions on, off;
  on.escape_start_poles = false;
  off.coarse_to_fine = false;
  const FoliateResult a = foliate(L.mesh, L.report, loops, on);
  const FoliateResult b = foliate(L.mesh, L.report, loops, off);
  ASSERT_GE(a.coarse_attempts, 2) << "the first start no longer ends with a pole here: the test needs another case";
  ASSERT_FALSE(a.coarse_redone) << "no coarsening gave a start that finishes: the test needs another case";
  EXPECT_GT(a.coarse_levels, 0);
  EXPECT_EQ(b.coarse_attempts, 0);
  const Classification& s = a.intrinsic ? a.working_singularities : a.singularities;
  EXPECT_TRUE(s.poles.empty());
  EXPECT_EQ(s.invalid_faces, 0);
  int sum = 0;
  for (const auto& z : s.zeros) sum += z.index;
  EXPECT_EQ(sum, 4 - 4 * 4);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-9 * b.diffusion.energy);
  const Connectivity c = build_connectivity(L.mesh);
  for (const auto& loop : a.loops)
    EXPECT_GE(odd_path_measure(c, a.diffusion.values, loop.rungs), loop.weight - 1e-7);

  // With two threads the next start is computed on the second one, beside the run from the one
  // before; on one (HQD_THREADS=1) after it: the same starts, so the same run, bit for bit.  The
  // caller's callback is only ever called from the caller's thread.
  const char* was = std::getenv("HQD_THREADS");
  const std::string saved = was ? was : "";
  auto with_threads = [&](const char* n, const FoliateOptions& o) {
    setenv("HQD_THREADS", n, 1);
    FoliateResult x = foliate(L.mesh, L.report, loops, o);
    if (was) setenv("HQD_THREADS", saved.c_str(), 1);
    else unsetenv("HQD_THREADS");
    return x;
  };
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> calls{0}, elsewhere{0};
  std::mutex m;
  std::vector<std::string> stages;  // the runs on the working mesh report stage1..3, the coarse ones "coarse"
  FoliateOptions watched = on;
  watched.diffusion.progress = [&](const Progress& p) {
    ++calls;
    if (std::this_thread::get_id() != caller) ++elsewhere;
    std::lock_guard<std::mutex> lock(m);
    if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
    return true;
  };
  const FoliateResult two = with_threads("2", watched);
  const FoliateResult one = with_threads("1", on);
  EXPECT_GT(calls.load(), 0);
  EXPECT_EQ(elsewhere.load(), 0);
  // A run from a start that keeps a pole through stage 2 is given up there: no stage-3 round
  // before the last run (the one that finishes) begins.  (Here the runs before it report
  // nothing at all: their stages 1 and 2 run only around the start's poles.)
  const auto last_run = std::find(stages.rbegin(), stages.rend(), "stage1");
  ASSERT_NE(last_run, stages.rend());
  const std::vector<std::string> before(stages.begin(), last_run.base() - 1);
  EXPECT_EQ(std::count(before.begin(), before.end(), "stage3"), 0) << "a failed run went on into stage 3";
  EXPECT_EQ(two.coarse_attempts, a.coarse_attempts);
  EXPECT_EQ(one.coarse_attempts, a.coarse_attempts);
  EXPECT_EQ(one.coarse_levels, two.coarse_levels);
  EXPECT_TRUE(one.diffusion.values == two.diffusion.values);
  EXPECT_TRUE(a.diffusion.values == two.diffusion.values);

  // Cancelled from the caller's callback at the first stage-1 report (in the last run from a
  // start, the first that reports), while the start after it is computed on the second thread:
  // the call throws Cancelled, and returns (the second thread is stopped and joined first).
  FoliateOptions cancel = on;
  cancel.diffusion.progress = [](const Progress& p) { return p.stage != "stage1"; };
  EXPECT_THROW(with_threads("2", cancel), Cancelled);
}

// Genus 5, its automatic handle loops: the finest coarse level's run from the level below keeps
// more poles than a start may pass on, and the level is run again from its own F(0) instead of
// being dropped (which left the input mesh with no start: the run from F(0) there made 20
// solves against 5).  The run from that start is pole-free, converged, with zeros of index
// 4 - 4g, every loop's class-test measure at least its weight, and the energy of the run from
// F(0) to 1e-6 (a neighbouring combinatorial minimum, 2e-7 above it: docs/benchmarks.md).
TEST(Coarsening, ACoarseLevelWhoseStartFailsRunsFromItsOwnF0) {
  const auto L = test::load_tri_mesh(generate_surface({5, 40}));
  const Connectivity c = build_connectivity(L.mesh);
  const auto loops = automatic_loops(L.mesh, c, 5, {});
  FoliateOptions off;
  off.coarse_to_fine = false;
  const FoliateResult a = foliate(L.mesh, L.report, loops, {});
  const FoliateResult b = foliate(L.mesh, L.report, loops, off);
  ASSERT_GE(a.coarse_attempts, 1) << "no coarse start was made";
  ASSERT_FALSE(a.coarse_redone);
  // The finest of its three coarse levels is the one run again: the start carries that level
  // alone.  Three would mean its run from the start passed: the test then needs another case.
  EXPECT_EQ(a.coarse_levels, 1);
  EXPECT_TRUE(a.diffusion.converged);
  const Classification& s = a.intrinsic ? a.working_singularities : a.singularities;
  EXPECT_TRUE(s.poles.empty());
  EXPECT_EQ(s.invalid_faces, 0);
  int sum = 0;
  for (const auto& z : s.zeros) sum += z.index;
  EXPECT_EQ(sum, 4 - 4 * 5);
  for (const auto& loop : a.loops)
    EXPECT_GE(odd_path_measure(c, a.diffusion.values, loop.rungs), loop.weight - 1e-7);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-6 * b.diffusion.energy);
  EXPECT_LT(a.diffusion.solves, b.diffusion.solves);
}

TEST(Coarsening, RefusesMismatchedSizes) {
  const TriMesh mesh = generate_surface({1, 8});
  const Connectivity c = build_connectivity(mesh);
  EXPECT_NE(test::error_of([&] { coarsen_intrinsic(c, std::vector<double>(3, 1.0), {}); }).find("lengths"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              coarsen_intrinsic(c, edge_lengths(mesh, c), {std::vector<double>(2, 0.0)});
            }).find("function"),
            std::string::npos);
  // Too small to coarsen: no level.
  EXPECT_TRUE(coarsen_intrinsic(c, edge_lengths(mesh, c), {}).levels.empty());
}

// Automatic admissible loops: handles and tunnels (g loops, jointly non-separating) and pants
// (3g - 3 loops cutting the surface into 2g - 2 pairs of pants; 1 loop at genus 1); admissible,
// deterministic; the three-step diffusion from them is pole-free with zeros of index 4 - 4g.
#include "support.h"

#include "hqd/generate.h"
#include "hqd/parameterize.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

using namespace hqd;

namespace {

int expected_count(AutoLoopMode mode, int g) {
  return mode == AutoLoopMode::Pants && g >= 2 ? 3 * g - 3 : (mode == AutoLoopMode::Pants ? 1 : g);
}

void check_system(const LoadedMesh& m, AutoLoopMode mode, bool diffuse, const std::string& name) {
  const auto c = build_connectivity(m.mesh);
  const int g = m.report.genus;
  AutoLoopOptions o;
  o.mode = mode;
  const auto loops = automatic_loops(m.mesh, c, g, o);
  ASSERT_EQ(static_cast<int>(loops.size()), expected_count(mode, g)) << name;
  EXPECT_NO_THROW(initial_foliation(c, g, loops)) << name;
  const auto pieces = cut_pieces(c, loops);
  if (mode == AutoLoopMode::Pants && g >= 2) {
    EXPECT_EQ(static_cast<int>(pieces.size()), 2 * g - 2) << name;
    for (const auto& p : pieces) {
      EXPECT_EQ(p.genus, 0) << name << ": every piece is a pair of pants";
      EXPECT_EQ(p.boundaries.size(), 3u) << name << ": every piece is a pair of pants";
    }
  } else {
    EXPECT_EQ(pieces.size(), 1u) << name << ": the loops together must not separate";
  }
  const auto again = automatic_loops(m.mesh, c, g, o);
  ASSERT_EQ(again.size(), loops.size());
  for (size_t i = 0; i < loops.size(); ++i) EXPECT_EQ(again[i].vertices, loops[i].vertices) << name;
  if (!diffuse) return;
  FoliateOptions fo;
  fo.diffusion.tolerance = 1e-5;
  const auto r = foliate(m.mesh, m.report, loops, fo);
  int zero_index = 0;
  for (const auto& z : r.singularities.zeros) zero_index += z.index;
  EXPECT_TRUE(r.singularities.poles.empty()) << name << ": " << r.singularities.poles.size() << " poles";
  EXPECT_EQ(zero_index, 4 - 4 * g) << name;
  EXPECT_TRUE(r.diffusion.converged) << name;
}

}  // namespace

TEST(AutoLoops, ModeNames) {
  for (AutoLoopMode mode : {AutoLoopMode::Handles, AutoLoopMode::Tunnels, AutoLoopMode::Pants})
    EXPECT_EQ(parse_auto_loop_mode(auto_loop_mode_name(mode)), mode);
  EXPECT_STREQ(auto_loop_mode_name(AutoLoopMode::Pants), "pants");
  const auto message = test::error_of([] { parse_auto_loop_mode("pant"); });
  EXPECT_NE(message.find("pants"), std::string::npos) << message;
  EXPECT_NE(message.find("'pant'"), std::string::npos) << message;
}

TEST(AutoLoops, ProceduralGenusOneToSix) {
  for (int g = 1; g <= 6; ++g) {
    const auto m = test::load_tri_mesh(generate_surface({g, 8}));
    check_system(m, AutoLoopMode::Handles, true, "procedural g" + std::to_string(g) + " handles");
    check_system(m, AutoLoopMode::Tunnels, true, "procedural g" + std::to_string(g) + " tunnels");
  }
  const auto torus = test::load_tri_mesh(make_torus(24, 10));
  const auto c = build_connectivity(torus.mesh);
  // On a torus of radii 1 and 0.4 the handle loop is a meridian (10 edges around the tube) and
  // the tunnel loop goes around the hole (24 edges).
  EXPECT_EQ(automatic_loops(torus.mesh, c, 1, {AutoLoopMode::Handles}).front().vertices.size(), 10u);
  EXPECT_EQ(automatic_loops(torus.mesh, c, 1, {AutoLoopMode::Tunnels}).front().vertices.size(), 24u);
}

// The candidate families of the roots are found on worker threads (one list per root, joined
// in the roots' order): the same loops on 1, 2 or 5 threads, and run after run.
TEST(AutoLoops, SameLoopsOnAnyNumberOfThreads) {
  const auto m = test::load_tri_mesh(generate_surface({3, 16}));
  const auto c = build_connectivity(m.mesh);
  struct RestoreThreads {  // HQD_THREADS as it was, however the test ends
    const char* was = std::getenv("HQD_THREADS");
    const std::string saved = was ? was : "";
    ~RestoreThreads() {
      if (was) setenv("HQD_THREADS", saved.c_str(), 1);
      else unsetenv("HQD_THREADS");
    }
  } restore;
  for (AutoLoopMode mode : {AutoLoopMode::Handles, AutoLoopMode::Tunnels, AutoLoopMode::Pants}) {
    auto loops_on = [&](const char* n) {
      setenv("HQD_THREADS", n, 1);
      std::vector<std::vector<int>> got;
      for (const Loop& L : automatic_loops(m.mesh, c, 3, {mode})) got.push_back(L.vertices);
      return got;
    };
    const auto one = loops_on("1");
    ASSERT_EQ(one.size(), mode == AutoLoopMode::Pants ? 6u : 3u) << auto_loop_mode_name(mode);
    for (const char* n : {"2", "5", "2"})
      EXPECT_EQ(loops_on(n), one) << auto_loop_mode_name(mode) << " on " << n << " threads";
  }
  // Up to 16 roots the sampling's trees are kept for the generators, beyond that each is
  // computed again: the roots are picked one after another, so 17 roots are the 16 and one more,
  // and their generators the 16 roots' followed by the last one's.
  setenv("HQD_THREADS", "2", 1);
  const auto sixteen = candidate_loops(m.mesh, c, {16});
  const auto seventeen = candidate_loops(m.mesh, c, {17});
  ASSERT_GT(seventeen.size(), sixteen.size());
  EXPECT_TRUE(std::equal(sixteen.begin(), sixteen.end(), seventeen.begin()));
}

// The pretzel of generate_surface is a row of g fused rings: tubes meeting at 2g - 2 trivalent
// junctions, so its natural pants are the 3g - 3 tube meridians (about 2 pi 0.38 = 2.4 long
// around a ring, a little more around the bars where two rings fuse).  Resolutions 6 to 12 (7 to
// 13 edges around a tube); at 4 some piece gets too crowded (5 edges around) for g = 5 and 8.
TEST(AutoLoops, PantsProcedural) {
  for (int g = 1; g <= 6; ++g) {
    const auto m = test::load_tri_mesh(generate_surface({g, 8}));
    const std::string name = "procedural g" + std::to_string(g) + " pants";
    check_system(m, AutoLoopMode::Pants, true, name);
    const auto c = build_connectivity(m.mesh);
    const auto handles = automatic_loops(m.mesh, c, g, {AutoLoopMode::Handles});
    const auto pants = automatic_loops(m.mesh, c, g, {AutoLoopMode::Pants});
    for (int i = 0; i < g; ++i) EXPECT_EQ(pants[i].vertices, handles[i].vertices) << name << ": handles come first";
    for (const auto& L : pants) {
      const double length = loop_length(m.mesh, L.vertices);
      EXPECT_GT(length, 2.0) << name;
      EXPECT_LT(length, 3.6) << name << ": a tube meridian";
    }
  }
  for (int g : {2, 4, 7})
    for (int res : {6, 12}) {
      const auto m = test::load_tri_mesh(generate_surface({g, res}));
      check_system(m, AutoLoopMode::Pants, false, "procedural g" + std::to_string(g) + " res " + std::to_string(res));
    }
  // Genus 1: the handle loop (the torus meridian).
  const auto torus = test::load_tri_mesh(make_torus(24, 10));
  const auto c = build_connectivity(torus.mesh);
  const auto loops = automatic_loops(torus.mesh, c, 1, {AutoLoopMode::Pants});
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops.front().vertices.size(), 10u);
}

// Every closed genus >= 1 shared mesh: the systems exist and are admissible; the diffusion runs
// here on the meshes up to 10k vertices, on the larger ones in LargeSharedMeshesDiffuse
// (3holes_15k's handles in test_pole_repair).  wheel_28k (genus 11, slivers down to 0.07 degrees, a coarse
// hub whose shortest handles crowd) gets its tunnels from spaced handles.
TEST(AutoLoops, SharedMeshes) {
  struct Case {
    const char* file;
    bool handles, tunnels, diffuse;
  };
  const Case cases[] = {
      {"trefoil_knot_1k.off", true, true, true}, {"bob_5k.off", true, true, true},
      {"kitten_10k.off", true, true, true},      {"rocker_arm_10k.obj", true, true, true},
      {"kitten_53k.obj", true, true, false},     {"eight_5k.off", true, true, true},
      {"sculpt_6k.off", true, true, true},       {"3holes_4k.off", true, true, true},
      {"3holes_15k.off", true, true, false},     {"genus3_7k.off", true, true, true},
      {"fertility_4k.off", true, true, true},    {"deckel_5k.off", true, true, true},
      {"fertility_23k.off", true, true, false},  {"botijo_41k.off", true, true, false},
      {"seahorse_50k.off", true, true, false},   {"wheel_28k.off", true, true, false},
  };
  int found = 0;
  for (const auto& k : cases) {
    const auto path = test::shared_mesh(k.file);
    if (!path) continue;
    ++found;
    const auto m = load_mesh(*path);
    if (k.handles) check_system(m, AutoLoopMode::Handles, k.diffuse, std::string(k.file) + " handles");
    if (k.tunnels) check_system(m, AutoLoopMode::Tunnels, k.diffuse, std::string(k.file) + " tunnels");
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

// The diffusion from the automatic loops on the shared meshes of 20k to 55k vertices where it
// finishes: pole-free, zeros of index 4 - 4g, every mode (about 50 s in all at tolerance 1e-5).
// seahorse_50k and wheel_28k are not here: their slivers (down to 0.0013 and 0.065 degrees) leave
// poles that neither the rounds nor the pole repair remove at weight 1 (docs/algorithm-notes.md
// Sec. 3); wheel_28k's handles end pole-free through the pole relief (WheelHandlesArePoleFree...).
TEST(AutoLoops, LargeSharedMeshesDiffuse) {
  struct Case {
    const char* file;
    bool pants;
  };
  const Case cases[] = {{"fertility_23k.off", true}, {"botijo_41k.off", true}, {"kitten_53k.obj", false}};
  int found = 0;
  for (const auto& k : cases) {
    const auto path = test::shared_mesh(k.file);
    if (!path) continue;
    ++found;
    const auto m = load_mesh(*path);
    check_system(m, AutoLoopMode::Handles, true, std::string(k.file) + " handles");
    check_system(m, AutoLoopMode::Tunnels, true, std::string(k.file) + " tunnels");
    if (k.pants) check_system(m, AutoLoopMode::Pants, true, std::string(k.file) + " pants");
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

// The pole relief's contract (pipeline.h), on runs that end converged with vertex poles: the GTP
// baseline's on the procedural genus-2 surface (as in NaturalCoords.PolesBecomeConePointsOfAnglePi).
// The loops lowered are exactly those nearest a pole (hop distance, ties to the lower index), each
// by the factor once; a pole-free rerun is returned with the new weights and a warning first;
// otherwise the first run itself, the loops as given.  Rounds 0 is foliate().  (Here the one
// such configuration's rerun keeps a pole, so the refusal is what runs; the kept rerun is
// wheel_28k's, below.)
TEST(AutoLoops, PoleReliefLowersTheLoopsNearestThePolesAndKeepsOnlyAPoleFreeRerun) {
  FoliateOptions fo;
  fo.diffusion.method = DiffusionMethod::Gtp;
  fo.diffusion.tolerance = 1e-6;
  fo.triangulation = Triangulation::Clamp;
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const Connectivity c = build_connectivity(L.mesh);
  int cases = 0;
  // Hop distance from v to every vertex.
  auto hops = [&](int v) {
    std::vector<int> d(c.n_vertices, -1), queue{v};
    d[v] = 0;
    for (size_t k = 0; k < queue.size(); ++k)
      for (int j = c.star_begin[queue[k]]; j < c.star_begin[queue[k] + 1]; ++j)
        if (d[c.star_nbr[j]] < 0) d[c.star_nbr[j]] = d[queue[k]] + 1, queue.push_back(c.star_nbr[j]);
    return d;
  };
  for (const auto& loops : test::loop_configurations(L.mesh, c, 2, 12, 7)) {
    const FoliateResult plain = foliate(L.mesh, L.report, loops, fo);
    if (plain.singularities.poles.empty() || !poles_can_be_cones(plain)) continue;
    ++cases;
    std::vector<char> nearest(loops.size(), 0);
    for (const auto& p : plain.singularities.poles) {
      const auto d = hops(p.id);
      int best = -1, best_d = 0;
      for (size_t i = 0; i < loops.size(); ++i)
        for (int v : loops[i].vertices)
          if (best < 0 || d[v] < best_d) best = static_cast<int>(i), best_d = d[v];
      nearest[best] = 1;
    }
    std::vector<Loop> relieved = loops;
    // With a progress callback (which changes no result: the kept branch compares with `plain`),
    // the first run's stages come first, then the rerun's, named "rerun " + the stage.
    std::vector<std::string> stages;
    FoliateOptions fp = fo;
    fp.diffusion.progress = [&stages](const Progress& p) {
      stages.push_back(p.stage);
      return true;
    };
    const FoliateResult r = foliate_with_pole_relief(L.mesh, L.report, relieved, fp, PoleRelief{1, 0.25});
    const auto first_rerun = std::find_if(stages.begin(), stages.end(), [](const std::string& s) { return s.rfind("rerun ", 0) == 0; });
    EXPECT_NE(first_rerun, stages.begin());
    ASSERT_NE(first_rerun, stages.end());
    for (auto it = first_rerun; it != stages.end(); ++it) EXPECT_EQ(it->rfind("rerun ", 0), 0u) << *it;
    ASSERT_EQ(relieved.size(), loops.size());
    ASSERT_FALSE(r.warnings.empty());
    for (size_t i = 0; i < loops.size(); ++i)  // the warning names the loops lowered, and only those
      EXPECT_EQ(r.warnings.front().find("loop " + std::to_string(i) + " (") != std::string::npos, nearest[i] != 0)
          << "loop " << i << ": " << r.warnings.front();
    if (r.singularities.poles.empty()) {
      for (size_t i = 0; i < loops.size(); ++i)
        EXPECT_DOUBLE_EQ(relieved[i].weight, loops[i].weight * (nearest[i] ? 0.25 : 1.0)) << "loop " << i;
      EXPECT_NE(r.warnings.front().find("the foliation is pole-free"), std::string::npos) << r.warnings.front();
      for (size_t i = 0; i < loops.size(); ++i) EXPECT_DOUBLE_EQ(r.loops[i].weight, relieved[i].weight);
    } else {
      for (size_t i = 0; i < loops.size(); ++i) EXPECT_EQ(relieved[i].weight, loops[i].weight);
      EXPECT_NE(r.warnings.front().find("the run at the loops' own weights is kept"), std::string::npos)
          << r.warnings.front();
      EXPECT_EQ(r.diffusion.values, plain.diffusion.values);
    }
    std::vector<Loop> off = loops;
    const FoliateResult none = foliate_with_pole_relief(L.mesh, L.report, off, fo, PoleRelief{0, 0.25});
    EXPECT_EQ(none.diffusion.values, plain.diffusion.values);
    EXPECT_EQ(none.warnings, plain.warnings);
  }
  ASSERT_GE(cases, 1) << "no configuration left a converged run with vertex poles";
}

// wheel_28k's automatic handles at weight 1 converge with 2 vertex poles beside loop 10 (the rim
// band's; docs/algorithm-notes.md Sec. 3).  The pole relief (pipeline.h) gives that loop a
// quarter of its weight and runs again: pole-free, converged, zeros of index -40, and the loops
// returned carry the weights used.  (About 45 s alone: two runs of the diffusion.)
TEST(AutoLoops, WheelHandlesArePoleFreeWithThePoleRelief) {
  const auto path = test::shared_mesh("wheel_28k.off");
  if (!path) GTEST_SKIP() << "shared meshes not present";
  const auto m = load_mesh(*path);
  const ParameterizeResult r = parameterize(m.mesh, m.report, {});
  ASSERT_TRUE(r.automatic_loops);
  ASSERT_EQ(r.loops.size(), 11u);
  for (size_t i = 0; i < r.loops.size(); ++i) EXPECT_DOUBLE_EQ(r.loops[i].weight, i == 10 ? 0.25 : 1.0) << "loop " << i;
  const FoliateResult& f = r.foliation;
  const auto& s = f.intrinsic && !f.working.flips.empty() ? f.working_singularities : f.singularities;
  EXPECT_TRUE(f.diffusion.converged);
  EXPECT_TRUE(s.poles.empty()) << s.poles.size() << " poles";
  EXPECT_EQ(s.index_sum, -40);
  for (const auto& z : s.zeros) EXPECT_LT(z.index, 0);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("loop 10 (1 -> 0.25)"), std::string::npos) << r.warnings.front();
  // The loops reported are the ones used: the run from them is this run.
  ASSERT_EQ(f.loops.size(), 11u);
  EXPECT_DOUBLE_EQ(f.loops[10].weight, 0.25);
  for (const auto& face : r.coords.corner_uv)
    for (const auto& uv : face) ASSERT_TRUE(std::isfinite(uv[0]) && std::isfinite(uv[1]));
}

// Pants on every closed genus >= 1 shared mesh (3g - 3 loops, 2g - 2 pairs of pants); the
// diffusion from them on the genus 2-4 meshes up to 15k vertices (3holes_15k: its pants end with
// 2 poles unless the pole repair of pole_repair.h collapses them).  At genus 1 pants are the
// handle loop (diffused in SharedMeshes).  Known gaps:
// seahorse_50k (18 of 21 loops) and wheel_28k (25 of 30, from spaced handles): their loops crowd
// (a cluster of three tiny handles; a coarse hub whose walls are one triangle row), so some
// piece keeps >= 3 boundaries whose rings touch, and no loop fits between them.
TEST(AutoLoops, PantsSharedMeshes) {
  struct Case {
    const char* file;
    bool diffuse;
  };
  const Case cases[] = {
      {"trefoil_knot_1k.off", false}, {"bob_5k.off", false},       {"kitten_10k.off", false},
      {"rocker_arm_10k.obj", false}, {"kitten_53k.obj", false},    {"eight_5k.off", true},
      {"sculpt_6k.off", true},       {"3holes_4k.off", true},      {"3holes_15k.off", true},
      {"genus3_7k.off", true},       {"fertility_4k.off", true},   {"deckel_5k.off", true},
      {"fertility_23k.off", false},  {"botijo_41k.off", false},
  };
  int found = 0;
  for (const auto& k : cases) {
    const auto path = test::shared_mesh(k.file);
    if (!path) continue;
    ++found;
    check_system(load_mesh(*path), AutoLoopMode::Pants, k.diffuse, std::string(k.file) + " pants");
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

// seahorse_50k (genus 8) and wheel_28k (genus 11) pack their loops so tightly (a cluster of three
// tiny handles, loops of 3 to 8 vertices, all within one edge ring of 51 vertices; a hub and
// spokes meshed with one triangle row per wall and a back face of 588 triangles) that the
// splitting search is left with a piece whose boundaries are glued: no loop fits between them.
// Until that is solved the search must either return a full admissible pants system or fail
// with one line that says how far it got (no fewer loops than now: 18 of 21) and names the
// crowded loops.  wheel_28k's failure is pinned in StuckPantsGiveTheLoopsFound.
TEST(AutoLoops, PantsCrowdedSharedMeshes) {
  int found = 0;
  for (const char* file : {"seahorse_50k.off"}) {
    const auto path = test::shared_mesh(file);
    if (!path) continue;
    ++found;
    const auto m = load_mesh(*path);
    const auto c = build_connectivity(m.mesh);
    const int g = m.report.genus;
    try {
      const auto loops = automatic_loops(m.mesh, c, g, {AutoLoopMode::Pants});
      EXPECT_EQ(static_cast<int>(loops.size()), 3 * g - 3) << file;
      EXPECT_NO_THROW(initial_foliation(c, g, loops)) << file;
      EXPECT_EQ(static_cast<int>(cut_pieces(c, loops).size()), 2 * g - 2) << file;
    } catch (const TopologyError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("pants loops: no splitting loop fits between loops "), std::string::npos) << message;
      EXPECT_NE(message.find("lie too close together"), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      int k = 0, of = 0;
      ASSERT_EQ(std::sscanf(message.c_str(), "found only %d of %d pants loops", &k, &of), 2) << message;
      EXPECT_EQ(of, 3 * g - 3) << message;
      EXPECT_GE(k, 18) << file << ": the search found fewer loops than it did";
    }
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

// The requirement for the two crowded meshes (issue 5): pants with 3g - 3 loops on both, and g
// tunnel loops on wheel_28k (met; also in SharedMeshes).  The pants are not met yet (see
// PantsCrowdedSharedMeshes); run with --gtest_also_run_disabled_tests.  Loop systems only: a diffusion on these meshes takes
// minutes.
TEST(AutoLoops, DISABLED_CrowdedSharedMeshesComplete) {
  int found = 0;
  for (const char* file : {"seahorse_50k.off", "wheel_28k.off"}) {
    const auto path = test::shared_mesh(file);
    if (!path) continue;
    ++found;
    const auto m = load_mesh(*path);
    check_system(m, AutoLoopMode::Pants, false, std::string(file) + " pants");
    if (std::string(file) == "wheel_28k.off") check_system(m, AutoLoopMode::Tunnels, false, "wheel_28k.off tunnels");
  }
  if (found == 0) GTEST_SKIP() << "shared meshes not present";
}

// Where the pants search gets stuck (wheel_28k's coarse hub: 25 of 30), automatic_loops refuses
// and automatic_loops_or_fewer returns the loops found: an admissible system that still
// contains the g jointly non-separating handle loops, every piece planar, with the reason.  Where
// the search completes, both give the same loops and no shortfall.
TEST(AutoLoops, StuckPantsGiveTheLoopsFound) {
  AutoLoopOptions o;
  o.mode = AutoLoopMode::Pants;
  {
    const auto L = test::load_tri_mesh(generate_surface({3, 12}));
    const auto c = build_connectivity(L.mesh);
    const auto strict = automatic_loops(L.mesh, c, 3, o);
    const auto lenient = automatic_loops_or_fewer(L.mesh, c, 3, o);
    EXPECT_TRUE(lenient.shortfall.empty()) << lenient.shortfall;
    ASSERT_EQ(lenient.loops.size(), strict.size());
    for (size_t i = 0; i < strict.size(); ++i) EXPECT_EQ(lenient.loops[i].vertices, strict[i].vertices);
  }
  const auto path = test::shared_mesh("wheel_28k.off");
  if (!path) GTEST_SKIP() << "shared meshes not present";
  const auto m = load_mesh(*path);
  const auto c = build_connectivity(m.mesh);
  const int g = m.report.genus;
  try {
    automatic_loops(m.mesh, c, g, o);
    ADD_FAILURE() << "wheel_28k's pants search completes now: turn this test to another stuck mesh";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("give loops by hand"), std::string::npos) << e.what();
  }
  const auto found = automatic_loops_or_fewer(m.mesh, c, g, o);
  const int n = static_cast<int>(found.loops.size());
  EXPECT_GE(n, g);
  EXPECT_LT(n, 3 * g - 3);
  EXPECT_NE(found.shortfall.find("found only " + std::to_string(n) + " of " + std::to_string(3 * g - 3)), std::string::npos)
      << found.shortfall;
  EXPECT_NE(found.shortfall.find("continuing with those " + std::to_string(n)), std::string::npos) << found.shortfall;
  EXPECT_NO_THROW(initial_foliation(c, g, found.loops));
  std::vector<Loop> handles(found.loops.begin(), found.loops.begin() + g);
  EXPECT_EQ(cut_pieces(c, handles).size(), 1u) << "the first g loops are the handle loops";
  for (const auto& p : cut_pieces(c, found.loops)) EXPECT_EQ(p.genus, 0);
}

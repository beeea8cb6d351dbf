// Pole repair (pole_repair.h): a disk around a pole and a zero replaced by the harmonic
// extension of its boundary's u.  Checked on poles the GTP baseline leaves (every face stays
// valid, the energy falls by the reported amount, the index sum and the loop's transverse measure
// are kept) and on the dead-end-strip poles the three-step diffusion left on 3holes_15k.
#include "support.h"

#include "hqd/diffusion.h"
#include "hqd/fast_diffusion.h"
#include "hqd/foliation.h"
#include "hqd/generate.h"
#include "hqd/loops.h"
#include "hqd/pole_repair.h"

#include <algorithm>
#include <cmath>
#include <string>

using namespace hqd;

namespace {

int vertex_poles(const Classification& cl) {
  int n = 0;
  for (const auto& p : cl.poles) n += !p.is_face;
  return n;
}

int zero_index(const Classification& cl) {
  int sum = 0;
  for (const auto& z : cl.zeros) sum += z.index;
  return sum;
}

}  // namespace

// The GTP baseline (every move allowed) leaves poles on procedural genus-2 surfaces with one
// loop.  Unguarded, the repair keeps disks: each lowers the energy by exactly what it reports,
// keeps every face valid and the index sum 4 - 4g, and the poles go; but one of them lowers the
// loop's transverse measure (the class changed: no Whitehead-equivalent foliation goes below its
// value on F(0)).  With the class floors of pole_repair.h that disk is refused and the measure
// stays at the loop's weight.
TEST(PoleRepair, ClassFloorsRefuseTheDiskThatChangesTheClassOfAGtpPole) {
  int cases = 0, kept_unguarded = 0, lowered_unguarded = 0, poles_before = 0, poles_after = 0;
  for (int resolution : {8, 12, 16}) {
    const auto L = test::load_tri_mesh(generate_surface({2, resolution}));
    const Connectivity c = build_connectivity(L.mesh);
    std::vector<double> alpha = cotan_weights(L.mesh, c);
    for (double& a : alpha) a = std::max(a, 1e-3);
    for (const auto& loops : test::loop_configurations(L.mesh, c, 2, 6, 7)) {
      if (loops.size() != 1) continue;
      const InitialFoliation init = initial_foliation(c, 2, loops);
      DiffusionOptions o;
      o.method = DiffusionMethod::Gtp;
      o.tolerance = 1e-6;
      const DiffusionResult d = diffuse(c, alpha, init.values, loops[0].weight, o);
      const double tau = o.tight_tolerance * loops[0].weight;
      const Classification before = classify(c, d.values, tau);
      if (vertex_poles(before) == 0) continue;
      ++cases;
      const double w = loops[0].weight;
      const ClassFloors floors = class_floors(c, init.values, tau);
      ASSERT_EQ(floors.odd_edges.size(), 1u);
      EXPECT_NEAR(floors.floor[0], w, 1e-12);
      EXPECT_GE(odd_path_measure(c, d.values, init.loops[0].rungs), w - 1e-9);

      std::vector<double> unguarded = d.values;
      const PoleRepairResult u = repair_poles(c, alpha, unguarded, tau);
      const Classification after = classify(c, unguarded, tau);
      EXPECT_EQ(u.poles_before, vertex_poles(before));
      EXPECT_EQ(after.invalid_faces, 0);
      EXPECT_EQ(after.index_sum, 4 - 4 * 2);
      EXPECT_NEAR(dirichlet_energy(alpha, unguarded) - dirichlet_energy(alpha, d.values), u.energy_change,
                  1e-9 * dirichlet_energy(alpha, d.values));
      EXPECT_LE(u.energy_change, 0.0);
      EXPECT_LE(vertex_poles(after), vertex_poles(before));
      for (double x : unguarded) ASSERT_TRUE(std::isfinite(x) && x >= 0.0);
      kept_unguarded += u.repaired;
      poles_before += vertex_poles(before);
      poles_after += vertex_poles(after);
      lowered_unguarded += odd_path_measure(c, unguarded, init.loops[0].rungs) < w - 1e-7;

      std::vector<double> F = d.values;
      repair_poles(c, alpha, F, tau, {}, [&](const std::vector<double>& X) { return floors.holds(c, X, 1e-7 * w); });
      EXPECT_EQ(classify(c, F, tau).invalid_faces, 0);
      EXPECT_GE(odd_path_measure(c, F, init.loops[0].rungs), w - 1e-7) << "the guarded repair changed the class";
    }
  }
  ASSERT_GT(cases, 0) << "GTP left no pole on these surfaces: the test needs a new case";
  EXPECT_GT(kept_unguarded, 0);
  EXPECT_LT(poles_after, poles_before);
  EXPECT_GT(lowered_unguarded, 0) << "no case shows what the class floors are for: the test needs a new case";
}

// ClassFloors::holds on a subset of the loops, and the list of the loops below their floor
// (fast_diffuse checks the failing loops after every disk and the others once per pass).
TEST(PoleRepair, ClassFloorsListAndCheckSubsetsOfLoops) {
  const auto L = test::load_tri_mesh(generate_surface({3, 10}));
  const Connectivity c = build_connectivity(L.mesh);
  int cases = 0;
  for (const auto& loops : test::loop_configurations(L.mesh, c, 3, 4, 3)) {
    if (loops.size() < 2) continue;
    const InitialFoliation init = initial_foliation(c, 3, loops);
    double wmax = 0.0;
    for (const auto& l : loops) wmax = std::max(wmax, l.weight);
    const double tau = 1e-12 * wmax, slack = 1e-7 * wmax;
    const ClassFloors floors = class_floors(c, init.values, tau);
    ASSERT_EQ(floors.odd_edges.size(), loops.size());
    std::vector<int> failed{-1};
    EXPECT_TRUE(floors.holds(c, init.values, slack, nullptr, &failed));
    EXPECT_TRUE(failed.empty());
    // Halve the rungs of loop 0: its measure drops; the others' are whatever they are.
    std::vector<double> F = init.values;
    for (int e : floors.odd_edges[0]) F[e] *= 0.5;
    std::vector<int> below, above;
    for (int i = 0; i < static_cast<int>(floors.odd_edges.size()); ++i)
      (odd_path_measure(c, F, floors.odd_edges[i]) < floors.floor[i] - slack ? below : above).push_back(i);
    ASSERT_FALSE(below.empty());
    EXPECT_EQ(below[0], 0);
    EXPECT_FALSE(floors.holds(c, F, slack));
    EXPECT_FALSE(floors.holds(c, F, slack, nullptr, &failed));
    EXPECT_EQ(failed, below);
    EXPECT_FALSE(floors.holds(c, F, slack, &below));
    EXPECT_TRUE(floors.holds(c, F, slack, &above));
    cases += !above.empty();
  }
  EXPECT_GT(cases, 0) << "no configuration kept a loop above its floor: the test needs a new case";
}

// 3holes_15k (genus 3) with one handle loop: the three-step diffusion without the repair ends
// with poles at the tips of dead-end strips of the foliation graph; with it, pole-free, converged,
// lower in energy, zeros of index 4 - 4g, and the loop's transverse measure still its weight.
TEST(PoleRepair, DeadEndStripPolesOf3holes15k) {
  const auto path = test::shared_mesh("3holes_15k.off");
  if (!path) GTEST_SKIP() << "shared meshes not present";
  const auto m = load_mesh(*path);
  const Connectivity c = build_connectivity(m.mesh);
  const auto handles = automatic_loops(m.mesh, c, 3, {AutoLoopMode::Handles});
  ASSERT_EQ(handles.size(), 3u);
  for (const auto& loops : {std::vector<Loop>{handles[0]}, handles}) {
    // Runs from F(0), where the repair runs (from the coarse starts, tried with other
    // coarsenings, these cases end pole-free without it).
    FoliateOptions off;
    off.coarse_to_fine = false;
    off.diffusion.fast.fallback = false;
    off.diffusion.fast.pole_repair_passes = 0;
    const auto stuck = foliate(m.mesh, m.report, loops, off);
    const auto& stuck_cl = stuck.intrinsic ? stuck.working_singularities : stuck.singularities;
    EXPECT_GT(vertex_poles(stuck_cl), 0) << "no pole left without the repair: the test needs a new case";
    FoliateOptions on;
    on.coarse_to_fine = false;
    on.diffusion.fast.fallback = false;
    const auto r = foliate(m.mesh, m.report, loops, on);
    const auto& cl = r.intrinsic ? r.working_singularities : r.singularities;
    EXPECT_GT(r.diffusion.pole_repairs, 0);
    EXPECT_TRUE(cl.poles.empty()) << cl.poles.size() << " poles";
    EXPECT_TRUE(r.singularities.poles.empty()) << r.singularities.poles.size() << " poles on the input mesh";
    EXPECT_TRUE(r.diffusion.converged);
    EXPECT_EQ(cl.invalid_faces, 0);
    EXPECT_EQ(zero_index(cl), 4 - 4 * 3);
    if (r.intrinsic == stuck.intrinsic) EXPECT_LT(r.diffusion.energy, stuck.diffusion.energy);
    for (const auto& loop : r.loops) {  // exact for one loop; at least the weight for several
      const double measure = odd_path_measure(r.conn, r.diffusion.values, loop.rungs);
      EXPECT_GE(measure, loop.weight - 1e-6);
      if (loops.size() == 1) EXPECT_NEAR(measure, loop.weight, 1e-6);
    }
  }
}

// rocker_arm_10k (genus 1) on its intrinsic Delaunay triangulation: from its handle and its
// tunnel loop the diffusion alone ends with 2 poles, 42% and 5% above the harmonic energy; with
// the repair it is pole-free and equals the independent linear solve of the loop's class (the
// harmonic function with the loop's jump): the repair kept the class and reached its minimum.
TEST(PoleRepair, GenusOneMatchesTheIndependentSolve) {
  const auto path = test::shared_mesh("rocker_arm_10k.obj");
  if (!path) GTEST_SKIP() << "shared meshes not present";
  const auto m = load_mesh(*path);
  const Connectivity c = build_connectivity(m.mesh);
  for (AutoLoopMode mode : {AutoLoopMode::Handles, AutoLoopMode::Tunnels}) {
    const auto loops = automatic_loops(m.mesh, c, 1, {mode});
    ASSERT_EQ(loops.size(), 1u);
    FoliateOptions o;
    o.triangulation = Triangulation::IntrinsicDelaunay;
    o.diffusion.tolerance = 1e-9;
    o.diffusion.fast.fallback = false;
    o.diffusion.fast.pole_repair_passes = 0;
    o.coarse_to_fine = false;  // the case is the run from F(0) (the coarse start avoids the stuck poles)
    const auto stuck = foliate(m.mesh, m.report, loops, o);
    o.diffusion.fast.pole_repair_passes = FastDiffusionOptions{}.pole_repair_passes;
    const auto r = foliate(m.mesh, m.report, loops, o);
    ASSERT_TRUE(r.intrinsic && stuck.intrinsic);
    const std::string name = auto_loop_mode_name(mode);
    const auto reference = test::linear_one_loop_foliation(r.working.conn, r.working.alpha, r.initial, loops[0].weight);
    const double e_ref = dirichlet_energy(r.working.alpha, reference);
    EXPECT_GT(vertex_poles(stuck.working_singularities), 0) << name << ": no pole without the repair: needs a new case";
    EXPECT_GT(stuck.diffusion.energy, e_ref * (1.0 + 1e-3)) << name;
    EXPECT_GT(r.diffusion.pole_repairs, 0) << name;
    EXPECT_TRUE(r.working_singularities.poles.empty()) << name;
    EXPECT_TRUE(r.working_singularities.zeros.empty()) << name << ": a torus has no zeros";
    EXPECT_TRUE(r.diffusion.converged) << name;
    EXPECT_NEAR(r.diffusion.energy, e_ref, 1e-10 * e_ref) << name;
    double worst = 0.0;
    for (int e = 0; e < r.working.conn.n_edges; ++e) worst = std::max(worst, std::abs(r.working_values[e] - reference[e]));
    EXPECT_LT(worst, 1e-8 * loops[0].weight) << name;
  }
}

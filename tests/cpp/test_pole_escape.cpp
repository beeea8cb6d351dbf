// Stuck poles taken away by short sequences of Whitehead moves (pole_escape.h).  Every move of a
// sequence is a valid Whitehead move, so the class cannot change.  Checked on a coarse start whose
// pole made the run fail before (test_coarsening.cpp): no loop's class-test measure falls below
// its floor, only edges near the pole move, and the run then finishes from the first coarsening
// at the energy of the run from F(0).
#include <gtest/gtest.h>

#include "support.h"

#include "hqd/errors.h"
#include "hqd/foliation.h"
#include "hqd/generate.h"
#include "hqd/loops.h"
#include "hqd/pipeline.h"
#include "hqd/pole_escape.h"
#include "hqd/pole_repair.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

using namespace hqd;

namespace {

int vertex_poles(const Classification& cl) {
  int n = 0;
  for (const auto& p : cl.poles) n += p.is_face ? 0 : 1;
  return n;
}

std::set<int> vertices_within(const Connectivity& c, int p, int radius) {
  std::set<int> out{p};
  std::vector<int> front{p};
  for (int r = 0; r < radius; ++r) {
    std::vector<int> next;
    for (int x : front)
      for (int k = c.star_begin[x]; k < c.star_begin[x + 1]; ++k)
        if (out.insert(c.star_nbr[k]).second) next.push_back(c.star_nbr[k]);
    front = next;
  }
  return out;
}

}  // namespace

// Genus 4, its automatic handle loops: the run from the first coarsening's start keeps a pole
// after stage 2 (without the escape it is given up, and the second coarsening's start is taken:
// test_coarsening.cpp).  A sequence of Whitehead moves takes it away: no loop's class-test
// measure below its floor, nothing far from the pole moved, and the run goes on from there to
// the energy of the run from F(0).
TEST(PoleEscape, TakesTheFirstStartsPoleAwayOnGenus4) {
  const auto L = test::load_tri_mesh(generate_surface({4, 30}));
  const auto loops = automatic_loops(L.mesh, build_connectivity(L.mesh), 4, {});
  FoliateOptions on, off, without;
  on.diffusion.keep_stage_values = true;
  off.coarse_to_fine = false;
  without.escape_start_poles = false;
  const FoliateResult a = foliate(L.mesh, L.report, loops, on);
  const FoliateResult b = foliate(L.mesh, L.report, loops, off);
  const FoliateResult n = foliate(L.mesh, L.report, loops, without);
  ASSERT_GE(n.coarse_attempts, 2) << "the first start no longer keeps a pole: the test needs another case";
  EXPECT_EQ(a.coarse_attempts, 1);
  EXPECT_FALSE(a.coarse_redone);
  EXPECT_GE(a.diffusion.escaped_poles, 1);
  EXPECT_EQ(n.diffusion.escaped_poles, 0);
  const Classification& s = a.intrinsic ? a.working_singularities : a.singularities;
  EXPECT_TRUE(s.poles.empty());
  EXPECT_EQ(s.invalid_faces, 0);
  int sum = 0;
  for (const auto& z : s.zeros) sum += z.index;
  EXPECT_EQ(sum, 4 - 4 * 4);
  EXPECT_NEAR(a.diffusion.energy, b.diffusion.energy, 1e-9 * b.diffusion.energy);
  for (const auto& loop : a.loops)
    EXPECT_GE(odd_path_measure(a.conn, a.diffusion.values, loop.rungs), loop.weight - 1e-7);

  // The escape alone, on what stage 2 left.
  const Connectivity& wc = a.intrinsic ? a.working.conn : a.conn;
  const std::vector<double>& F2 = a.diffusion.after_stage2;
  ASSERT_EQ(static_cast<int>(F2.size()), wc.n_edges);
  const Classification before = classify(wc, F2, a.tau);
  ASSERT_GT(vertex_poles(before), 0);
  std::vector<double> F = F2;
  const PoleEscapeOptions eo;
  const PoleEscapeResult r = escape_poles(wc, a.alpha, F, a.tau, eo);
  EXPECT_EQ(r.poles_before, vertex_poles(before));
  EXPECT_EQ(r.escaped, r.poles_before);
  EXPECT_GT(r.moves, 0);
  EXPECT_LE(r.moves, eo.max_sequence_length * r.poles_before);
  EXPECT_EQ(r.poles_left, 0);
  const Classification after = classify(wc, F, a.tau);
  EXPECT_TRUE(after.poles.empty());
  EXPECT_EQ(after.invalid_faces, 0);
  int zeros = 0;
  for (const auto& z : after.zeros) zeros += z.index;
  EXPECT_EQ(zeros, 4 - 4 * 4);
  for (double x : F) ASSERT_TRUE(std::isfinite(x) && x >= 0.0);
  // The class test (a necessary one: on a state that is not harmonic the edge paths' minimum
  // only bounds the measure from above, docs/algorithm-notes.md Sec. 4): no loop's measure below
  // its value on F(0), its weight.
  ASSERT_EQ(a.loop_odd_edges.size(), a.loops.size());
  const ClassFloors floors = class_floors(wc, a.initial, a.loop_odd_edges);
  for (size_t i = 0; i < a.loops.size(); ++i) EXPECT_NEAR(floors.floor[i], a.loops[i].weight, 1e-12);
  std::vector<int> below;
  EXPECT_TRUE(floors.holds(wc, F, 1e-9, nullptr, &below)) << below.size() << " loops below their floor";
  std::set<int> movable;
  for (const auto& p : before.poles)
    if (!p.is_face)
      for (int v : vertices_within(wc, p.id, eo.radius)) movable.insert(v);
  int changed = 0;
  for (int e = 0; e < wc.n_edges; ++e)
    if (F[e] != F2[e]) {
      ++changed;
      EXPECT_TRUE(movable.count(wc.edge_vertices[e][0]) || movable.count(wc.edge_vertices[e][1])) << "edge " << e;
    }
  EXPECT_GT(changed, 0);

  // Deterministic.  With fewer moves to try than the search needed, or sequences one move too
  // short, nothing is found and every value is restored bit for bit.
  std::vector<double> again = F2;
  escape_poles(wc, a.alpha, again, a.tau, eo);
  EXPECT_TRUE(again == F);
  ASSERT_GT(r.moves_tried, 0);
  for (long long budget = 0; budget <= r.moves_tried; ++budget) {
    std::vector<double> G = F2;
    PoleEscapeOptions o = eo;
    o.max_moves_tried = budget;
    const PoleEscapeResult x = escape_poles(wc, a.alpha, G, a.tau, o);
    if (budget < r.moves_tried) {
      EXPECT_EQ(x.escaped, 0) << "budget " << budget;
      EXPECT_TRUE(G == F2) << "budget " << budget;
    } else {
      EXPECT_EQ(x.escaped, r.escaped);
      EXPECT_TRUE(G == F);
    }
  }
  std::vector<double> G = F2;
  PoleEscapeOptions shorter = eo;
  shorter.max_sequence_length = r.moves - 1;
  EXPECT_EQ(escape_poles(wc, a.alpha, G, a.tau, shorter).escaped, 0);
  EXPECT_TRUE(G == F2);
}

TEST(PoleEscape, RefusesMismatchedSizes) {
  const TriMesh mesh = generate_surface({1, 8});
  const Connectivity c = build_connectivity(mesh);
  std::vector<double> F(3, 1.0);
  EXPECT_THROW(escape_poles(c, std::vector<double>(c.n_edges, 1.0), F, 1e-12), InvalidInput);
  std::vector<double> G(c.n_edges, 0.0);
  EXPECT_THROW(escape_poles(c, std::vector<double>(2, 1.0), G, 1e-12), InvalidInput);
}

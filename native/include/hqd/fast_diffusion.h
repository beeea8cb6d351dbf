// hqd/fast_diffusion.h -- accelerated diffusion: sparse solves with the combinatorics fixed.
//
// Same problem as diffusion.h (Zhao, Wang & Wang, Sec. 4.5; ALGORITHM.md Sec. 3-4): a
// Whitehead-equivalent foliation of least Dirichlet energy, reached by the same three stages
// and stopped by the same rule, with most single-vertex moves replaced by sparse solves.
//
// The solve (fixed_combinatorics_step).  Freeze the combinatorics: which corners are tight,
// which spokes are 0.  A vertex with exactly two prongs (ALGORITHM.md Sec. 1: a tight corner
// between positive spokes, or an isolated zero spoke) is "free": u is a function near it and v
// a regular point of it.  Its positive spokes form two runs, one towards higher u (-1 in the
// direction d_v), one towards lower (+1).  A zero spoke vw lies along the level set through v
// and w; on a face (v, w, k) with F_vk = F_wk, moving both gives F_vw = |x_w b_wk - x_v a_vk|
// (a_vk, b_wk the signs of the spokes vk at v and wk at w), which fixes its signs.  Moving every
// free vertex, F(x) = F + sum_v x_v d_v, is u_v -> u_v + x_v for the natural coordinate u with
// every transition and every zero held fixed (zeros and poles are not free), and
// E(x) = sum_e alpha_e F_e(x)^2 is a quadratic whose matrix is a signed ("twisted") graph
// Laplacian: H_vv = sum of alpha over v's spokes, H_ij = alpha_ij d_i d_j.  (With
// `move_zero_spoke_vertices` off, vertices with a zero spoke stay fixed, as first implemented:
// on gen:2:40 that took 105 solves against 60; docs/benchmarks.md.)
// H x = -g, g_v = G_v the move gradient of ALGORITHM.md Sec. 3, zeroes every free vertex's
// gradient at once (Eq. 1 with equality).  The new foliation is |F + dF|: a face with a tight
// corner keeps the identity F(qr) = F(pq) + F(pr) as a linear identity of signed values, so it
// stays valid and closed even where a sign flips (the ordering of u on the face changes);
// only zero faces can break.  The step is kept if every face is valid and every vertex and face
// index is unchanged (no zero moves, no pole appears); otherwise the vertices that would change
// an index ("blocking": a face's corners, a vertex and its neighbours) are pinned, x_v = 0,
// first without a new solve (usually still a descent), then with one.  The zeros' u values
// and the transitions stay fixed, so the class (ALGORITHM.md Sec. 3: the transverse measures
// of closed curves) is kept; the solve never moves a zero.
//
// The diffusion (fast_diffuse):
//   1. stage 1 (Algorithm 1, critical moves undone and marked) in sweeps of `fast.sweep_moves`
//      Whitehead moves, each followed by a solve: the solve carries the loop's values across
//      the visited region at once, which single moves do only by repetition; ends when a sweep
//      finds no unvisited vertex to move (a step above min(tolerance, stage1_tolerance),
//      diffusion.h);
//   2. stage 2 as in diffusion.h, on the unvisited vertices;
//   3. stage 3: Whitehead stage 3 (with the pole guard) to `fast.warm_tolerance`, then rounds of
//      a solve and at most `fast.repair_moves` guarded Whitehead moves at the final tolerance
//      (they move the zeros and the pinned vertices, where the combinatorics must change),
//      until the stopping rule of diffusion.h holds right after a solve or after the moves.
//      After `fast.max_rounds` rounds, plain Whitehead stage 3 finishes.  Between two solves of
//      the whole mesh, up to `fast.local_rounds` rounds solve only a patch: the vertices the
//      moves left moving and `fast.local_rings` rings around them.  The rounds are set by how
//      far the zeros walk (about a ring each), and most of the mesh is balanced already, so a
//      patch of a few thousand vertices replaces a factorization of the whole mesh (a patch of
//      half the mesh or more is solved whole).  The first round of the first pass follows the
//      same rule (`fast.first_round_patch`): where stage 1 ran, often few vertices move after
//      its last solve.  The stopping rule is checked on the whole
//      mesh.
//   4. poles left (at the tips of dead-end strips of the foliation graph, where no move removes
//      them): each is collapsed into a zero by a regular disk (pole_repair.h), checked against
//      the loops' class floors, and step 3 runs again; at most `fast.pole_repair_passes` times,
//      and once the rounds are used up (step 3 is then the plain Whitehead finish alone) only
//      while each pass ends with fewer poles than the one before.
// With `DiffusionOptions::pole_free_start` (F0 is a pole-free foliation of the class, e.g. a
// coarse-to-fine start, subdivision.h) steps 1 and 2 are skipped; with
// `DiffusionOptions::start_region` (a start whose poles are known, coarsening.h) they move only
// the vertices it flags, every other vertex counting as visited.
// Every step lowers the energy and keeps F valid; zeros move only by Whitehead moves and by the
// disks of step 4.
// docs/benchmarks.md measures it against the Whitehead solver.
#pragma once

#include "hqd/diffusion.h"
#include "hqd/mesh.h"

#include <vector>

namespace hqd {

/// The Fast solver; diffuse() calls it for solver Fast with method ThreeStep.
/// \pre as diffuse(): F0 valid on every face, alpha > 0, weight_max > 0.
/// \throw Cancelled if the progress callback returns false.
DiffusionResult fast_diffuse(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F0,
                             double weight_max, const DiffusionOptions& opts);

/// One solve (see above) on F in place, with at most max_pin_rounds re-solves after pinning.
/// With `patch`, only its vertices may move, and the system is assembled over them alone (the
/// local rounds of fast_diffuse).
/// \pre F valid on every face, alpha > 0, tau as in diffusion.h (tight_tolerance * weight_max).
struct FixedCombinatoricsStep {
  int free_vertices = 0;    ///< vertices that moved (exactly two prongs, an isolated zero spoke counting as one; not pinned)
  int pinned = 0;           ///< free vertices pinned because they blocked the full step
  int solves = 0;           ///< factorizations
  bool taken = false;       ///< false: still blocked after max_pin_rounds, F unchanged
  double energy_before = 0.0, energy_after = 0.0;
};
FixedCombinatoricsStep fixed_combinatorics_step(const Connectivity& c, const std::vector<double>& alpha,
                                                std::vector<double>& F, double tau, int max_pin_rounds,
                                                const std::vector<int>* patch = nullptr);

/// The fill-reducing order (nested dissection with METIS) that fast_diffuse factorizes c's
/// whole-mesh systems in, as each vertex's position: what FastDiffusionOptions::elimination_order
/// takes and DiffusionResult::elimination_order returns.  Empty if the library is built without
/// METIS.  Thread-safe (the library's METIS calls take turns, each reseeded, so an order depends
/// on its graph alone): callers compute it alongside other work (pipeline.cpp).
std::vector<int> fast_elimination_order(const Connectivity& c);

namespace detail {
/// Whitehead stages first..last (1..3) of the three-step diffusion on F (diffusion.cpp), with
/// opts.max_moves as the move budget of this call.  `visited` (#V, or empty), if given, is the
/// stage-1 visited set on entry and on return (the foliation graph is its complement).
/// `keys` (#V on return), if given, receives each vertex's stopping-rule step on the returned
/// values, as the convergence test computed it: the unclipped relative step of its optimal
/// move (0 if none), a movable pole counting as twice the threshold in stage 3 with the pole
/// guard (the same values worst_step computes in fast_diffusion.cpp).
DiffusionResult whitehead_stages(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F,
                                 double weight_max, const DiffusionOptions& opts, int first_stage, int last_stage,
                                 std::vector<char>* visited = nullptr, std::vector<double>* keys = nullptr);
}  // namespace detail

}  // namespace hqd

// hqd/loop_search.h -- candidate loops found automatically, for tests, demos and benchmarks.
//
// Greedy homotopy generators (Erickson & Whittlesey, "Greedy optimal homotopy and homology
// generators", SODA 2005), which the paper cites for admissible curves (Sec. 5.7, [43]): from a
// root, a shortest-path tree T, a maximum spanning cotree of the remaining edges weighted by the
// length of the loop they close; the 2g edges in neither close 2g simple non-contractible loops.
// Several roots give several families; `greedy_admissible` picks disjoint, admissible subsets.
//
// `automatic_loops` builds admissible systems from them: `Handles`, g disjoint loops that do not
// separate the surface even together, chosen shortest first (one around each handle, the
// paper's Fig. 21), completed if need be by generators of the surface cut along those found;
// `Tunnels`, for each handle loop the shortest closed path crossing it once and no other handle
// loop, the g of them disjoint; `Pants`, a maximal system of 3g - 3 loops (the right end of the
// paper's Fig. 20): the g handle loops, which leave a sphere with 2g holes, then 2g - 3 splitting
// loops, until the cut is 2g - 2 pairs of pants (spheres with 3 boundaries).  Each splitting loop
// is the shortest closed edge path found that splits a piece with k >= 4 boundaries into two with
// >= 3 each, so it is neither contractible nor homotopic to a loop before it: boundaries are
// joined by shortest paths (a spanning tree of a graph Voronoi diagram of their rings), and the
// loop is the shortest closed walk, two edges or more off every loop (strips stay disjoint), that
// avoids the paths of each side and crosses one path between the sides an odd number of times.
// Walks hugging old loops one edge off (on the side away from their strips) are a fallback, and
// where none fits either, a walk off the old loops' vertices only, its strip sharing triangles
// with theirs (loops.h).
// Where the shortest handles crowd (no tunnel, or no split left), both modes start again from
// spaced handles: one at a time, the shortest generator of the surface cut along those so far,
// kept 5 (else 4, 3, 2) edges off them; pants then keep, at every step, the split leaving the
// fewest boundaries glued, and may also run one row off a strip that faces away.
#pragma once

#include "hqd/loops.h"
#include "hqd/mesh.h"

#include <string>
#include <vector>

namespace hqd {

struct LoopSearchOptions {
  int roots = 6;  ///< number of roots, spread by farthest-point sampling from vertex 0
};

/// Simple, non-contractible edge loops (vertex cycles), shortest first within each root.
std::vector<std::vector<int>> candidate_loops(const TriMesh& mesh, const Connectivity& c,
                                              const LoopSearchOptions& opts = {});

enum class AutoLoopMode {
  Handles,  ///< g short, disjoint, jointly non-separating loops
  Tunnels,  ///< g disjoint loops, the i-th crossing the i-th handle loop once
  Pants,    ///< 3g - 3 disjoint loops cutting the surface into 2g - 2 pairs of pants (1 loop at g = 1)
};

/// "handles", "tunnels" or "pants" -> the mode.  \throw InvalidInput naming the accepted modes.
AutoLoopMode parse_auto_loop_mode(const std::string& name);
const char* auto_loop_mode_name(AutoLoopMode mode);

struct AutoLoopOptions {
  AutoLoopMode mode = AutoLoopMode::Handles;
  int roots = 16;       ///< roots of the candidate families
  double weight = 1.0;  ///< weight of every loop
};

/// An admissible system found automatically; deterministic for a given mesh.  Pants returns the
/// g handle loops first (the spaced ones if those were used), then the splitting loops in the
/// order they were found.
/// \throw TopologyError if the candidates do not contain such a system (it names the mode).
///        Pants: also when loops lie so close that some piece has no split left, as around the
///        cluster of three tiny handles of seahorse_50k (18 of 21 loops; no 3 loops through it
///        were found whose sides are not glued) or in wheel_28k's coarse hub (25 of 30: three
///        loops joined by edges, no vertex between them).
std::vector<Loop> automatic_loops(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& opts = {});

/// What automatic_loops_or_fewer found.
struct AutoLoops {
  std::vector<Loop> loops;
  std::string shortfall;  ///< empty, or (Pants) a warning: "found only k of 3g - 3 pants loops", why, and "continuing with those k"
};

/// automatic_loops, except that where Pants gets stuck it returns the loops found so far (at
/// least the g handle loops; an admissible system, fewer than 3g - 3) with the reason in
/// `shortfall`, so a parameterization can still be made from them and the user can add the
/// missing ones.  Other failures throw as in automatic_loops.
AutoLoops automatic_loops_or_fewer(const TriMesh& mesh, const Connectivity& c, int genus, const AutoLoopOptions& opts = {});

/// Up to `how_many` distinct admissible loop sets of 1 .. 3g - 3 loops (cycling through the
/// sizes), from candidate_loops taken in shuffled orders (deterministic for a given seed).  The
/// i-th loop of a set gets weight 1 + 0.5 i.  For tests and benchmarks over many configurations.
std::vector<std::vector<Loop>> admissible_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                         int how_many, unsigned seed);

/// Geometric length of a vertex cycle.
double loop_length(const TriMesh& mesh, const std::vector<int>& cycle);

/// Takes candidates in `order` and keeps each one that, added to those kept so far, still gives
/// a valid initial foliation (validate_loops and disjoint strips), until `count` are kept.
std::vector<Loop> greedy_admissible(const Connectivity& c, int genus, const std::vector<std::vector<int>>& candidates,
                                    const std::vector<int>& order, int count, double weight = 1.0);

}  // namespace hqd

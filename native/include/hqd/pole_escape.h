// hqd/pole_escape.h -- taking a stuck pole away by a few Whitehead moves, energy allowed to rise.
//
// A vertex with one tight corner cannot move (ALGORITHM.md Sec. 3: its one sector borders
// itself), and the diffusions only make moves that lower the energy, so a pole whose neighbours
// are balanced stays where it is: a local minimum of the moves' energy, not of the class's.
// Where a coarse start's values show a pole beside a cluster of zeros (coarsening.h: a flip can
// put both prongs of a regular vertex into one triangle), stages 1 and 2 often leave it so
// (docs/algorithm-notes.md Sec. 14).
//
// Any valid Whitehead move keeps the class, not only a descending one: one sector S of a vertex
// (a run of spokes between consecutive tight corners holding no zero spoke, or every spoke of a
// vertex with no tight corner) decreases by delta and every other spoke grows by delta, for any
// delta up to the first event (a spoke of S reaching 0, or a corner inside S going tight), and
// every face stays valid (ALGORITHM.md Sec. 3; Zhao, Wang & Wang Sec. 4.2, after Gortler and
// Thurston).  So a sequence of such moves that ends with no pole is a class-preserving way out.
// The search, for each vertex pole p in turn:
//   - moves at p and the vertices within `radius` rings of it, the first one at a neighbour (p,
//     with one tight corner, cannot move until a neighbour's move changes its corners);
//   - at each vertex each sector that may decrease, with the step that is optimal for that
//     sector (when it lowers the energy and comes before the first event), then the step to the
//     first event;
//   - sequences of 1, 2, ... up to `max_sequence_length` moves, depth first, nearest vertices first, until
//     no vertex within radius + 1 rings of p and no face at a vertex within `radius` rings has a
//     positive index (the moves change no other index: the index sum being fixed, the pole has
//     been cancelled against zeros, not moved away), or `max_moves_tried` are spent.
// A sequence found is applied; the values of every other edge are untouched.  The energy may be
// higher than before (the diffusion lowers it again from there).
//
// Measured (docs/benchmarks.md, "Stuck poles escaped"): the runs from coarse starts that kept a
// pole after stage 2 on gen:2:70, gen:2:55, gen:4:25 and gen:4:30 with their handle loops and on
// sculpt_6k: two or three moves each, and the runs then finish pole-free at the energy the other
// coarsenings or F(0) reach.  Not found: for 7 of 8 poles of 3holes_15k's starts and for the
// pole of gen:2:224's first start, nor for poles far from any zero (the stuck poles of the literal
// Algorithm 2, wheel_28k's), which the pole repair (pole_repair.h) is for.  The first sequence
// found is taken, not the one of lowest energy.
#pragma once

#include "hqd/mesh.h"

#include <vector>

namespace hqd {

struct PoleEscapeOptions {
  int max_sequence_length = 3;  ///< longest sequence of moves tried (DiffusionOptions::max_moves is a cap on all moves)
  int radius = 1;     ///< moves at vertices within this many rings of the pole
  /// Moves tried per pole (each applied and undone; a deeper pass tries its prefixes again)
  /// before the pole is left as it is.
  long long max_moves_tried = 20000;
  int max_poles = 100;  ///< more vertex poles than this: nothing is tried (the run failed elsewhere)
};

struct PoleEscapeResult {
  int poles_before = 0;      ///< vertex poles of F on entry
  int escaped = 0;           ///< of them, cancelled by a sequence (one sequence can take two)
  int poles_left = 0;        ///< vertex poles of F on return
  int moves = 0;             ///< moves applied, over all sequences
  long long moves_tried = 0;  ///< over all poles
};

/// Searches and applies, in place, a short sequence of valid Whitehead moves around every vertex
/// pole of F that leaves no pole near it.
/// \pre F valid on every face, alpha > 0 on every edge, tau as in diffusion.h.
PoleEscapeResult escape_poles(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F,
                              double tau, const PoleEscapeOptions& opts = {});

}  // namespace hqd

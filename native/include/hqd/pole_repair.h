// hqd/pole_repair.h -- removing a pole that single-vertex moves cannot: collapse it into a zero.
//
// The three-step diffusion (diffusion.h) can end at a local minimum with poles: on 3holes_15k
// with its handle loops, 6 one-prong poles at the tips of dead-end strips of the foliation graph,
// 7 to 18 rings from the nearest zero, every neighbour balanced (docs/algorithm-notes.md Sec. 3).
// No descent move, and no chain of them, moves such a pole, yet the energy nearby is far from
// minimal.
//
// The repair is the classical Whitehead move on a saddle connection (Fathi, Laudenbach &
// Poenaru, "Thurston's work on surfaces", Exp. 5; Zhao, Wang & Wang Sec. 3): a 1-prong pole and a
// 3-prong zero joined inside a disk collapse into a regular point, so the foliation of the disk
// can be replaced by a regular one with the same values on the disk's boundary, and the class
// (the transverse measures of closed curves) does not change.  Discretely:
//   1. the disk: the faces around the vertices within `r` rings of an edge path from the pole
//      to the nearest simple zero (a zero vertex of index -1 or a corner of a zero face) in the
//      transverse measure (the sum of F: along the pole's leaf it is 0), taken in one vertex at
//      a time and only while they stay a disk (a vertex joins if the faces it adds form one fan
//      that meets the disk only at its two ends); its boundary vertices must all be regular,
//      with two sectors and no zero spoke;
//   2. the boundary's natural coordinate u: walking the boundary edges, u changes by +-F, the
//      sign read from the sectors at each end (a regular vertex's two sectors are the spokes
//      towards higher and lower u).  It must close up: the signs do when the disk's index sum is
//      0, and the values do only when the pole and the zero sit on one leaf (otherwise u has a
//      period around the pair, the height between their leaves, and the disk is refused);
//   3. u inside: the harmonic extension, L_II u_I = -L_IB u_B with the cotangent weights alpha;
//   4. F = |u_i - u_j| on every edge with an interior end: every face of the disk is closed (the
//      middle value of u is its tight corner), hence valid; boundary edges keep their values.
// It is kept only if it lowers the energy and leaves no more poles among the disk's vertices than
// before (the new values can make a boundary vertex singular; then the disk takes that vertex
// and its ring in and is solved again, up to 4 times); then the diffusion continues from it.  A
// kept disk usually takes the pole away; one that only lowers the energy is kept too (the pole
// may then move in the rounds, and the next pass tries again), and counts in `repaired`.  The
// radius grows from 1 to `max_radius`, and the partner from the nearest zero to the
// `zeros_tried`-th, until one is kept.
//
// The class.  The collapse keeps the class only when the pole and the zero lie on one leaf
// inside the disk.  That holds at the tip of a dead-end strip (the strip is a critical leaf from a
// junction zero); step 2 refuses pairs on leaves of different heights, but two leaves of one
// height are not told apart: on a procedural genus-2 surface the GTP baseline left a pole whose
// replacement lowered the transverse measure of the curves crossing the loop from 1 to 0.999812
// (tests/cpp/test_pole_repair.cpp).  No measure can fall below its value on F(0) without the
// class changing (edge paths are curves, and F(0) realizes the class's measures exactly), so
// `keeps_class`, if given, is asked after every replacement and a replacement it refuses is
// undone.  fast_diffuse checks the loops' measures (ClassFloors below) once after a whole pass
// and, if one fell below its floor, redoes the pass with them as `keeps_class`.  This is a
// necessary test, not a proof: a class change that lowers none of those measures would pass it.
#pragma once

#include "hqd/mesh.h"

#include <functional>
#include <vector>

namespace hqd {

struct PoleRepairOptions {
  int max_radius = 6;  ///< tube radius around the pole-to-zero path, in rings
  int zeros_tried = 12;  ///< partners tried, nearest in the transverse measure first
  int max_poles = 100;   ///< more poles than this: nothing is tried (the diffusion failed
                         ///< elsewhere, e.g. seahorse_50k's handles end unconverged with 4666)
};

struct PoleRepairResult {
  int poles_before = 0;     ///< vertex poles of F on entry
  int repaired = 0;         ///< disks kept (at most one per pole)
  double energy_change = 0.0;  ///< sum over the kept replacements (< 0)
};

/// Called with the foliation after a replacement; false undoes it.
using ClassCheck = std::function<bool(const std::vector<double>& F)>;

/// Tries one disk replacement around every vertex pole of F, in place.
/// \pre F valid on every face, alpha > 0 on every edge, tau as in diffusion.h.
PoleRepairResult repair_poles(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F,
                              double tau, const PoleRepairOptions& opts = {}, const ClassCheck& keeps_class = {});

/// The measures a Whitehead-equivalent foliation can never go below: for each loop's odd set (its
/// rungs), the class-test measure odd_path_measure on F(0) (foliation.h).  The first overload
/// reads the rungs off F(0): the edges where it is positive, grouped into loops by the strip faces
/// joining them, which is right only while no two strips share a triangle; the second is given
/// them.
struct ClassFloors {
  std::vector<std::vector<int>> odd_edges;  ///< one rung set per loop
  std::vector<double> floor;                ///< odd_path_measure(F(0), rungs)
  /// True if every measure of F is at least its floor minus `slack`; with `loops`, only those
  /// (indices into odd_edges).  With `failed`, every loop is checked (no early return) and the
  /// ones below their floor are listed there.
  bool holds(const Connectivity& c, const std::vector<double>& F, double slack,
             const std::vector<int>* loops = nullptr, std::vector<int>* failed = nullptr) const;
};
ClassFloors class_floors(const Connectivity& c, const std::vector<double>& F0, double tau);
/// The same with each loop's odd set given: the edges its dual curve crosses an odd number of
/// times (its rungs on the input).  Needed where strips share triangles (loops.h): F(0) alone
/// then joins their rungs into one set, and an edge shared by two loops' rungs is crossed twice.
ClassFloors class_floors(const Connectivity& c, const std::vector<double>& F0,
                         const std::vector<std::vector<int>>& loop_odd_edges);

}  // namespace hqd

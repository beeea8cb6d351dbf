// hqd/subdivision.h -- coarse-to-fine starts on meshes with subdivision connectivity.
//
// A mesh made by splitting every triangle of a coarser one into four at its edge midpoints
// (Blender's Subdivide, Loop subdivision, or subdivide_midpoints below) carries the coarse
// triangulation inside it: every coarse edge is a path of two fine edges.  A foliation on the
// coarse mesh then has exact values on the fine one (prolong_foliation), in the same class, and
// near the fine harmonic foliation: on gen:2:35 split once (32,106 vertices), Fast from that
// start takes 4 solves and 3 rounds, where it takes 102 solves and 21 rounds from F(0)
// (docs/benchmarks.md, "Coarse to fine").  pipeline.h uses it for the Fast solver.
//
// Detection (unsubdivide).  In a 1-to-4 split mesh the coarse ("even") vertices are pairwise
// non-adjacent, and every midpoint ("odd") vertex has valence 6 with its two even neighbours
// opposite each other in its star (Taubin, "Detecting and reconstructing subdivision
// connectivity", The Visual Computer 18, 2002).  A labelling is grown from a seed by those two
// rules, and accepted only if subdividing the coarse mesh it gives reproduces every fine face
// exactly, so a wrong guess is never used.  The coarse mesh keeps the even vertices' positions
// (after Loop subdivision they are not on the coarse control mesh: the start is then a
// little further from the fine minimum, and the fine solve does the rest).
//
// Prolongation (prolong_foliation).  In a valid triangle pqr with values F(qr), F(pr), F(pq)
// the measured foliation is three families of arcs around the corners, of weights
// x_p = (F(pq) + F(pr) - F(qr)) / 2 and so on (Thurston's normal coordinates).  Spread each
// edge's measure evenly along it: each half edge gets F / 2, and the segment joining the
// midpoints of pq and pr, parallel to qr, is crossed by the arcs of p's family that have one
// end on each side of it and by the arcs of q's and r's families that reach p's corner:
//     |min(x_p, F(pq)/2) - min(x_p, F(pr)/2)| + max(0, x_q - F(pq)/2) + max(0, x_r - F(pr)/2).
// These are the intersection numbers of one measured foliation with the fine edges (straight
// arcs in each triangle, disjoint, each crossing a straight edge at most once), so every fine
// face is valid and the class (the measure of every closed curve) is the coarse one.  In a
// closed triangle it is |u_a - u_b| for the linear interpolation of the coarse natural
// coordinate.  A coarse zero face gives a zero at the centre sub-face; coarse vertex zeros stay.
#pragma once

#include "hqd/loops.h"
#include "hqd/mesh.h"
#include "hqd/mesh_io.h"

#include <optional>
#include <vector>

namespace hqd {

/// A fine mesh seen as the 1-to-4 split of a coarse one.
struct SubdivisionLevel {
  MeshSoup coarse;                     ///< the coarse mesh (even vertices' positions)
  std::vector<int> fine_vertex;        ///< coarse vertex -> fine vertex
  /// Per coarse edge (coarse connectivity's numbering, build_connectivity of `coarse`), the
  /// fine vertex at its midpoint.
  std::vector<int> midpoint;
};

/// The coarse mesh that `fine` is the 1-to-4 split of, or nullopt if there is none (or the
/// coarse mesh would not be a closed manifold of the same genus).  Deterministic.
std::optional<SubdivisionLevel> unsubdivide(const Connectivity& fine, const MeshSoup& fine_soup);

/// The coarse edge values of the measured foliation (or weighted curves) that the fine values F
/// describe: each coarse edge is crossed as often as its two halves, and a triangle whose side
/// then exceeds the sum of the other two holds arcs that enter and leave by that side (bigons);
/// pushing them across it sets the side to that sum, and this is repeated until every coarse
/// face is valid.  The result is the normal coordinates of the same class (for F(0) of loops:
/// the loops pushed off to their strips, in minimal position), so loops need not run along
/// coarse edges.  \pre F valid on every face of `fine`.
std::vector<double> restrict_foliation(const Connectivity& fine, const std::vector<double>& F,
                                       const SubdivisionLevel& level, const Connectivity& coarse);

/// The fine edge values of the coarse foliation F (see above).
/// \pre F valid on every face of `coarse`; `fine` is the 1-to-4 split described by `level`.
std::vector<double> prolong_foliation(const Connectivity& coarse, const std::vector<double>& F,
                                      const SubdivisionLevel& level, const Connectivity& fine);

/// The 1-to-4 midpoint split of `mesh`: vertex i stays i, the midpoint of edge e (connectivity
/// numbering) is vertex #V + e; the surface is unchanged.
MeshSoup subdivide_midpoints(const MeshSoup& mesh, const Connectivity& c);

}  // namespace hqd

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
// coordinate.  Every coarse vertex keeps its index; a coarse zero face gives a zero at the centre
// sub-face.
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

/// A curve given as the cyclic sequence of the fine edges it crosses (a loop's dual curve:
/// PreparedLoop::rungs, in order), as the cyclic sequence of coarse edges it crosses once made
/// normal: a crossing of either half of a coarse edge is a crossing of that edge, crossings of
/// the fine edges inside a coarse face are dropped, and two consecutive crossings of one edge
/// (the curve leaves a coarse face by the side it came in, around that side's midpoint) cancel:
/// the arc and the side bound a disk with no vertex, across which the curve is pushed.  Repeated
/// cyclically until none is left, this is the curve's normal form on the coarse mesh, in its
/// isotopy class; its crossing counts are its normal coordinates, and for disjoint loops they
/// add up.  (Reading the counts off edge values instead is not enough: a coarse face can hold an
/// arc that comes back to its side and still satisfy the triangle inequalities, and would be
/// read as other arcs, of another class.)
std::vector<int> restrict_curve(const Connectivity& fine, const std::vector<int>& crossings,
                                const SubdivisionLevel& level, const Connectivity& coarse);

/// The fine edge values of the coarse foliation F (see above).
/// \pre F valid on every face of `coarse`; `fine` is the 1-to-4 split described by `level`.
std::vector<double> prolong_foliation(const Connectivity& coarse, const std::vector<double>& F,
                                      const SubdivisionLevel& level, const Connectivity& fine);

/// The 1-to-4 midpoint split of `mesh`: vertex i stays i, the midpoint of edge e (connectivity
/// numbering) is vertex #V + e; the surface is unchanged.
MeshSoup subdivide_midpoints(const MeshSoup& mesh, const Connectivity& c);

}  // namespace hqd

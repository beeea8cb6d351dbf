// hqd/coarsening.h -- coarse-to-fine starts on any mesh: an intrinsic coarsening by edge flips
// and removals of valence-3 vertices, which a foliation follows exactly in both directions.
//
// subdivision.h gives a coarse-to-fine start where the mesh is a 1-to-4 split of a coarser one.
// Any other mesh is coarsened here intrinsically (its lengths, never its embedding): a vertex is
// flipped down to valence 3 (intrinsic flips, each keeping both new triangles non-degenerate in
// the layout of their quad) and removed, its three triangles merged into one whose sides keep
// their lengths.  That is the vertex-removal step of intrinsic simplification (Liu, Gillespie,
// Chislett, Sharp, Jacobson & Crane, "Surface Simplification using Intrinsic Error Metrics",
// SIGGRAPH 2023), without their flattening: the removed vertex's angle defect is dropped, so the
// coarse metric is an approximation.  The start only has to be near the fine minimum; the class
// must be exact, and is:
//
// - A flip carries a foliation exactly (ALGORITHM.md Sec. 7; intrinsic.h).
// - Removing a valence-3 vertex v keeps a measured foliation (and a curve's normal coordinates)
//   exactly when at least two of v's three corners are tight.  In the merged triangle, the arcs
//   that turned around v in a face whose v-corner is not the smallest would come back to the
//   side they entered by (x_mid - x_min of them, for v-corner widths x_min <= x_mid); no such arc
//   exists when the two smallest widths are equal, and none circles v when they are 0.
//   (Checking only that the merged triangle's values satisfy the triangle inequalities is not
//   enough: a triangle can hold arcs that return to one side and still satisfy them.)  Vertices
//   that fail the rule, for any of the carried functions, are kept.  (With widths x_min <= x_mid
//   <= x_max, the innermost arcs close into x_min circles around v and x_mid - x_min arcs go back
//   to the rim they came from.)
// - Going back, a removed vertex p is put back inside its merged triangle ABC with corner
//   widths w, on a leaf of the triangle's foliation: in a closed triangle (a tight corner T
//   between X and Y) at the value u_p of the linear interpolation of the local primitive
//   (u_X = 0, u_T = w_X, u_Y = w_X + w_Y) at the point where p was; in a zero face, halfway into
//   the family of its widest corner.  With p at depth s in the family of corner X,
//       F(pX) = s,   F(pY) = w_X - s + w_Y,   F(pZ) = w_X - s + w_Z;
//   p is a regular vertex (two tight corners; unless the triangle is (0, 0, 0), where p's spokes
//   are all 0 and it reads as index +2, or p lands on the leaf through a corner), every new face
//   is valid, every other vertex keeps its index and the class is the coarse one (p was put on
//   the foliation, not moved across it).
//   The flips are then undone in reverse order, with the same formula.
//
// In:  a closed manifold triangulation, edge lengths satisfying every triangle inequality, and
//      edge functions to carry down (F(0) and each loop's crossing counts, say).
// Out: `Coarsening`: coarser triangulations (each flipped to intrinsic Delaunay where a flip is
//      allowed), the functions restricted to each, and the log that prolongs a foliation back.
#pragma once

#include "hqd/mesh.h"

#include <array>
#include <functional>
#include <vector>

namespace hqd {

struct CoarseningOptions {
  int min_vertices = 200;      ///< no level with fewer vertices is made
  double level_ratio = 0.25;   ///< a level ends at this fraction of the previous level's vertices
  int max_levels = 8;
  double tight_relative = 1e-10;  ///< a corner of function i is tight at or below this times max |F_i|
  /// Optional: polled after every pass over the vertices (a fraction of a second at 300k
  /// vertices); returning false stops the coarsening with Cancelled.
  std::function<bool()> keep_going;
};

/// One step of the coarsening, on the finest triangulation's edge ids.
struct CoarseningOp {
  int vertex = -1;  ///< -1: a flip of `edge` (sides x1, y1 / x2, y2 opposite), else the removed vertex
  int edge = -1, x1 = -1, x2 = -1, y1 = -1, y2 = -1;
  int removal = -1;  ///< a removal: its index in Coarsening::removals
};

/// A vertex removal's data.  Kept apart from the steps: about 4 in 5 steps are flips, so the
/// steps take a third of the memory they took with every step holding these (at 300k vertices,
/// about 60 MB instead of 150 MB).
struct CoarseningRemoval {
  std::array<int, 3> corner{-1, -1, -1};  ///< the merged triangle's corners, counter-clockwise
  std::array<int, 3> rim{-1, -1, -1};     ///< rim[i] is the side opposite corner[i]
  std::array<int, 3> spoke{-1, -1, -1};   ///< spoke[i] joined the vertex to corner[i]
  std::array<double, 3> lambda{0, 0, 0};  ///< where the vertex was, barycentric, > 0
};

struct CoarseLevel {
  Connectivity conn;               ///< compact numbering
  std::vector<double> length;      ///< #E intrinsic lengths
  std::vector<int> edge_id;        ///< conn edge -> the finest triangulation's edge id
  std::vector<int> vertex_id;      ///< conn vertex -> finest vertex
  std::vector<std::vector<double>> functions;  ///< the carried functions on conn's edges
  size_t ops_begin = 0, ops_end = 0;           ///< ops that lead to it from the level before
};

struct Coarsening {
  int fine_edges = 0;
  std::vector<CoarseningOp> ops;
  std::vector<CoarseningRemoval> removals;  ///< indexed by CoarseningOp::removal
  std::vector<CoarseLevel> levels;  ///< coarser and coarser; empty if the mesh would not coarsen
  int kept_by_class = 0;            ///< removals refused by the rule (attempts: a vertex counts once per pass)
};

/// Coarsens `fine` (deterministic).  `functions` are #E edge functions, each valid on every face.
/// \throw InvalidInput on sizes that do not match; Cancelled when opts.keep_going returns false.
Coarsening coarsen_intrinsic(const Connectivity& fine, const std::vector<double>& length,
                             const std::vector<std::vector<double>>& functions, const CoarseningOptions& opts = {});

/// The foliation F (on levels[k].conn's edges) on the next finer triangulation: levels[k - 1],
/// or the finest one (its own numbering) for k = 0.  `tau`: absolute tight tolerance.
/// \pre F valid on levels[k].conn.
std::vector<double> prolong_intrinsic(const Coarsening& c, int k, const std::vector<double>& F, double tau);

}  // namespace hqd

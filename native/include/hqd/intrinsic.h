// hqd/intrinsic.h -- the intrinsic Delaunay triangulation of a mesh, and foliations carried
// across its edge flips.
//
// Bobenko & Springborn, "A discrete Laplace-Beltrami operator for simplicial surfaces" (2007):
// flipping non-Delaunay edges on edge lengths (never moving a vertex) terminates at the intrinsic
// Delaunay triangulation, whose cotangent weights are all non-negative.  The paper this project
// implements requires positive weights and gets them this way (Zhao, Wang & Wang, Sec. 5.7).
// ALGORITHM.md Sec. 7 gives the exact update of a foliation across a flip: flipping diagonal
// ij of the quad i k j l to kl,
//
//     F(kl) = max(F(ki) + F(lj), F(kj) + F(il)) - F(ij),
//
// which is its own inverse (flipping kl back to ij with the same quad sides returns F(ij)).
//
// In:  the input's connectivity and its edge lengths.
// Out: `IntrinsicTriangulation`: the same vertices and the same edge and face *ids*, a flipped
//      edge keeping its id (edge e may join other vertices than in the input), the intrinsic
//      lengths, the cotangent weights and the log of flips, so that any edge function can be
//      carried forward (input -> intrinsic) and back exactly.
// A flip is refused (the edge stays, counted in `refused_flips`) if it would join a vertex to
// itself or leave a vertex with fewer than 3 edges; such edges keep a negative weight.
#pragma once

#include "hqd/mesh.h"

#include <array>
#include <vector>

namespace hqd {

struct IntrinsicOptions {
  double delaunay_tolerance = 1e-12;  ///< flip when cot a + cot b < -tol (cotangents are scale-free)
  long long max_flips = 0;            ///< 0: 100 per edge (flipping always terminates well before)
};

struct EdgeFlip {
  int edge;     ///< the flipped edge (its id is kept)
  int x1, x2;   ///< sides of the quad: (x1, y1) and (x2, y2) are the pairs of opposite sides
  int y1, y2;
  int f0 = -1, f1 = -1;  ///< the two faces (their ids are kept)
  /// Corners before the flip: f0 = before0 (a rotation of (a, b, c), edge ab flipped), f1 =
  /// before1 (a rotation of (b, a, d)); after it f0 = (d, b, c) and f1 = (c, a, d), in that order.
  /// Sides: x1 = bc, x2 = ca, y1 = ad, y2 = db.
  std::array<int, 3> before0{-1, -1, -1}, before1{-1, -1, -1};
};

struct IntrinsicTriangulation {
  Connectivity conn;             ///< the intrinsic triangulation (multi-edges possible; no self-loops)
  std::vector<double> length;    ///< #E intrinsic edge lengths
  std::vector<double> alpha;     ///< #E cotangent weights (cot a + cot b) / 2 from the lengths
  std::vector<EdgeFlip> flips;   ///< in the order applied
  int refused_flips = 0;
  int non_delaunay_edges = 0;    ///< left with cot a + cot b < -tol (0 unless flips were refused)
  double min_alpha = 0.0;
};

/// Edge lengths of a mesh in its embedding.
std::vector<double> edge_lengths(const TriMesh& mesh, const Connectivity& conn);

/// Flips `conn` (with edge lengths `length`) to the intrinsic Delaunay triangulation.
/// \pre conn closed manifold, lengths positive and satisfying every face's triangle inequality.
/// \throw InvalidInput on sizes that do not match or a face violating the triangle inequality.
IntrinsicTriangulation intrinsic_delaunay(const Connectivity& conn, const std::vector<double>& length,
                                          const IntrinsicOptions& opts = {});

/// Carries an edge function (a foliation) from the input triangulation to the intrinsic one.
std::vector<double> carry_forward(const IntrinsicTriangulation& t, std::vector<double> F);
/// Carries an edge function from the intrinsic triangulation back to the input (exact inverse
/// of carry_forward up to rounding).
std::vector<double> carry_back(const IntrinsicTriangulation& t, std::vector<double> F);

/// Cotangent weights from edge lengths, for any triangulation given by its connectivity.
std::vector<double> cotan_weights_from_lengths(const Connectivity& conn, const std::vector<double>& length);

}  // namespace hqd

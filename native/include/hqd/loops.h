// hqd/loops.h -- input loops: validation and the initial closed foliation.
//
// Zhao, Wang & Wang, "Global Conformal Parameterization via an Implementation of Holomorphic
// Quadratic Differentials", Sec. 4.2 and 5.6; ALGORITHM.md Sec. 2.
//
// In:  edge loops (closed vertex cycles, consecutive vertices joined by mesh edges) with weights.
// Out: an admissible set checked against the paper's conditions, and the initial closed
//      foliation F(0): the loop's weight on the "rungs" of a one-triangle strip beside each
//      loop, 0 elsewhere, so every face is (w, w, 0) or (0, 0, 0) where strips do not meet, and
//      closed where two do (their values add up; see initial_foliation).
#pragma once

#include "hqd/mesh.h"

#include <string>
#include <vector>

namespace hqd {

/// One user loop: vertex indices in order (the last joined to the first, not repeated).
struct Loop {
  std::vector<int> vertices;
  double weight = 1.0;
};

enum class Side {
  Left,   ///< strip on the faces left of the loop's direction (counter-clockwise orientation)
  Right,  ///< strip on the other side (used when the left strip is not a simple cycle of faces)
};

/// A loop after validation, with its strip.
struct PreparedLoop {
  std::vector<int> vertices;     ///< as given
  std::vector<int> edges;        ///< edges[i] joins vertices[i] and vertices[i+1]
  double weight = 1.0;
  Side side = Side::Left;
  std::vector<int> strip_faces;  ///< the triangle loop, in order
  std::vector<int> rungs;        ///< edges shared by consecutive strip faces; they carry `weight`
};

struct InitialFoliation {
  std::vector<double> values;          ///< #E foliation value per edge
  std::vector<PreparedLoop> loops;
};

/// Parses the loops file format `{"loops": [{"vertices": [...], "weight": 1.0}, ...]}` (a loop
/// may also have a "name"; any other key is refused; a closing vertex equal to the first is
/// dropped).  \throw InvalidInput naming what is malformed.
std::vector<Loop> parse_loops_json(const std::string& text);
/// parse_loops_json of a file.  \throw InvalidInput if it cannot be opened or is malformed.
std::vector<Loop> read_loops_file(const std::string& path);

/// Smallest weight allowed, relative to the largest.  The diffusion resolves values to
/// DiffusionOptions::tight_tolerance (1e-12) of the largest weight, so a loop 1e-6 times lighter
/// keeps six digits; below it the map degrades fast and then fails (genus 2 and 3 at 2.6k-3.8k
/// vertices, one handle loop scaled: qc_mean 1.4 at 1e-6, 5-13 at 1e-7, 38-123 at 1e-8, and at
/// 1e-9 "zeros merged at vertex ... do not coincide"; docs/algorithm-notes.md Sec. 12).
constexpr double kMinLoopWeightRatio = 1e-6;
/// Weights lie in [1 / kMaxWeightScale, kMaxWeightScale]: the energy sums squares of the values
/// (1e300 overflowed it and failed late, as a degenerate face).  The map depends only on the
/// weights' ratios, so this bounds nothing a user needs.
constexpr double kMaxWeightScale = 1e100;

/// Checks the loops against the paper's admissible curve systems (Sec. 5.6): each loop closed,
/// simple and joined by edges, weight > 0 within kMaxWeightScale and at least kMinLoopWeightRatio of the largest, loops pairwise disjoint, none contractible, no two
/// homotopic, at most 3g - 3 of them (exactly 1 at genus 1).  Contractible and homotopic loops are
/// found by cutting the mesh along all loops: a disk piece means a contractible loop, an annulus
/// between two different loops means they are homotopic.
/// \throw InvalidInput (malformed loop) or TopologyError (inadmissible set), naming the loop(s).
void validate_loops(const Connectivity& conn, int genus, const std::vector<Loop>& loops);

/// One piece of the mesh cut along loops: its faces, genus, and the loop sides bounding it.
struct CutPiece {
  int faces = 0;
  int genus = 0;
  std::vector<std::pair<int, Side>> boundaries;  ///< (loop index, side facing this piece)
};
/// The pieces of the mesh cut along the loops (one piece: the loops do not separate the mesh).
/// \pre each loop is closed, simple and joined by edges, and the loops are disjoint.
std::vector<CutPiece> cut_pieces(const Connectivity& conn, const std::vector<Loop>& loops);

struct InitialFoliationOptions {
  /// Strips of different loops may share triangles (their values add up).  Off: each strip must
  /// be disjoint from the others, as the automatic loop searches require to keep room (all but
  /// the pants search's last fallback, loop_search.h).
  bool overlapping_strips = true;
};

/// validate_loops, then the strips and F(0) (ALGORITHM.md Sec. 2).  Each loop's strip is tried on
/// its left, then on its right side; a side whose strip shares no triangle with the earlier
/// loops' strips comes first.  Strips may share triangles: the loops are disjoint, so their dual
/// curves (each runs through its strip and can be drawn as close to its loop as wanted) are too,
/// and F(0) of the union is the sum of the loops' F(0).  Every face must end closed: a triangle whose three
/// corners are cut by three loops would start as a zero, and is refused.
/// \throw TopologyError if neither side of a loop gives a simple strip (one that does not come
/// back within one triangle of itself), or every simple one would leave such a triangle (or,
/// without overlapping_strips, shares a triangle with another strip).
InitialFoliation initial_foliation(const Connectivity& conn, int genus, const std::vector<Loop>& loops,
                                   const InitialFoliationOptions& opts = {});

}  // namespace hqd

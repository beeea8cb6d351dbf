// hqd/natural_coords.h -- natural coordinates u + i v of a harmonic foliation: the global
// conformal parameterization.
//
// Zhao, Wang & Wang, "Global Conformal Parameterization via an Implementation of Holomorphic
// Quadratic Differentials", Sec. 5 (5.2 natural coordinate, 5.3 u, 5.4 identical zeros, 5.5 v)
// and Algorithm 4, steps 2-5; ALGORITHM.md Sec. 5 (construction) and Sec. 6 (metrics).
//
// In:  a closed triangulation -- a mesh with its connectivity, or any connectivity with one
//      length per edge (e.g. an intrinsic Delaunay triangulation, intrinsic.h, which has no 3D
//      embedding and may join two vertices by several edges) -- a pole-free harmonic foliation F
//      (one value per edge, as returned by `foliate`) and its zeros (or, with
//      NaturalCoordsOptions::vertex_poles_as_cones, one whose vertex poles are taken as cone
//      points like the zeros, listed with them).
// Out: `NaturalCoordsResult`: per-corner UVs of the INPUT faces, the seam (input edges of the
//      cut graph), the transition z' = s z + c (s = +-1) of every seam arc, the zeros, metrics.
//
// Geometry comes only from the edge lengths: every face is laid out in its own plane by the law
// of cosines wherever a gradient, an area or a Jacobian is needed (the v solve, the anchor
// choice and relaxation, the metrics) and the cut's shortest paths use the lengths.  On an
// embedded mesh that is its 3D triangle up to a rigid motion, so the result is the same (to
// rounding) as with the 3D positions, which serve only to report ZeroPoint::position.  Edges
// are always found by index (face_edges, edge_faces, the stars), never by their two vertices.
//
// The stages, as implemented:
//  1. Working mesh.  Each zero face (strict triangle inequalities) is split 1-to-3 (on the
//     connectivity: 2 new faces, 3 new edges; input indices kept; OpenMesh's numbering) at a new
//     vertex p with the tripod values F(p, i) = x_i = (F_ij + F_ik - F_jk) / 2 (paper Fig. 15a):
//     p is a simple zero, the sub-triangles are closed (tight at p).  p is placed at the face's
//     "Gergonne point", barycentric (1/x_i : 1/x_j : 1/x_k): the unique point where the straight
//     cevians through the prong ends are concurrent (the prong of p towards edge ij meets it x_i
//     from i in transverse measure, so the cevian from k aims at that point).  The new edges get
//     their lengths from the barycentric point: |P - X_i|^2 = sum_k b_k |X_k - X_i|^2 -
//     sum_{k<l} b_k b_l |X_k - X_l|^2.  A zero face with
//     a tripod value below `zero_snap_tolerance` (F is not more accurate than that) is instead a
//     zero at that corner ("snapped"; the face, closed within that tolerance, is not split).
//  2. Cut graph (paper Def. 5.2): tree-cotree -- a shortest-path tree T (edge lengths) rooted at
//     a zero, a maximum dual spanning tree of the other edges weighted by the length of the loop
//     each closes (Erickson-Whittlesey), T plus the 2g left-over edges, pruned of degree-1
//     vertices except zeros.  Each tripod vertex p hangs on the cut by one edge, p - m, where m is
//     its *anchor*, a corner of its face (see 6).
//  3. u (Sec. 5.3): F integrated face by face across non-cut edges; in a closed triangle the
//     vertex at the tight corner lies between the other two; across a zero-valued edge the
//     gradient of u keeps its direction (the two far vertices lie on opposite sides in u).  Every
//     decision is read off F with the same tau as `classify`, never off accumulated sums, so the
//     integration sees the markers that placed the zeros.  Each cut arc gets u' = s u + c,
//     s = +-1, checked constant along the arc.
//  4. v, VMethod::Lsq (default): least-squares conjugate, min sum_t area_t |grad v - J grad u|^2
//     over the cut disk (J = +90 degree rotation about the face normal), each cut arc tied
//     exactly by u's sign, v' = s v + c_arc with c_arc free (eliminated exactly, not penalised;
//     the arcs' offsets stay consistent around every branch vertex), one value pinned (v's
//     constant, which the constraints leave free: a v carried over from an earlier solve,
//     stage 6, keeps that solve's).
//  4'. v, VMethod::Dual: the paper's Algorithm 3 (Sec. 5.5, 5.5.1, with Sec. 5.4's dual zeros).
//     The Hodge dual of F on each dual edge, with u's orientation: vt(L) - vt(R) =
//     alpha_ab (u_b - u_a) across edge a -> b (L the face holding a -> b), alpha the weights F is
//     harmonic for (`dual_weights`).  F coclosed at a regular vertex (A_up = A_down) is exactly
//     this 1-form closed around it, so it integrates on the dual of the cut disk.  The extended
//     mesh M^ce gives every vertex copy its whole 1-ring: the faces beyond the cut enter its chart
//     through each cut arc's transition of vt (u's sign s, offset the mean over the arc's edges
//     of vt(R) - s (vt(L) - step): the integral of the form across the cut).  Eq. 2: v of a
//     vertex copy is the mean of vt over the input faces of its ring.  At an odd zero (a simple
//     zero vertex, a tripod vertex) the ring does not close -- once around, vt -> -vt + c -- and
//     v is the fixed point c / 2: the dual zero that Sec. 5.4 places on the primal zero (for a
//     simple zero vertex this is the paper's dual tripod, (A1 + A2 - A3) / 2 from the dual vertex
//     between sectors 1 and 2).  Deviations, each for a reason:
//       - the 1-form is integrated in the least-squares sense over the uncut edges (the nearest
//         exact form): F is coclosed only to the diffusion's tolerance, so a path integral would
//         depend on the path; for a closed form the two are the same;
//       - tripod edges carry no dual flux (alpha = 0) instead of the cotangent weights of the
//         split triangles: F is harmonic for the input alpha, and with the sub-triangles' own
//         weights the form would not be closed at the three corners of every zero face; so the
//         three sub-triangles are one dual vertex, the dual integration is the input mesh's, and
//         a face zero's v is vt of its face (the fixed point above);
//       - the arcs' v offsets are fitted (mean of v_right - s v_left): the dual v is not exactly
//         seamless, and `metrics.seam_transition_error_max` reports how far it is (measured 2e-10
//         of the UV diagonal on the torus with F to 1e-12; 8e-5 to 7e-4 on genus 2-3 with F to
//         1e-6; it follows `dual_closure_residual`, how far F is from coclosed, and the zeros,
//         where Eq. 2 and the fixed point only approximate the cone).
//     Merges and anchors (5, 6) are decided as for lsq (the anchors on its exact v, of the merged
//     problem where zeros merged); the dual v then uses
//     the same cut, anchors and output stage, with the transport around anchors not checked
//     (the slits' two sides agree only to the dual's seam error; they are snapped).
//  5. Coincident zeros.  Two zeros whose natural coordinates coincide -- the supports share an
//     input vertex x (corners of two zero faces, or a zero face and a zero vertex at its corner)
//     and their UVs, carried around x into one chart, agree within `coincidence_tolerance` of the
//     UV diagonal -- are one zero of the quadratic differential seen twice: a double zero split
//     by the discretization, the two sitting on one critical leaf with a saddle connection of
//     length 0 between them.  The holonomy forces this exactly (to ~1e-16): when u's seam signs
//     are orientable outside a disk holding the two simple zeros, the translation part of the
//     holonomy around that disk, 2 (P2 - P1), must vanish.  Being forced by the seam
//     constraints alone, a coincidence holds for every v that meets them, so it is found on
//     one such v (pseudo-random, no solve), and v is solved once, on the merged problem.
//     Placed on two different anchors they collapse the faces between them (qc_max 3e13).  So a
//     group of coincident zeros becomes one zero of the summed index (`output_zeros`) at one
//     input vertex: the zero vertex of the group
//     if it has one, else the common corner of its zero faces nearest to it in the flat metric
//     (smallest tripod values).  The members' tripod vertices move to the one point where their
//     prongs meet (on the shared edge (a, b), x_a from a; or the zero vertex: their barycentric
//     coordinates, hence the tripod edges' lengths), the sub-triangles between that point and
//     the edge (or vertex) have zero area in the flat metric and get no lsq energy, and all
//     members hang on the group's vertex, so the output cut passes through it.
//     Two or more zero VERTICES joined by input edges whose two ends coincide in natural
//     coordinates (within `coincidence_tolerance`, compared in the chart of a face of the edge;
//     F on the edge is then ~0 too, but F ~ 0 alone is only a saddle connection along a leaf,
//     possibly of positive length in v) are such a group as well, and so are zeros at one vertex
//     (a face zero snapped to a corner that is a zero vertex).  It sits at a member joined to
//     every other one by such an edge -- among those, one holding a snapped face zero (which
//     must stay at a corner of its face), then the one of highest valence (then the lowest
//     index), whose ring has the most edges to wrap the merged cone.  Every other member hangs on
//     the cut by that edge only (its other spokes are never cut), exactly like a tripod vertex on
//     its anchor: across the slit the transition is the rotation about its UV, the faces of the
//     edge are segments in the flat metric and get no lsq energy, the copies of the group's
//     vertex on both sides hold the group's UV, and the edge is not a seam edge of the output.
//     The hanging vertex is then a regular vertex of the map with one chart; it sits on the
//     group's point in natural coordinates, so the relaxation of stage 6 always moves it (also
//     with anchor_relax_rings = 0), which opens the faces of its edge.  Clusters that cannot be
//     merged (two zero vertices with zero faces, zero faces sharing no free vertex, zero vertices
//     none of which is joined to all the others, a snapped face zero that would leave its face)
//     are named in `warnings`.
//  6. Output on the input mesh.  The seam is the cut minus the edges p - m (and the edges of
//     hanging zero vertices, 5).  A linear triangle
//     cannot hold the cone point of a zero in its interior (the 3 pi cone of a simple zero): the
//     sub-triangles' corners at the anchor m do NOT agree (they differ by the point reflection
//     about p's UV).  So the output moves each face zero (each group) onto its anchor: every
//     corner at m takes the UV of p, carried into that corner's chart by the seam transitions
//     (around m they compose to the reflection about p, which fixes p, so this is exactly
//     consistent); the copies of m on both sides of each member's slit hold the group's UV
//     exactly (one value per copy, the mean of the members' UVs there).  A split face (m, j, k)
//     maps onto the image of its sub-triangle (p, j, k); other corners keep their natural
//     coordinates.  The anchor of a single face zero is the corner (not holding another zero)
//     whose choice flips fewest and distorts least the faces around the face's corners (start:
//     the smallest tripod value), chosen on the exact v.  Stages 2-4 then run again on the
//     anchors chosen (the tripod edge on the cut changes, and with it the charts); the lsq
//     problem is the same, so v is carried into the new charts instead of solved again
//     (`reuse_v_solve`).  Then the UVs within `anchor_relax_rings` rings of each anchor
//     (and of each merged group of zero vertices; its hanging vertices always) are relaxed conformally (LSCM energy, zeros and the outside fixed, seam transitions kept
//     exactly).  With lsq the result is exactly seamless on the input mesh: across every
//     non-seam edge the two faces have bit-identical (u, v) at each endpoint; across every seam
//     edge uv' = s uv + c (up to the closedness residual of F, ~1e-12).  With the dual v the
//     first holds, the second only to its seam error.
//
// Known limits (measured, see tests/cpp/test_natural_coords.cpp): K - 1 is the O(h)
// interpolation error of any piecewise-linear map (on make_torus(64, 32) the exact conformal map
// sampled at the vertices has qc_mean 1.0414, and this map matches it); zeros that are much
// closer in the flat metric than the mesh resolves (pairs and clusters on one critical leaf)
// flip or squeeze a few faces between them.  A merged double zero on an edge (a, b) is moved to
// a; b lies "behind" the cone as seen from a, and the two faces on the edge cannot both wrap it
// (a 4 pi cone needs each ring edge to subtend < pi): on the procedural genus-2 surface one of
// them flips (its cone angle in the output is 2 pi plus that fold, not 4 pi); the anchor
// relaxation, linear with the outside fixed, does not untangle it.  The same holds for two
// merged zero vertices: on the flipped genus-2 surface of the tests one face at the merged zero
// folds (angle sum 2 pi), against two collapsed faces (qc_max 3e15) unmerged.

// Conventions:  corner i of face f is conn.face_vertices[f][i].  UV units: u is in the units of
// F (a loop of weight w has u-period w).  Orientation: the map preserves the faces' orientation
// (v is mirrored only if most faces came out negative).
#pragma once

#include "hqd/foliation.h"
#include "hqd/mesh.h"

#include <array>
#include <string>
#include <vector>

namespace hqd {

enum class VMethod {
  Lsq,   ///< least-squares conjugate with u's seam signs imposed exactly: seamless (default)
  Dual,  ///< the paper's Algorithm 3 (Hodge dual on the extended dual mesh, Eq. 2): not exactly seamless
};

struct NaturalCoordsOptions {
  VMethod v_method = VMethod::Lsq;
  double consistency_tolerance = 1e-7;  ///< SolverError above this residual of the u integration or
                                        ///< of a seam transition, relative to max F
  double zero_snap_tolerance = 1e-9;  ///< a zero face whose smallest tripod value is below this
                                      ///< (relative to max F) is a zero at that corner: F is only
                                      ///< that accurate, and splitting it would give a sliver
  int anchor_relax_rings = 2;  ///< conformal relaxation of the UVs within this many rings of each
                               ///< face zero's anchor (0: none; the moved anchors as they are)
  std::vector<int> uncut_edges;  ///< input edges the seam avoids (e.g. diagonals a caller added to
                                 ///< split quads): the cut's trees avoid them; one is cut only if
                                 ///< no other edge closes the disk (the metrics then show its seam)
  /// Optional: a fill-reducing order of the vertices (position per vertex), e.g. the diffusion's
  /// (DiffusionResult::elimination_order, the same vertex graph): the v solve takes its columns in
  /// that order instead of ordering them itself (METIS, about two thirds of its time at 30k).
  std::vector<int> vertex_order;
  bool merge_coincident_zeros = true;  ///< zeros with the same natural coordinates become one zero
                                       ///< at one input vertex (false: the old behaviour, which
                                       ///< collapses the faces between their anchors)
  /// One v solve where there were two (stages 4-6).  The coincidences of stage 5 are found on
  /// some v that meets the seam constraints (they force them, whatever the energy), and v is
  /// solved once the merges are known; where the output stage then moves single face zeros to
  /// other anchors, the coordinates are computed again in the new cut's charts with that v
  /// carried over chart by chart (the same lsq problem, so the same minimiser; checked on every
  /// corner, else solved again).  false: v solved on the unmerged problem first, the anchors
  /// chosen on it, and solved again after any merge or anchor move (for comparison).
  bool reuse_v_solve = true;
  double coincidence_tolerance = 1e-9;  ///< "the same natural coordinates": within this fraction of
                                        ///< the UV bounding-box diagonal of the v the decision is
                                        ///< made on (they agree to ~1e-15).  With reuse_v_solve that
                                        ///< v is a pseudo-random one that meets the seam constraints,
                                        ///< so only coincidences they force are found, and this only
                                        ///< absorbs rounding
  std::vector<double> dual_weights;  ///< VMethod::Dual: #E Hodge-star weights alpha, the ones F is
                                     ///< harmonic for (FoliateResult::alpha); empty: cotangent
                                     ///< weights, non-positive ones clamped as `foliate` does by default
  /// Vertex poles of F (index +1, one prong: a leaf ends there) are taken like the zeros: a
  /// branch point of u (once around, u -> -u + c), a leaf of the cut, a cone point of the map of
  /// angle (2 - 1) pi = pi; they must then be listed in `zeros` with the zeros.  A foliation the
  /// diffusion left with poles is not harmonic (Sec. 4), so the map is conformal away from the
  /// cone points but has more of them than 4g - 4.  false: poles are refused (InvalidInput).
  /// Pole faces (broken triangle inequalities) and vertex poles of index 2 or more (u extremal
  /// there) are always refused.  A pole merged with a coincident simple zero (stage 5) gives an
  /// output zero of index 0: a regular point of the map.
  bool vertex_poles_as_cones = false;
};

/// Quality of a UV map on a mesh (ALGORITHM.md Sec. 6).  K = s1 / s2 of each face's Jacobian
/// (the triangle in its own plane, laid out from its edge lengths -> UV).
struct UvMetrics {
  double qc_mean = 0.0;  ///< area-weighted mean of K (1 is conformal; areas from the edge lengths)
  double qc_p95 = 0.0;   ///< 95th percentile of K over faces (unweighted, nearest rank)
  double qc_max = 0.0;
  int flipped_faces = 0;  ///< faces with a negative Jacobian determinant, after the orientation vote
  int seam_edges = 0;
  double seam_length_ratio_max = 1.0;      ///< max over seam edges of longer / shorter UV length of its two sides
  double seam_transition_error_max = 0.0;  ///< max |z' - (s z + c)| over seam corners / UV bounding-box diagonal
  double area_distortion = 0.0;            ///< std. dev. over faces of log(uv area / area), totals normalised
};

/// One arc of the seam: a maximal path of seam edges between branch vertices or zeros.
/// Side convention: for edges[i], the *left* face is the input face holding the half-edge
/// vertices[i] -> vertices[i+1]; at both endpoints, uv(right face) = sign * uv(left face) + offset.
struct SeamArc {
  std::vector<int> vertices;  ///< input vertices along the arc (vertices.size() == edges.size() + 1)
  std::vector<int> edges;     ///< input edges, edges[i] joins vertices[i] and vertices[i+1]
  int sign = 1;               ///< +1: translation; -1: rotation by 180 degrees
  std::array<double, 2> offset{0.0, 0.0};  ///< c = (c_u, c_v)
};

/// A zero of the foliation (a zero of the quadratic differential).
struct ZeroPoint {
  bool in_face = false;  ///< a zero face (split by the tripod rule) rather than a zero vertex
  int face = -1;         ///< input face (in_face), else -1
  int vertex = -1;       ///< input vertex the seam uses for it: the zero itself, the face's anchor
                         ///< (merged: the group's vertex), or (snapped) the corner it sits at
  bool snapped = false;  ///< in_face, but a tripod value is below zero_snap_tolerance: treated as a
                         ///< zero at corner `vertex` (the face is not split)
  int index = -1;        ///< -1 simple zero, -2 double zero, ...; +1 a pole (vertex_poles_as_cones)
  std::array<double, 3> barycentric{1.0, 0.0, 0.0};  ///< in_face: Gergonne rule (snapped: 1 at
                                                     ///< `vertex`; merged: the point where the
                                                     ///< group's prongs meet, see stage 5), in
                                                     ///< corner order of conn.face_vertices[face]
  std::array<double, 3> tripod{0.0, 0.0, 0.0};       ///< in_face: tripod values x_i per corner
  std::array<double, 3> position{0.0, 0.0, 0.0};     ///< position from the vertex positions given (the
                                                     ///< vertex, or barycentric in the face; merged
                                                     ///< zero vertices: the group's vertex)
  std::array<double, 2> uv{0.0, 0.0};  ///< the zero's UV (in the chart of `face`, or of one corner of `vertex`)
  int output_zero = -1;  ///< index into NaturalCoordsResult::output_zeros of the zero of the map it is part of
};

/// A zero of the output map: an input vertex where one zero, or several coincident ones merged,
/// sit (the cone point of the flat metric |du + i dv|, cone angle (2 - index) pi).
struct OutputZero {
  int vertex = -1;           ///< input vertex (on the seam)
  int index = -1;            ///< sum of the members' indices (-2 for two simple zeros merged; +1 a pole
                             ///< taken as a cone, 0 a pole merged with a simple zero: a regular point)
  std::vector<int> members;  ///< indices into NaturalCoordsResult::zeros, ascending
  std::array<double, 2> uv{0.0, 0.0};  ///< its UV in the chart of one corner of `vertex`
};

/// Topology of the mesh cut open along a set of edges.
struct CutCheck {
  int euler_characteristic = 0;  ///< V' - E' + F of the cut mesh (1 for a disk)
  int components = 0;            ///< face components across uncut edges
  bool is_disk() const { return components == 1 && euler_characteristic == 1; }
};

struct NaturalCoordsResult {
  std::vector<std::array<std::array<double, 2>, 3>> corner_uv;  ///< #F x 3 corners, (u, v)
  std::vector<int> seam_edges;        ///< input edges on the cut, ascending
  std::vector<int> seam_arc_of_edge;  ///< #E: index into seam_arcs, or -1 off the seam
  std::vector<SeamArc> seam_arcs;
  std::vector<ZeroPoint> zeros;       ///< in the order of the `zeros` argument
  std::vector<OutputZero> output_zeros;  ///< the zeros of the map: coincident zeros merged (indices sum to 4 - 4g)
  std::vector<std::string> warnings;     ///< e.g. coincident zeros that could not be merged
  UvMetrics metrics;
  CutCheck cut;                       ///< the input mesh cut along seam_edges (a disk)
  // Diagnostics of the working mesh (input + tripod vertices).
  int working_vertices = 0;
  int working_faces = 0;
  double u_integration_residual = 0.0;  ///< max | |u_a - u_b| - F_ab | over working edges in the disk / max F
  double u_transition_error = 0.0;      ///< max |u' - (s u + c)| over working cut corners / max F
  double anchor_shift_max = 0.0;        ///< max UV distance an anchor corner moved (to its zero) / UV
                                        ///< diagonal, before the relaxation
  double dual_closure_residual = 0.0;   ///< VMethod::Dual: max |vt_L - vt_R - alpha du| over uncut
                                        ///< working edges / max |alpha du| (0 for lsq)
  int v_solves = 0;                     ///< lsq v systems factorized (1, or 2 with reuse_v_solve off
                                        ///< or a carried-over v that failed its checks)
};

/// Natural coordinates of F, written on the input mesh.
/// The overload below with lengths = edge_lengths(mesh, conn) and positions = the mesh's points
/// (the 3D faces' triangle inequalities are not checked).
/// \param mesh   the closed input mesh (the one F lives on)
/// \param conn   build_connectivity(mesh)
/// \param F      #E foliation values, valid on every face, no poles (a `foliate` result)
/// \param zeros  the zeros of F, e.g. FoliateResult::singularities.zeros; must equal what
///               classify(conn, F, tau) finds (with opts.vertex_poles_as_cones: its zeros and
///               its poles)
/// \param tau    tight-corner / zero-value tolerance used for F (FoliateResult::tau)
/// \pre mesh closed manifold of genus >= 1; F finite, >= 0 and valid; no poles (see
///      NaturalCoordsOptions::vertex_poles_as_cones).
/// \throw InvalidInput on sizes that do not match, a non-finite or invalid F, poles, zeros that
///        do not match F, a degenerate (all-zero) zero face, a negative coincidence_tolerance,
///        or (VMethod::Dual) dual_weights of the wrong size or not positive and finite.
/// \throw SolverError if the cut is not a disk, the integration or a seam transition is not
///        consistent within opts.consistency_tolerance, merged zeros do not coincide (lsq), the
///        solve fails, or a UV would be NaN or infinite or a UV face degenerate.
NaturalCoordsResult natural_coordinates(const TriMesh& mesh, const Connectivity& conn, const std::vector<double>& F,
                                        const std::vector<Singularity>& zeros, double tau,
                                        const NaturalCoordsOptions& opts = {});

/// Natural coordinates of F on a triangulation given by its connectivity and edge lengths (e.g. an
/// intrinsic Delaunay triangulation, which may have several edges between two vertices).
/// positions: #V points, used only to report ZeroPoint::position (a zero inside a face: the
/// barycentric combination of its corners).
/// \param conn     closed manifold, every vertex star complete (mesh.h layout); no self-loops
/// \param lengths  #E edge lengths, positive, each face a strict triangle
/// F, zeros, tau, opts: as above (corners, seam, UVs all refer to conn's faces and edges).
/// \throw InvalidInput as above, and on lengths or positions of the wrong size, a length that is
///        not positive and finite, a self-loop, or a face violating the triangle inequality.
/// \throw SolverError as above.
NaturalCoordsResult natural_coordinates(const Connectivity& conn, const std::vector<double>& lengths,
                                        const std::vector<std::array<double, 3>>& positions,
                                        const std::vector<double>& F, const std::vector<Singularity>& zeros,
                                        double tau, const NaturalCoordsOptions& opts = {});

/// Euler characteristic and face components of `conn` cut along the edges with cut[e] != 0.
/// \pre cut.size() == conn.n_edges.  \throw InvalidInput if it is not.
CutCheck check_cut(const Connectivity& conn, const std::vector<char>& cut);

/// Metrics of per-corner UVs on `mesh` with the given seam arcs (ALGORITHM.md Sec. 6).
/// \param corner_uv  #F x 3 corners; \param arcs the seam (SeamArc side convention).
/// Does not change corner_uv; the orientation vote only decides which sign counts as flipped.
/// \throw InvalidInput on sizes that do not match; SolverError on a degenerate UV face or a
///        non-finite UV.
UvMetrics uv_metrics(const TriMesh& mesh, const Connectivity& conn,
                     const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv,
                     const std::vector<SeamArc>& arcs);

/// The same metrics on a triangulation given by its connectivity and #E edge lengths (each face
/// laid out in its own plane from its lengths; uv_metrics(mesh, ...) is this with the mesh's
/// edge lengths).  \throw InvalidInput on sizes that do not match; SolverError on a face
/// degenerate in its lengths or in UV, or a non-finite UV.
UvMetrics uv_metrics(const Connectivity& conn, const std::vector<double>& lengths,
                     const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv,
                     const std::vector<SeamArc>& arcs);

}  // namespace hqd

// hqd/pipeline.h -- the one-shot call: mesh + loops -> harmonic foliation, with a report.
//
// Zhao, Wang & Wang, Sec. 4 (three-step diffusion) on the closed foliation of Sec. 4.2.
//
// In:  a closed manifold mesh of genus >= 1 (see mesh_io.h) and an admissible set of loops.
// Out: `FoliateResult`: the harmonic foliation, its zeros and poles, timings and warnings.
// Weights.  `Triangulation::Clamp` diffuses on the input triangulation and raises
// non-positive cotangent weights to `min_cotan_weight_ratio` times the mean absolute weight (the
// negative ones are counted in the warnings, FoliateResult::clamped_edges counts all); on a
// mesh far from Delaunay the negative ones break the energy's convexity.
// `Triangulation::IntrinsicDelaunay` diffuses on the intrinsic Delaunay triangulation
// (intrinsic.h; paper Sec. 5.7), where every weight is non-negative except at edges whose flip
// was refused (they are clamped the same way): F(0) is built on the input
// (where the loops are edges), carried across the flips, diffused, and carried back with the
// exact inverse flips, so the result lives on the input's edges while the energy and
// `working_singularities` are the intrinsic ones.  Carried back onto a non-Delaunay input, a
// zero can come out as a pole beside several simple zeros (the input edges' transverse measures
// are not |du| where u is not monotone along them; docs/algorithm-notes.md Sec. 7), so the poles
// that count (the warnings, the report) are the working triangulation's, and parameterize()
// computes the natural coordinates there and writes them back onto the input (uv_transfer.h).
// On a Delaunay input no flip is made and the result is bit-identical to Clamp.
// Coarse to fine (`coarse_to_fine`, Fast only): where the input is a 1-to-4 midpoint split of a
// coarser mesh (subdivision.h), the loops' dual curves are restricted to it (restrict_curve),
// their F(0) diffused there (recursively, down to
// 200 vertices, on each coarse input triangulation with clamped weights), prolonged back onto
// the input's edges and carried to the working triangulation; the run starts there instead of
// from F(0), skips stages 1 and 2 if the start is pole-free there, and stops at 1/100 of the
// step tolerance; a run that then misses the requested rule or keeps a pole is redone from F(0).
// The pole repair's class floors stay those of F(0).  The same class, so the same foliation
// (tests/cpp/test_subdivision.cpp); 3 to 8 times faster at 30k vertices, 21 times at 125k
// (docs/benchmarks.md, "Coarse to fine").  Any other mesh (and the coarsest split mesh) is
// coarsened intrinsically instead (`coarse_intrinsic`; coarsening.h): edge flips and
// valence-3 vertex removals that carry F(0) and each loop's crossings exactly, levels of a
// quarter of the vertices down to 200, each diffused from the one below, prolonged back.  Values
// carried across flips can show pole-zero pairs on one leaf, and a coarse run can leave a pole
// stuck, so a start with poles runs stages 1 and 2 within 6 rings of them
// (DiffusionOptions::start_region); a pole they leave is taken away by a few Whitehead moves
// where that can be done (pole_escape.h, `escape_start_poles`).  No run from a coarse start
// makes a pole repair (its disk can change the class where it cannot tell leaves apart,
// pole_repair.h): one that keeps a pole tries the next coarsening, and after the last it
// is redone from F(0) as before (tests/cpp/test_coarsening.cpp, docs/algorithm-notes.md Sec. 14).  The start is computed once per call (Auto's clamped redo
// reuses it).  `coarse_levels` reports it.
// `Triangulation::Auto` (the default) is IntrinsicDelaunay; when its diffusion leaves poles it
// is redone as Clamp, and the clamped run is returned if it has no pole, or if only its poles
// can be cone points of the map (poles_can_be_cones; parameterize.h) while the intrinsic run's
// cannot (auto_keeps_clamped), else the intrinsic one, the more conformal, with a warning.  Measured on the shared meshes (docs/algorithm-notes.md Sec. 7), the intrinsic
// triangulation is the more conformal wherever the input is far from Delaunay (genus3_7k
// qc_mean 1.27 -> 1.06); on slivers (intrinsic weights down to 1e-5) its diffusion can stall
// with poles where the clamped one does not.
#pragma once

#include "hqd/diffusion.h"
#include "hqd/foliation.h"
#include "hqd/intrinsic.h"
#include "hqd/loops.h"
#include "hqd/mesh.h"
#include "hqd/mesh_io.h"

#include <string>
#include <vector>

namespace hqd {

enum class Triangulation {
  Auto,               ///< IntrinsicDelaunay, or Clamp where only that is pole-free (default; see below)
  IntrinsicDelaunay,  ///< diffuse on the intrinsic Delaunay triangulation, carry the result back
  Clamp,              ///< diffuse on the input triangulation, non-positive weights clamped
};

struct FoliateOptions {
  DiffusionOptions diffusion;      ///< method, tolerance, cap, progress
  Triangulation triangulation = Triangulation::Auto;
  IntrinsicOptions intrinsic;
  double min_cotan_weight_ratio = 1e-3;  ///< cotangent weights that are not positive are raised to this times the mean absolute weight
  /// Solver Fast: where the mesh is a 1-to-4 split of a coarser one, restrict the loops to it,
  /// diffuse there first (recursively, on each coarse input triangulation with clamped weights)
  /// and start from that foliation, prolonged (subdivision.h), instead of F(0) (see above).
  /// Same class; a start that fails (poles, unconverged) is dropped and F(0) used.  gen:2:17 split twice (31k vertices): 0.85-1.03 s
  /// against 6.9 s (docs/benchmarks.md).
  bool coarse_to_fine = true;
  /// With coarse_to_fine, on a mesh that is no such split: coarsen it intrinsically (edge flips
  /// and valence-3 vertex removals that carry the class exactly, coarsening.h) and start from
  /// the coarse levels' foliation the same way.  gen:2:70 (29,771 vertices): see
  /// docs/benchmarks.md.
  bool coarse_intrinsic = true;
  /// With coarse_intrinsic: coarsenings tried in turn (level ratios 1/4, 0.35, 0.15, 0.3; at
  /// most 4) while the run from a start ends with a pole, before F(0).  Every attempt is a start
  /// of the same class; only where pole-zero pairs are carried changes.  A coarsening that gives
  /// no start ends the attempts.  Values below 1 mean 1 (coarse_to_fine = false: none).
  int coarse_attempts = 4;
  /// A run from a start takes the poles its stages 1 and 2 leave away where a few Whitehead
  /// moves can, the energy allowed to rise on the way (pole_escape.h: class-preserving), before
  /// it is given up on them.  False: given up on any pole (for comparison).
  bool escape_start_poles = true;
};

struct FoliateResult {
  Connectivity conn;                 ///< of the input mesh (the result's values live on its edges)
  std::vector<double> alpha;         ///< #E weights the diffusion used (intrinsic ones by default)
  int clamped_edges = 0;             ///< weights raised to the floor
  int input_non_delaunay_edges = 0;  ///< input edges with a negative cotangent weight
  bool intrinsic = false;            ///< the diffusion ran on `working`
  IntrinsicTriangulation working;    ///< the intrinsic Delaunay triangulation (if intrinsic)
  std::vector<double> working_values;     ///< #E the foliation on `working` (if intrinsic)
  Classification working_singularities;  ///< of working_values on `working` (if intrinsic)
  std::vector<PreparedLoop> loops;
  std::vector<double> initial;       ///< #E F(0) on the triangulation the diffusion ran on
  /// Per loop, the edges of that triangulation its dual curve crosses an odd number of times:
  /// its rungs, carried across the flips (the class test's odd sets, pole_repair.h).
  std::vector<std::vector<int>> loop_odd_edges;
  DiffusionResult diffusion;         ///< values carried back onto the input's edges; energy on `working`
  Classification singularities;      ///< of the final foliation on the input mesh
  double tau = 0.0;                  ///< absolute tight/zero tolerance used
  int coarse_levels = 0;             ///< coarse meshes solved for the start (coarse_to_fine)
  /// Coarse starts were made but every run from one ended with a pole (or the start was not
  /// valid on the working triangulation), so the diffusion was redone from F(0): the result is
  /// the run from F(0), and only the time spent on the starts is lost (not a warning).
  bool coarse_redone = false;
  int coarse_attempts = 0;           ///< coarse starts the diffusion ran from (the last one kept, unless redone)
  double seconds_total = 0.0;
  /// Of which the coarse starts (coarsening and coarse runs; 0 if cached): the time this thread
  /// spent on them, so a later attempt's start computed on a second thread while the run from
  /// the one before went on counts only for the wait, if any.
  double seconds_start = 0.0;
  double seconds_intrinsic = 0.0;  ///< the intrinsic Delaunay flips and carrying F(0) and the start there
  double seconds_diffusion = 0.0;  ///< the run on the working triangulation (from the start, and a redo)
  std::vector<std::string> warnings;
};

/// \pre report describes mesh (check_soup) and require_parameterizable(report) passed.
/// \throw InvalidInput / TopologyError for bad loops, Cancelled from the progress callback.
FoliateResult foliate(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                      const FoliateOptions& opts = {});

/// Whether the poles `foliate` left can be cone points of the map (parameterize.h,
/// PolePolicy::Cones): the diffusion converged and every pole is a vertex of index +1 (one
/// prong).  True when there is no pole.  Counted on the triangulation the diffusion ran on.
bool poles_can_be_cones(const FoliateResult& r);

/// `Triangulation::Auto`'s choice, once its intrinsic run has left poles and it has redone the
/// diffusion on the input triangulation with clamped weights: whether the clamped run is kept.
/// Yes if it leaves no pole, or if only its poles can be cone points (poles_can_be_cones) while
/// the intrinsic run's cannot; otherwise the intrinsic run, on positive weights and so the more
/// conformal map, stays, even where the clamped one has fewer poles (wheel_28k's tunnels: both
/// runs' poles can be cones, and the intrinsic one is kept).
bool auto_keeps_clamped(const FoliateResult& intrinsic, const FoliateResult& clamped);

/// Pole relief, for loops whose weights are the library's choice (automatic loops, weight 1
/// each), never for a caller's.  Every choice of weights has its own harmonic foliation
/// (Hubbard-Masur; the paper's Theorem 5.2), so where the diffusion converges but leaves vertex
/// poles (stuck one-prong points beside a loop: wheel_28k's handles leave 2 within 4 rings of
/// the loop round its rim band, docs/algorithm-notes.md Sec. 3), the weight of the loop nearest
/// each pole is multiplied by `factor` and the diffusion run again, at most `rounds` times.
struct PoleRelief {
  int rounds = 1;        ///< reruns at most; 0 turns the relief off
  double factor = 0.25;  ///< in (0, 1): each round's weight multiplier for the loops nearest the poles
};

/// foliate(), then the pole relief above while the run converged with vertex poles only
/// (poles_can_be_cones) and rounds are left.  The first pole-free run is returned, `loops`
/// updated to the weights it used, with a warning first in its list naming the loops lowered;
/// if no round gives one, the first run, with `loops` unchanged.  A loop's nearest pole is
/// counted in edges of the input mesh (ties: the lower loop index).  `seconds_total` counts
/// every run made.  \throw InvalidInput if rounds > 0 and factor is not in (0, 1), and as foliate().
/// A rerun reports its progress with its stages named "rerun " + the stage
/// ("rerun stage3"), so a progress display can say why the stages start again.
FoliateResult foliate_with_pole_relief(const TriMesh& mesh, const MeshReport& report, std::vector<Loop>& loops,
                                       const FoliateOptions& opts = {}, const PoleRelief& relief = {});

/// Position of a singularity: the vertex, or the face's centroid.
std::array<double, 3> singularity_position(const TriMesh& mesh, const Connectivity& c, const Singularity& s);

}  // namespace hqd

// hqd/diffusion.h -- from a closed foliation to a harmonic one by Whitehead moves.
//
// Zhao, Wang & Wang, Sec. 4.2-4.5, Algorithms 1 and 2; ALGORITHM.md Sec. 4.
//
// In:  connectivity, positive edge weights alpha (#E), a valid foliation F(0) (#E), typically
//      the closed one of loops.h.
// Out: a Whitehead-equivalent foliation of (locally) minimal Dirichlet energy sum alpha F^2.
//      `ThreeStep` (the paper's method) avoids the extra poles that the `Gtp` baseline
//      (Gortler-Thurston-Palmer) can get stuck with.
//
// Convergence: the diffusion stops when no vertex has an optimal move whose unclipped step
// -G/W exceeds `tolerance` times the largest loop weight (-G is the energy gradient along the
// move, W the vertex's weight sum).  This is a relative residual of the coclosedness condition
// (the paper's Eq. 1).  After `max_moves` moves it stops with converged = false; the foliation
// returned is valid either way (moves never break a triangle inequality).
//
// Solvers: `Whitehead` is the paper's method, every stage by single-vertex optimal moves.
// `Fast` (fast_diffusion.h, the default) runs the same three stages but lets sparse solves of
// the energy, with the foliation's combinatorics fixed, do the smoothing that costs Whitehead
// thousands of moves per vertex; local Whitehead moves still do every change of combinatorics
// (zeros, critical moves, the pole guard).  It stops by the same rule and reaches the same
// foliation (tests/cpp/test_fast_diffusion.cpp; docs/benchmarks.md).
#pragma once

#include "hqd/foliation.h"
#include "hqd/mesh.h"

#include <functional>
#include <string>
#include <vector>

namespace hqd {

enum class DiffusionMethod {
  ThreeStep,  ///< the paper's Algorithm 2: constrained step, foliation graph, free step
  Gtp,        ///< the baseline: a max-heap of gradients, every move allowed
};

enum class DiffusionSolver {
  Whitehead,  ///< the paper's single-vertex Whitehead moves in every stage (bit-identical to before)
  Fast,       ///< ThreeStep only: sparse solves plus local Whitehead moves (fast_diffusion.h)
};

enum class FastFactorization {
  Auto,        ///< EigenLdlt (measured faster here, docs/benchmarks.md)
  EigenLdlt,   ///< Eigen's SimplicialLDLT with AMD ordering
  Cholmod,     ///< SuiteSparse CHOLMOD supernodal LLT if built in (libsuitesparse-dev), else EigenLdlt
};

/// Knobs of the Fast solver (fast_diffusion.h explains each step).
struct FastDiffusionOptions {
  long long sweep_moves = 0;      ///< stage 1: Whitehead moves per sweep between solves; 0: #V
  int max_sweeps = 100000;        ///< stage 1: sweeps before stage 2 starts regardless
  double warm_tolerance = 1e-2;   ///< Whitehead stage 3 runs to this relative step before the first solve
  long long repair_moves = 0;     ///< Whitehead moves per repair round; 0: max(1000, #V)
  int max_rounds = 200;           ///< solve + repair rounds before falling back to plain Whitehead moves
  int max_pin_rounds = 30;        ///< re-solves per round with the blocking vertices pinned
  int local_rounds = 3;           ///< rounds between two whole-mesh solves that solve only the vertices
                                  ///< still moving and `local_rings` rings around them (a patch of
                                  ///< half the mesh or more is solved whole); 0: none.  They count
                                  ///< in max_rounds, and always use SimplicialLDLT
                                  ///< (gen:2:129, 100k vertices: 51 s -> 23 s; docs/benchmarks.md)
  int local_rings = 8;            ///< rings of neighbours added around the moving vertices
  bool first_round_patch = true;  ///< the first round too solves a patch if few vertices still move
                                  ///< before it (after stage 1's last solve); false: it solves the
                                  ///< whole mesh (for comparison; the route, and so the zeros a
                                  ///< loose tolerance ends with, can differ; docs/benchmarks.md)
  FastFactorization factorization = FastFactorization::Auto;
  bool fallback = true;           ///< redo with the Whitehead solver if Fast ends with a pole or
                                  ///< unconverged, on a mesh of at most fallback_max_vertices
  int fallback_max_vertices = 20000;  ///< larger: the Fast result is returned as it is (unconverged,
                                      ///< or with the poles the repair left; the paper's method
                                      ///< does not finish there either: wheel_28k)
  bool move_zero_spoke_vertices = true;  ///< regular vertices with zero spokes move in the solves
                                         ///< (false: they stay fixed, as before; for comparison)
  bool absorb_stuck_poles = true;  ///< DiffusionOptions::absorb_stuck_poles for Fast's Whitehead moves
  int pole_repair_passes = 8;      ///< stage 3 ended with poles: replace a disk around each
                                   ///< (pole_repair.h) and run the rounds again, at most this
                                   ///< often (after max_rounds, only while a pass removes
                                   ///< poles); 0: never
  /// Return as soon as stage 2 ends with a pole (unconverged, the values stage 2 left), for a
  /// run that is given up on a pole: from a coarse start, with no pole repair, stage 3 never
  /// removed a pole stages 1 and 2 had left (31 runs from starts measured, 13 with poles: the
  /// poles after stage 2 were those at the end every time; docs/benchmarks.md).  Such a return
  /// makes no pole repair and no fallback, whatever those options say.
  bool stop_at_stage2_poles = false;
  /// Before that (and before stage 3), take the poles stage 2 left away where a few Whitehead
  /// moves can, the energy allowed to rise on the way (pole_escape.h; class-preserving).  For
  /// the runs from coarse starts, whose poles sit beside zeros a flip put there.
  bool escape_stage2_poles = false;
  /// The whole-mesh solves' fill-reducing order, computed before the call by
  /// fast_elimination_order on the connectivity diffused on (the working triangulation, for
  /// foliate(): the pipeline does this itself, on another thread), as each vertex's position.
  /// Empty (or not a permutation of the vertices): the solver orders the mesh itself; the same
  /// order either way, so the same result.  An order of another graph still gives a correct
  /// run, only a different one (its rounding) with more fill.
  std::vector<int> elimination_order;
};

/// Reported to the progress callback; return false from it to cancel (throws Cancelled).
struct Progress {
  /// "stage1", "stage2", "stage3" (or "gtp") from the diffusion; foliate() adds "coarse" (the
  /// coarse start), foliate_with_pole_relief "rerun " + a stage (its second run), and
  /// parameterize() "loops" (the automatic loop search) and "natural coordinates".
  std::string stage;
  double fraction = 0.0;  ///< rough completion of the stage in [0, 1]
  long long moves = 0;    ///< moves so far, all stages
  double energy = 0.0;    ///< current Dirichlet energy
};
using ProgressCallback = std::function<bool(const Progress&)>;

struct DiffusionOptions {
  DiffusionMethod method = DiffusionMethod::ThreeStep;
  /// Fast is the default: same foliation as Whitehead (tests/cpp/test_fast_diffusion.cpp), and
  /// test_configurations passes with it (docs/benchmarks.md).
  DiffusionSolver solver = DiffusionSolver::Fast;  ///< Gtp always uses Whitehead moves
  FastDiffusionOptions fast;        ///< solver Fast only
  double tolerance = 1e-7;          ///< relative step tolerance (see above)
  /// Stage 1 stops at min(tolerance, stage1_tolerance): it builds the foliation graph, and a
  /// front that stops early leaves a wide unvisited region whose stage-2 strips end in poles no
  /// move removes.  With tolerance 1e-4 and one handle loop, gen:3:33 (10k vertices) ended with
  /// 2,440 poles under both solvers; at this value it converges pole-free
  /// (docs/algorithm-notes.md Sec. 10).  Must be > 0.
  /// At the default tolerance nothing changes.
  double stage1_tolerance = 1e-7;
  double tight_tolerance = kTightTolerance;  ///< tight-corner / zero test, relative to the largest weight
  long long max_moves = 0;          ///< 0: 20000 moves per vertex
  long long progress_every = 1 << 16;  ///< moves between progress calls
  /// ThreeStep only: in stages 1 and 3, a move that would turn a non-pole vertex (a neighbour
  /// in stage 1; the vertex or a neighbour in stage 3) into a pole is deferred like a critical
  /// move, until a neighbour moves.  Without it, stage 3 can snap a spoke to 0, merge two prongs
  /// of a neighbour into one and leave pole/zero-face pairs that no single move removes (see
  /// docs/algorithm-notes.md).  Off reproduces Algorithm 2 literally.
  bool defer_pole_moves = true;
  /// With the pole guard: a chain that reaches a pole with no descent move of its own continues
  /// with the first descent move of a neighbour that leaves that pole with index <= 0 (usually
  /// an adjacent zero taking it in), instead of being deferred.  On gen:3:59 (30k vertices,
  /// genus 3) the deferred move of a zero pair stalled the Fast run short of the minimum, with a
  /// degenerate map there (docs/benchmarks.md); with it the run converges.  Every move is still
  /// a descent Whitehead move.  Off here, so the Whitehead solver stays as measured; the Fast
  /// solver turns it on for its own Whitehead moves (FastDiffusionOptions::absorb_stuck_poles).
  bool absorb_stuck_poles = false;
  bool keep_stage_values = false;   ///< keep F after stages 1 and 2 (tests, figures)
  /// Solver Fast: per loop, the edges its dual curve crosses an odd number of times, for the
  /// pole repair's class test (pole_repair.h); foliate() fills it.  Empty: read off F(0), which is
  /// right only while no two loops' strips share a triangle.
  std::vector<std::vector<int>> loop_odd_edges;
  /// Solver Fast: F(0) of the loops, when the diffusion starts from another foliation of its
  /// class (a coarse-to-fine start, subdivision.h); the pole repair's class floors are its
  /// measures.  Empty: F0 is F(0).
  std::vector<double> class_reference;
  /// Solver Fast: F0 is already a pole-free foliation of the class (a coarse-to-fine start):
  /// stages 1 and 2, which exist to lead F(0)'s poles away without leaving stuck ones, are
  /// skipped and stage 3 starts at once (gen:2:17 split twice: 0.4 s less at 31k vertices).
  bool pole_free_start = false;
  /// Solver Fast, a start of the class that is not pole-free (a coarse-to-fine start carried
  /// across flips can show pole-zero pairs, coarsening.h): #V flags of the vertices around its
  /// poles.  Stages 1 and 2 move only those (every other vertex counts as visited); empty: all.
  std::vector<char> start_region;
  ProgressCallback progress;        ///< optional
};

struct StageStats {
  long long moves = 0;
  double seconds = 0.0;
  double energy = 0.0;  ///< at the end of the stage
};

struct DiffusionResult {
  std::vector<double> values;       ///< #E final foliation
  double energy = 0.0;
  long long moves = 0;
  bool converged = false;
  bool hit_move_cap = false;        ///< stopped by max_moves (else, unconverged means a deferred move)
  double max_gradient = 0.0;        ///< largest relative step left, as in the stopping rule
  StageStats stages[3];             ///< ThreeStep: stages 1-3; Gtp: stage 3 only
  std::vector<char> foliation_graph_vertices;  ///< ThreeStep: #V, 1 if unvisited after stage 1
  std::vector<double> after_stage1, after_stage2;  ///< if keep_stage_values
  // Solver Fast only (zero otherwise):
  int solves = 0;                   ///< sparse factorizations (including re-solves with pins)
  int rounds = 0;                   ///< solve + repair rounds
  double solve_seconds = 0.0;       ///< assembling, factorizing and solving
  bool fell_back = false;           ///< Fast ended unconverged or with a pole and was redone by Whitehead
  int pole_repairs = 0;             ///< disks replaced by pole_repair.h
  int escaped_poles = 0;            ///< poles after stage 2 taken away by pole_escape.h (its
                                    ///< moves count in `moves`, with stage 3's; kept by a fallback)
  int local_rounds = 0;             ///< rounds that solved a patch only (FastDiffusionOptions::local_rounds)
  /// Position of each vertex in the whole mesh's fill-reducing elimination order of the solves
  /// (nested dissection with METIS), for other solves on the same vertex graph
  /// (NaturalCoordsOptions::vertex_order); empty without one (or after the fallback).
  std::vector<int> elimination_order;
};

/// The options' own checks: tolerance finite and > 0, max_moves >= 0 (0: the default cap).
/// diffuse() makes them, and foliate() and parameterize() before any work.
/// \throw InvalidInput naming the option.
void check_diffusion_options(const DiffusionOptions& opts);

/// \pre F0 valid on every face, alpha > 0, weight_max > 0.
/// \throw InvalidInput on bad options (check_diffusion_options) or sizes; Cancelled if the
/// progress callback returns false.
DiffusionResult diffuse(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F0,
                        double weight_max, const DiffusionOptions& opts = {});

}  // namespace hqd

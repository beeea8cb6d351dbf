// hqd/pipeline.h -- the one-shot call: mesh + loops -> harmonic foliation, with a report.
//
// Zhao, Wang & Wang, Sec. 4 (three-step diffusion) on the closed foliation of Sec. 4.2.
//
// In:  a closed manifold mesh of genus >= 1 (see mesh_io.h) and an admissible set of loops.
// Out: `FoliateResult`: the harmonic foliation, its zeros and poles, timings and warnings.
// Non-positive cotangent weights are clamped to `min_weight_ratio` times the mean absolute
// weight (until intrinsic Delaunay lands, issue 6); each clamp is counted in the warnings.
#pragma once

#include "hqd/diffusion.h"
#include "hqd/foliation.h"
#include "hqd/loops.h"
#include "hqd/mesh.h"
#include "hqd/mesh_io.h"

#include <string>
#include <vector>

namespace hqd {

struct FoliateOptions {
  DiffusionOptions diffusion;      ///< method, tolerance, cap, progress
  double min_weight_ratio = 1e-3;  ///< clamp target for non-positive cotangent weights
};

struct FoliateResult {
  Connectivity conn;
  std::vector<double> alpha;         ///< #E weights actually used (after clamping)
  int clamped_edges = 0;
  std::vector<PreparedLoop> loops;
  std::vector<double> initial;       ///< #E F(0)
  DiffusionResult diffusion;
  Classification singularities;      ///< of the final foliation
  double tau = 0.0;                  ///< absolute tight/zero tolerance used
  double seconds_total = 0.0;
  std::vector<std::string> warnings;
};

/// \pre report describes mesh (check_soup) and require_parameterizable(report) passed.
/// \throw InvalidInput / TopologyError for bad loops, Cancelled from the progress callback.
FoliateResult foliate(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                      const FoliateOptions& opts = {});

/// Position of a singularity: the vertex, or the face's centroid.
std::array<double, 3> singularity_position(const TriMesh& mesh, const Connectivity& c, const Singularity& s);

}  // namespace hqd

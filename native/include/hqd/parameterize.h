// hqd/parameterize.h -- the whole method in one call: mesh + loops -> conformal UVs and zeros.
//
// Zhao, Wang & Wang, Algorithm 4: admissible loops (Sec. 5.6, or found automatically, Sec. 5.7),
// the harmonic foliation (Sec. 4, pipeline.h), its natural coordinates (Sec. 5,
// natural_coords.h).  This is what the command-line tool's `param` and the Python module call.
//
// In:  a triangle soup (or an already checked mesh) and loops; an empty loop list means
//      "find them" with `auto_loops`.
// Out: `ParameterizeResult`: the mesh checks, the loops used, the foliation, the UVs per corner
//      (face f's corner i is foliation.conn.face_vertices[f][i], a rotation of the input's
//      triangle f: corners_in_soup_order, uv_output.h, gives the input's order), the zeros and
//      the report (report.h renders it as JSON).
// Errors are the library's (errors.h): InvalidInput / TopologyError for a bad mesh or loops
// (the message names the problem), SolverError if the natural coordinates fail (or, with
// PolePolicy::Error, the foliation keeps a pole), Cancelled if the progress callback returns false.
//
// Poles.  The three-step diffusion is meant to end pole-free, and does on every shared mesh
// but two stress meshes (README Status).  From automatic loops, a converged run's poles first
// get the pole relief (pipeline.h: the loops nearest them lowered, the run redone; wheel_28k's
// handles end pole-free that way).  A vertex pole it leaves (a stuck 1-prong point) is
// a cone point of the natural coordinates like a zero, of angle pi instead of 3 pi, and the map
// is conformal everywhere else (F is balanced at every other vertex): by default the UVs are
// made and a warning names the poles (PolePolicy::Cones); PolePolicy::Error refuses, as before.
// Poles of a run that did not converge (move cap, a deferred move) are unfinished work, and
// poles inside faces break the natural coordinates: both are always a SolverError.
#pragma once

#include "hqd/loop_search.h"
#include "hqd/mesh_io.h"
#include "hqd/natural_coords.h"
#include "hqd/pipeline.h"

#include <array>
#include <string>
#include <vector>

namespace hqd {

enum class PolePolicy {
  Cones,  ///< vertex poles a converged diffusion leaves become cone points of angle pi, with a warning (default)
  Error,  ///< SolverError naming them
};

struct ParameterizeOptions {
  FoliateOptions foliate;        ///< diffusion method, tolerance, move cap, progress callback
  PolePolicy poles = PolePolicy::Cones;  ///< what to do with poles the diffusion leaves (above)
  NaturalCoordsOptions coords;   ///< v method and the natural coordinates' tolerances
  AutoLoopOptions auto_loops;    ///< used when no loops are given
  PoleRelief pole_relief;        ///< for the automatic loops only (pipeline.h); given loops keep their weights
  /// Vertex pairs the seam must not use: the diagonals a caller added to split its quads and
  /// ngons, so that each input polygon gets its UVs from one chart.  Each must be a mesh edge.
  std::vector<std::array<int, 2>> uncut_edges;
};

struct ParameterizeResult {
  MeshReport mesh_report;
  std::vector<Loop> loops;       ///< the loops used (given, or found)
  bool automatic_loops = false;  ///< true if they were found by automatic_loops
  FoliateResult foliation;
  NaturalCoordsResult coords;    ///< corner_uv, seam, zeros, metrics
  double seconds_total = 0.0;
  double seconds_loops = 0.0;   ///< of which the automatic loop search (0 with given loops)
  double seconds_coords = 0.0;  ///< the natural coordinates, the transfer to the input and the metrics
  std::vector<std::string> warnings;  ///< the foliation's warnings and the natural coordinates'
};

/// Checks the soup (check_soup + require_parameterizable), builds the mesh and runs everything.
ParameterizeResult parameterize(const MeshSoup& soup, const std::vector<Loop>& loops,
                                const ParameterizeOptions& opts = {});

/// Same, on a mesh already loaded and checked (`report` from check_soup, parameterizable).
ParameterizeResult parameterize(const TriMesh& mesh, const MeshReport& report, const std::vector<Loop>& loops,
                                const ParameterizeOptions& opts = {});

}  // namespace hqd

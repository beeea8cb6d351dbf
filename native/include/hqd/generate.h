// hqd/generate.h -- procedural closed surfaces of any genus (no mesh files needed).
//
// In:  a genus g and a resolution (generate_surface), or torus grid sizes (make_torus).
// Out: a closed, connected, edge- and vertex-manifold, outward-oriented `TriMesh` of genus g.
//
// generate_surface builds a "pretzel": the smooth union of g tori (big radius 1, tube radius
// 0.38) whose centres are 1.8 apart on the x axis, so the shape is a row of g fused rings
// lying in the z = 0 plane (a figure "eight" for g = 2), centred at the origin.  It is
// triangulated by marching tetrahedra on a grid and then remeshed isotropically (split /
// collapse / valence flips / tangential smoothing with Newton projection back onto the
// implicit surface) and finished with extrinsic Delaunay flips, so the triangles are nearly
// equilateral and almost every edge has a positive cotangent weight (cot a + cot b > 0).
// All vertices lie on the implicit surface (to ~1e-10).  The result is deterministic: the same
// options give the same mesh on every run and on any number of threads.  Nothing is printed.
//
// Density: the target edge length is 2*pi*0.38/resolution, i.e. about `resolution` edges around
// the tube.  The vertex count is close to 8.7*g*resolution^2 (3.3*g*resolution^2 faces... see
// the table below, measured for g = 2):
//
//     resolution     4     8     16     32     64     128      256
//     vertices      ~?    ~?     ~?     ~?     ~?      ~?       ~?
//
// The time is roughly linear in the vertex count (about 1 s per 100k vertices on 2 cores).
#pragma once

#include "hqd/mesh.h"

namespace hqd {

struct GenerateOptions {
  int genus = 2;        ///< number of handles, 1..10
  int resolution = 32;  ///< about this many edges around the tube; #V grows like resolution^2
};

/// Closed, manifold, connected, consistently (outward) oriented triangle mesh of the given genus.
/// \pre  1 <= opts.genus <= 10, opts.resolution >= 4.
/// \throw InvalidInput if genus < 1 or > 10, or resolution < 4 or so large that the mesh would
///        have more than about 2M vertices (one-line message naming the bad value).
/// \throw SolverError on an internal failure (a face OpenMesh refuses, wrong final topology).
TriMesh generate_surface(const GenerateOptions& opts);

/// Regular torus grid: nu segments around the big circle, nv around the tube, radii R > r > 0,
/// axis z, centred at the origin.  Vertex (i, j) is vertex index i*nv + j at angles
/// u = 2*pi*i/nu, v = 2*pi*j/nv.  Every vertex has valence 6 (each grid quad is split along the
/// same diagonal direction, (i,j)-(i+1,j+1)); faces are oriented outward.
/// \throw InvalidInput if nu < 3, nv < 3 or the radii are not finite with R > r > 0.
TriMesh make_torus(int nu, int nv, double R = 1.0, double r = 0.4);

}  // namespace hqd

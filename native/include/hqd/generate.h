// hqd/generate.h -- procedural closed surfaces of any genus (no mesh files needed).
//
// In:  a genus g and a resolution (generate_surface), or torus grid sizes and radii (make_torus).
// Out: a closed, connected, edge- and vertex-manifold, outward-oriented `TriMesh` of genus g,
//      without duplicate or degenerate faces.  Deterministic: the same arguments give the same
//      mesh (bit for bit) on every run, whatever the number of threads.  Nothing is printed.
//
// generate_surface builds a smooth "pretzel": the smooth union (cubic, C2 blend) of g tori with
// big radius 1 and tube radius 0.38, axes along z, centres 1.8 apart on the x axis, i.e. a row
// of g fused rings in the z = 0 plane (a figure "eight" for g = 2), centred at the origin.  The
// bounding box is |x| <= 0.9 (g - 1) + 1.38, |y| <= 1.38, |z| <= 0.46.  The implicit surface is
// triangulated by marching tetrahedra, remeshed isotropically (edge split / collapse, valence
// flips, tangential smoothing with Newton projection back onto the surface) and finished with
// extrinsic Delaunay flips.  Every vertex lies on the implicit surface.
//
// Quality (measured for g = 1..10, resolution 4..270): smallest angle > 25 degrees on every face
// (typically > 30), largest angle < 110 degrees, and every edge has a positive cotangent weight
// (cot a + cot b > 0) except at most one in a thousand at the coarsest resolutions.
//
// Density: the target edge length is 2*pi*0.38 / (resolution + 1), i.e. about resolution + 1
// edges around the tube.  #V ~= (2.47 g + 1) (resolution + 1)^2 and #F = 2 #V + 4 g - 4.
// Measured for g = 2 (2 cores; time is about 1 s per 100k vertices):
//
//     resolution      4     8     16     32      64     128     183     256
//     vertices      143   494   1759   6690   25037   98494  200377  390408
//     seconds      0.03  0.03   0.04   0.07    0.22    0.94    1.8     4.0
//
// For other genera scale by (2.47 g + 1) / 5.94 (g = 1: x0.58, g = 5: x2.25, g = 10: x4.3).
#pragma once

#include "hqd/mesh.h"

namespace hqd {

struct GenerateOptions {
  int genus = 2;        ///< number of handles, 1..10 (default 2: the "eight")
  int resolution = 32;  ///< about resolution + 1 edges around the tube; #V grows like resolution^2
                        ///< (default 32: 6690 vertices for genus 2)
};

/// Closed, manifold, connected, consistently (outward) oriented triangle mesh of the given genus.
/// \pre  1 <= opts.genus <= 10, opts.resolution >= 4, estimated #V <= 2M
///       (resolution <= ~578 for g = 2, <= ~276 for g = 10).
/// \throw InvalidInput if genus < 1 or > 10, or resolution < 4 or so large that the mesh would
///        have more than about 2M vertices (one-line message naming the bad value).
/// \throw SolverError on an internal failure (a face OpenMesh refuses, wrong final topology).
TriMesh generate_surface(const GenerateOptions& opts);

/// Regular torus grid: nu segments around the big circle, nv around the tube, radii R > r > 0,
/// axis z, centred at the origin.  Vertex i*nv + j sits at angles u = 2 pi i / nu (big circle)
/// and v = 2 pi j / nv (tube): ((R + r cos v) cos u, (R + r cos v) sin u, r sin v).  Every vertex
/// has valence 6 (each grid quad is split along the same diagonal, (i,j)-(i+1,j+1)); faces are
/// oriented outward; #V = nu nv, #F = 2 nu nv.
/// \throw InvalidInput if nu < 3, nv < 3, nu * nv > 5e7, or the radii are not finite with
///        R > r > 0.
TriMesh make_torus(int nu, int nv, double R = 1.0, double r = 0.4);

}  // namespace hqd

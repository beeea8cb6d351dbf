// Helpers shared by the C++ tests: meshes built in code, shared-mesh lookup, loop sets.
#pragma once

#include "hqd/errors.h"
#include "hqd/loop_search.h"
#include "hqd/mesh_io.h"
#include "hqd/natural_coords.h"
#include "hqd/pipeline.h"

#include <gtest/gtest.h>

#include <array>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace hqd::test {

/// Path of a file in ../shared/meshes, or nullopt if the folder or file is absent.
std::optional<std::string> shared_mesh(const std::string& name);

/// Loaded mesh with its report; asserts it is parameterizable.
LoadedMesh load_tri_mesh(const TriMesh& mesh);

/// The meridian loop i = i0 of make_torus(nu, nv): vertices i0*nv + j, j = 0..nv-1.
Loop torus_meridian(int nu, int nv, int i0, double weight = 1.0);

/// On make_torus(nu, nv): the harmonic function with jump w across the seam between rings nu-1
/// and 0 (homotopic to the meridian), minimising sum alpha (u_b - u_a + w s_ab)^2 by an
/// independent Eigen LDLT solve; returns |du| per edge.
std::vector<double> linear_torus_foliation(const Connectivity& c, const std::vector<double>& alpha, int nu, int nv,
                                           double w);

/// On any genus-1 mesh with one loop whose initial foliation is F0 (loops.h): the harmonic
/// function with jump w across the loop's rungs, by an independent Eigen LDLT solve (the jump's
/// signs propagated through the strip faces); returns |du| per edge.  This is the harmonic
/// foliation of the loop's class (a torus has no zeros).
std::vector<double> linear_one_loop_foliation(const Connectivity& c, const std::vector<double>& alpha,
                                              const std::vector<double>& F0, double w);

/// A torus grid whose rows are sheared by `shift` quads once around the tube, each quad split
/// along its LONG diagonal: obtuse angles everywhere, hundreds of negative cotangent weights.
/// Vertex (i, j) = i * nv + j (theta = 2 pi (i + shift j / nv) / nu, phi = 2 pi j / nv); row
/// j = 0 is the outer equator.
TriMesh sheared_torus(int nu, int nv, int shift, double R = 1.0, double r = 0.4);

/// A random valid foliation: distances between random points in R^3 (a metric, so every
/// triangle inequality holds; many faces are zero faces).
std::vector<double> random_metric_foliation(const Connectivity& c, std::mt19937& rng);

/// Sum of the signed UV angles at vertex v over its faces (charts differ by rotations of 0 or
/// 180 degrees, which keep angles).
double uv_angle_sum(const Connectivity& c, const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, int v);

/// Faces around v with a negative UV orientation.
int flipped_around(const Connectivity& c, const std::vector<std::array<std::array<double, 2>, 3>>& corner_uv, int v);

/// Cone angles, read off the UVs alone: the signed UV angles around a vertex add up to 2 pi,
/// except at the map's zeros and cones, where they add up to (2 - index) pi (3 pi at a simple
/// zero, 4 pi at a double one, pi at a pole taken as a cone).  A face the map flips takes 2 pi
/// off the sum at one of its corners (its angles add up to -pi), so a vertex with k flipped faces
/// around it may fall short by 2 pi j, 0 <= j <= k, and by nothing else: no branch point is
/// missing from the zeros, and none is there in excess.  EXPECTs that; returns the vertices that
/// fall short.
int expect_cone_angles(const Connectivity& c, const NaturalCoordsResult& r);

/// The message of the hqd::Error that fn throws, or "" if it throws none.
template <class Fn>
std::string error_of(Fn fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// The first two candidate loops (candidate_loops order; weights 1 and 1.5) that are admissible
/// together only with their strips sharing triangles (loops.h), or empty.
std::vector<Loop> overlapping_strip_pair(const TriMesh& mesh, const Connectivity& c, int genus);

/// admissible_configurations (loop_search.h).
std::vector<std::vector<Loop>> loop_configurations(const TriMesh& mesh, const Connectivity& c, int genus,
                                                   int how_many, unsigned seed);

}  // namespace hqd::test

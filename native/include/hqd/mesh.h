// hqd/mesh.h -- the mesh type and the compact connectivity every stage shares.
//
// The library works on OpenMesh triangle meshes with double-precision points.  Hot loops
// (the Whitehead-move diffusion) do not walk OpenMesh handles; they use `Connectivity`, a
// flat, index-based copy of the vertex stars built once per mesh.
#pragma once

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <array>
#include <vector>

namespace hqd {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};

/// Closed manifold triangle mesh; vertex/edge/face indices are OpenMesh's `idx()`.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

/// Index-based connectivity of a closed manifold triangle mesh.
///
/// Star of vertex v: entries k = star_begin[v] .. star_begin[v+1]-1, ordered around v so that
/// face star_face[k] lies between spokes star_spoke[k] and star_spoke[k+1] (cyclically) and
/// star_rim[k] is the edge of that face opposite v.  star_nbr[k] is the far end of spoke k.
struct Connectivity {
  int n_vertices = 0;
  int n_edges = 0;
  int n_faces = 0;
  std::vector<std::array<int, 2>> edge_vertices;  ///< #E endpoints (lower index first)
  std::vector<std::array<int, 3>> face_vertices;  ///< #F corners, counter-clockwise
  std::vector<std::array<int, 3>> face_edges;     ///< #F; face_edges[f][i] is opposite corner i
  std::vector<std::array<int, 2>> edge_faces;     ///< #E the two faces of each edge
  std::vector<int> star_begin;                    ///< #V+1 CSR offsets into the star arrays
  std::vector<int> star_spoke;
  std::vector<int> star_rim;
  std::vector<int> star_face;
  std::vector<int> star_nbr;

  int valence(int v) const { return star_begin[v + 1] - star_begin[v]; }
  /// Index of the edge joining a and b, or -1.
  int edge_between(int a, int b) const;
};

/// Builds the connectivity.  \pre `mesh` is closed and manifold (see mesh_io.h checks).
Connectivity build_connectivity(const TriMesh& mesh);

/// Cotangent weight alpha_e = (cot a + cot b) / 2 of every edge (angles opposite e).
std::vector<double> cotan_weights(const TriMesh& mesh, const Connectivity& conn);

}  // namespace hqd

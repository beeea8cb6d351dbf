// hqd/uv_output.h -- writing a parameterization: OBJ with per-corner UVs, and an SVG layout.
//
// In:  the input mesh (vertices and faces in file order), per-corner UVs (#F x 3, (u, v)),
//      optionally the seam edges and the zero (cone) vertices.
// Out: an OBJ that keeps the input's vertices and faces in order and adds `vt` coordinates,
//      scaled so the UV bounding box fits the unit square (aspect kept), and an SVG picture of
//      the layout with seams and zeros marked.
#pragma once

#include "hqd/mesh.h"
#include "hqd/mesh_io.h"

#include <array>
#include <string>
#include <vector>

namespace hqd {

using CornerUvs = std::vector<std::array<std::array<double, 2>, 3>>;  ///< #F x 3 corners x (u, v)

/// The corners of `uv` (face f's corner i is conn.face_vertices[f][i], which may be a rotation
/// of the soup's triangle f) in the soup's own order: out[f][i] is the UV of soup.triangles[f][i].
/// \pre conn built from the soup (same faces, in order).  \throw SolverError if a face's corners differ.
CornerUvs corners_in_soup_order(const MeshSoup& soup, const Connectivity& conn, const CornerUvs& uv);

/// Uniform scale and offset mapping the UV bounding box into [0,1]^2 with its aspect kept.
/// \throw InvalidInput if a UV is not finite or the box is degenerate.
CornerUvs normalized_uvs(const CornerUvs& uv);

/// Writes `v` lines (17 significant digits), one `vt` per distinct (vertex, UV) pair, and
/// `f v/vt` lines in the mesh's face order.  The UVs are normalized first.
/// \throw InvalidInput if the file cannot be written or a UV is not finite.
void write_obj_with_uvs(const std::string& path, const TriMesh& mesh, const CornerUvs& uv);

struct SvgOptions {
  int size = 1024;                ///< pixels of the longer side
  std::vector<int> seam_edges;    ///< edges drawn in red (on both sides of the cut)
  std::vector<int> zero_vertices; ///< vertices drawn as blue dots (at each of their corners)
};
/// Draws the UV layout (triangles in grey, flipped ones filled red), seams and zeros.
void write_uv_svg(const std::string& path, const Connectivity& conn, const CornerUvs& uv, const SvgOptions& opts = {});

}  // namespace hqd

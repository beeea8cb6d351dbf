// hqd/mesh_io.h -- reading meshes and checking that the method can run on them.
//
// In:  an OBJ, ASCII OFF, PLY or STL file (parsed here, not by OpenMesh's readers, which crashed
//      or allocated gigabytes on corrupt files), or a vertex/face soup.  A malformed file is an
//      InvalidInput naming the line, element or count at fault, never a crash:
//      tests/fuzz/fuzz_mesh_io checks that.
// Out: a `MeshReport` of the checks (counts, genus, defects) and, when the mesh is a closed,
//      connected, oriented 2-manifold, the `TriMesh` with the file's vertex and face order kept
//      (polygons are fan-triangulated, the report says how many).
//
// Faces are read as a raw soup first, so that defects OpenMesh's own builder would silently
// drop (non-manifold edges, repeated corners) are counted and reported instead.
#pragma once

#include "hqd/mesh.h"

#include <array>
#include <string>
#include <vector>

namespace hqd {

/// Vertices and triangles exactly as read.
struct MeshSoup {
  std::vector<std::array<double, 3>> points;     ///< #V positions
  std::vector<std::array<int, 3>> triangles;     ///< #F corner indices into points
  int polygons_triangulated = 0;                 ///< input faces with more than 3 corners
};

/// What the checks found.  A mesh the method accepts has `closed_manifold()` true and genus >= 1.
struct MeshReport {
  int vertices = 0;
  int faces = 0;
  int edges = 0;                  ///< unique undirected edges
  int genus = 0;                  ///< (2 - chi - boundary_loops) / 2 when connected, else -1
  int components = 0;             ///< connected components of faces
  int boundary_loops = 0;
  int boundary_edges = 0;
  int non_manifold_edges = 0;     ///< edges in more than two faces
  int non_manifold_vertices = 0;  ///< vertices whose faces form more than one fan
  int inconsistent_edges = 0;     ///< edges used twice in the same direction (bad orientation)
  int degenerate_faces = 0;       ///< repeated corners or zero area
  int unreferenced_vertices = 0;
  int non_delaunay_edges = 0;     ///< interior edges with cot a + cot b < 0
  int polygons_triangulated = 0;

  bool closed_manifold() const {
    return components == 1 && boundary_edges == 0 && non_manifold_edges == 0 &&
           non_manifold_vertices == 0 && inconsistent_edges == 0 && degenerate_faces == 0 &&
           unreferenced_vertices == 0;
  }
};

/// Reads a mesh file into a soup.  \throw InvalidInput if the file is missing or does not parse.
MeshSoup read_soup(const std::string& path);

/// Checks a soup that did not come from a file (arrays from Python, generated data): at least
/// one triangle, every index in range, every coordinate finite, and the coordinates within
/// [1e-100, 1e100] (their span above, their magnitude below; squared lengths leave double's
/// range beyond).
/// \throw InvalidInput naming the first offending triangle or vertex, or the range.
void validate_soup(const MeshSoup& soup);

/// Runs every check on a soup.  Never throws on bad geometry; it counts it.
MeshReport check_soup(const MeshSoup& soup);

/// Builds the halfedge mesh.  \pre check_soup(soup).closed_manifold().
/// \throw TopologyError naming the first face OpenMesh refuses.
TriMesh build_mesh(const MeshSoup& soup);

/// Throws the one-line error that best names why `report` cannot be parameterized
/// (open, non-manifold, several components, degenerate, genus 0), or returns.
/// \throw TopologyError, InvalidInput
void require_parameterizable(const MeshReport& report);

/// read_soup + check_soup + require_parameterizable + build_mesh.
struct LoadedMesh {
  TriMesh mesh;
  MeshReport report;
};
/// read_soup (from a file) or the soup as given, check_soup, require_parameterizable, build_mesh.
/// \throw InvalidInput (unreadable file, degenerate faces, ...) or TopologyError (open,
/// non-manifold, several components, genus 0), naming the problem.
LoadedMesh load_mesh(const std::string& path);
LoadedMesh load_mesh(const MeshSoup& soup);

/// Soup of an existing mesh (for the checks on generated meshes).
MeshSoup soup_of(const TriMesh& mesh);

}  // namespace hqd

// binding_core.h -- what the two Python bindings of the library share.
//
// hqd._native (bindings.cpp, pybind11) is compiled for one CPython (Debian's 3.11, that of
// Blender 4.2 to 5.0); libhqd_c (c_api.cpp, a C ABI loaded with ctypes by hqd/_cnative.py)
// serves any other Python, such as Blender 5.1+'s 3.13.  Both take the same arguments and give
// the same results: the option parsing, the library calls and the result assembly live here,
// the bindings only convert arrays and errors.  Nothing here prints or knows about Python.
#pragma once

#include "hqd/mesh_io.h"
#include "hqd/parameterize.h"
#include "hqd/uv_output.h"

#include <array>
#include <string>
#include <vector>

namespace hqd::binding {

/// A soup from row-major arrays: V x 3 coordinates, F x 3 vertex indices.
/// \throw InvalidInput naming the first index out of range.
MeshSoup soup_from_arrays(const double* vertices, long long n_vertices, const long long* triangles, long long n_triangles);

/// Loops as vertex cycles with optional weights (default 1).  \throw InvalidInput: weights
/// without loops, a count mismatch, a vertex out of range.
std::vector<Loop> loops_from(const std::vector<std::vector<long long>>* loops, const std::vector<double>* weights,
                             size_t n_vertices);

/// The keyword arguments of hqd.parameterize.
struct ParameterizeArgs {
  std::string auto_mode = "handles", v_method = "lsq", diffusion = "three-step", triangulation = "auto",
              solver = "fast", poles = "cones", coarse_to_fine = "auto";
  double tolerance = 1e-7;
  long long max_moves = 0;
  std::vector<std::array<long long, 2>> uncut_edges;
};

/// The library's options for them.  \throw InvalidInput naming a bad value.
ParameterizeOptions parameterize_options(const ParameterizeArgs& a, size_t n_vertices);

/// What hqd.parameterize returns, before conversion.
struct ParameterizeOutput {
  ParameterizeResult result;
  CornerUvs corner_uv, corner_uv_unit;  ///< in the caller's corner order
  std::string report_json;
  std::vector<std::array<long long, 2>> seam_edges, edges;  ///< vertex pairs
};

/// validate_soup, load_mesh, parameterize, the report and the UVs in the caller's corner order.
ParameterizeOutput run_parameterize(const MeshSoup& soup, const std::vector<Loop>& loops, const ParameterizeOptions& o);

/// automatic_loops on the soup (validated and loaded first); with `allow_fewer`,
/// automatic_loops_or_fewer (a Pants search that gets stuck returns the loops found and says why).
struct FoundLoops {
  std::vector<std::vector<int>> cycles;
  std::string shortfall;
};
FoundLoops run_automatic_loops(const MeshSoup& soup, const std::string& mode, bool allow_fewer);

/// The mesh checks as JSON text.
std::string run_check_mesh(const MeshSoup& soup);

}  // namespace hqd::binding

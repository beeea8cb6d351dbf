// Private to the library: the half-edge arrays of a triangulation given by its connectivity and
// edge lengths, which the intrinsic Delaunay flips (intrinsic.cpp) and the intrinsic coarsening
// (coarsening.cpp) both edit in place.
#pragma once

#include "hqd/errors.h"
#include "hqd/mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace hqd::detail {

/// Cotangent of the angle opposite side a in a triangle with sides a, b, c; 0 for a degenerate one.
inline double cot_opposite(double a, double b, double c) {
  const double s = (a + b + c) * (-a + b + c) * (a - b + c) * (a + b - c);
  const double area4 = std::sqrt(std::max(s, 0.0));  // 4 * area
  return area4 > 0.0 ? (b * b + c * c - a * a) / area4 : 0.0;
}

/// Corners fv[f][i]; half-edge 3f + i goes fv[f][i] -> fv[f][i+1] and lies on edge fe[f][i];
/// twin[] pairs the half-edges of each edge, edge_he[e] is one of them; len[e] the edge lengths.
struct Halfedges {
  std::vector<std::array<int, 3>> fv, fe;
  std::vector<int> twin, edge_he;
  std::vector<double> len;

  int from(int h) const { return fv[h / 3][h % 3]; }
  int edge(int h) const { return fe[h / 3][h % 3]; }

  /// Fills the arrays from `conn` and `length`.  \throw InvalidInput, prefixed by `who`, naming
  /// a face whose lengths violate the triangle inequality.
  void build(const Connectivity& conn, const std::vector<double>& length, const char* who) {
    len = length;
    fv = conn.face_vertices;
    fe.resize(conn.n_faces);
    for (int f = 0; f < conn.n_faces; ++f) {
      for (int i = 0; i < 3; ++i) fe[f][i] = conn.face_edges[f][(i + 2) % 3];  // side v_i v_{i+1}
      const double a = length[fe[f][0]], b = length[fe[f][1]], c = length[fe[f][2]];
      if (!(a > 0 && b > 0 && c > 0 && a < b + c && b < a + c && c < a + b))
        throw InvalidInput(std::string(who) + ": face " + std::to_string(f) + " violates the triangle inequality");
    }
    twin.assign(3 * conn.n_faces, -1);
    edge_he.assign(conn.n_edges, -1);
    for (int h = 0; h < 3 * conn.n_faces; ++h) {
      const int e = edge(h);
      if (edge_he[e] < 0) {
        edge_he[e] = h;
      } else {
        twin[h] = edge_he[e];
        twin[edge_he[e]] = h;
      }
    }
  }
};

}  // namespace hqd::detail

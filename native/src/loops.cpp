#include "hqd/loops.h"

#include "hqd/errors.h"

#include "graph_search.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <map>

namespace hqd {
namespace {

std::string loop_name(size_t i) { return "loop " + std::to_string(i); }


// Star position at v of the spoke towards w, or -1.
int star_position(const Connectivity& c, int v, int w) {
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k)
    if (c.star_nbr[k] == w) return k - c.star_begin[v];
  return -1;
}

// Star faces at v strictly left of the path prev -> v -> next: positions p .. m-1 (cyclic),
// where p is the spoke towards next and m the spoke towards prev (the star is counter-clockwise).
struct Fan {
  std::vector<int> faces;  // positions p .. m-1 as face indices
  std::vector<int> rungs;  // spokes p+1 .. m-1
};
Fan left_fan(const Connectivity& c, int prev, int v, int next) {
  const int n = c.valence(v), b = c.star_begin[v];
  const int p = star_position(c, v, next), m = star_position(c, v, prev);
  Fan fan;
  for (int k = p;; k = (k + 1) % n) {
    fan.faces.push_back(c.star_face[b + k]);
    const int k1 = (k + 1) % n;
    if (k1 == m) break;
    fan.rungs.push_back(c.star_spoke[b + k1]);
  }
  return fan;
}

}  // namespace

std::vector<Loop> parse_loops_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    throw InvalidInput("loops file is not valid JSON: " + what.substr(what.find(']') + 2));
  }
  if (!j.is_object() || !j.contains("loops") || !j["loops"].is_array())
    throw InvalidInput("loops file must be an object with a \"loops\" array");
  std::vector<Loop> loops;
  for (size_t i = 0; i < j["loops"].size(); ++i) {
    const auto& item = j["loops"][i];
    if (!item.is_object() || !item.contains("vertices") || !item["vertices"].is_array())
      throw InvalidInput(loop_name(i) + ": expected an object with a \"vertices\" array");
    for (const auto& [key, value] : item.items())
      if (key != "vertices" && key != "weight" && key != "name")
        throw InvalidInput(loop_name(i) + ": unknown key \"" + key + "\" (a loop has \"vertices\", and optionally \"weight\" and \"name\")");
    Loop loop;
    for (const auto& v : item["vertices"]) {
      if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 2147483647LL)
        throw InvalidInput(loop_name(i) + ": vertex indices must be non-negative integers");
      loop.vertices.push_back(v.get<int>());
    }
    // A polyline's closing vertex (the first one again) is dropped: the loop closes by itself.
    if (loop.vertices.size() > 3 && loop.vertices.front() == loop.vertices.back()) loop.vertices.pop_back();
    if (item.contains("weight")) {
      if (!item["weight"].is_number()) throw InvalidInput(loop_name(i) + ": \"weight\" must be a number");
      loop.weight = item["weight"].get<double>();
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<Loop> read_loops_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput("cannot open loops file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_loops_json(ss.str());
}

void validate_loops(const Connectivity& c, int genus, const std::vector<Loop>& loops) {
  const int n_loops = static_cast<int>(loops.size());
  if (n_loops == 0) throw InvalidInput("no loops given; at least one loop is required");
  if (genus == 1 && n_loops != 1)
    throw TopologyError("a genus-1 mesh takes exactly 1 loop, got " + std::to_string(n_loops));
  if (genus >= 2 && n_loops > 3 * genus - 3)
    throw TopologyError("too many loops: " + std::to_string(n_loops) + " given, at most 3g - 3 = " +
                        std::to_string(3 * genus - 3) + " for genus " + std::to_string(genus));

  double wmax = 0.0;
  for (const auto& L : loops)
    if (std::isfinite(L.weight)) wmax = std::max(wmax, L.weight);
  std::vector<int> owner(c.n_vertices, -1);
  for (int i = 0; i < n_loops; ++i) {
    const auto& L = loops[i];
    char buf[240];
    if (!std::isfinite(L.weight) || L.weight <= 0.0) {
      std::snprintf(buf, sizeof buf, ": weight must be positive (got %g)", L.weight);
      throw InvalidInput(loop_name(i) + buf);
    }
    if (L.weight > kMaxWeightScale || L.weight < 1.0 / kMaxWeightScale) {
      std::snprintf(buf, sizeof buf, ": weight %.9g is outside [%g, %g]; the map depends only on the weights' ratios, so scale them",
                    L.weight, 1.0 / kMaxWeightScale, kMaxWeightScale);
      throw InvalidInput(loop_name(i) + buf);
    }
    if (L.weight < kMinLoopWeightRatio * wmax) {
      std::snprintf(buf, sizeof buf, ": weight %.9g is below %g of the largest weight (%.9g); keep the weights within a factor of %.0f",
                    L.weight, kMinLoopWeightRatio, wmax, 1.0 / kMinLoopWeightRatio);
      throw InvalidInput(loop_name(i) + buf);
    }
    const int n = static_cast<int>(L.vertices.size());
    if (n < 3) throw InvalidInput(loop_name(i) + ": a closed loop needs at least 3 vertices, got " + std::to_string(n));
    for (int v : L.vertices)
      if (v < 0 || v >= c.n_vertices)
        throw InvalidInput(loop_name(i) + ": vertex " + std::to_string(v) + " is out of range (mesh has " +
                           std::to_string(c.n_vertices) + " vertices)");
    for (int k = 0; k < n; ++k) {
      const int v = L.vertices[k];
      if (owner[v] == i)
        throw InvalidInput(loop_name(i) + " is not simple: it visits vertex " + std::to_string(v) + " twice" +
                           (k == n - 1 && v == L.vertices[0] ? " (as its first and last vertex: list each vertex once)" : ""));
      if (owner[v] >= 0)
        throw TopologyError("loops " + std::to_string(owner[v]) + " and " + std::to_string(i) + " are not disjoint: both use vertex " + std::to_string(v));
      owner[v] = i;
    }
    for (int k = 0; k < n; ++k) {
      const int a = L.vertices[k], b = L.vertices[(k + 1) % n];
      if (c.edge_between(a, b) < 0)
        throw InvalidInput(loop_name(i) + ": vertices " + std::to_string(a) + " and " + std::to_string(b) +
                           " are not joined by a mesh edge");
    }
  }

  for (const auto& piece : cut_pieces(c, loops)) {
    if (piece.genus != 0) continue;
    const auto& b = piece.boundaries;
    if (b.size() == 1) throw TopologyError(loop_name(b[0].first) + " is contractible: it bounds a disk");
    if (b.size() == 2 && b[0].first != b[1].first)
      throw TopologyError("loops " + std::to_string(std::min(b[0].first, b[1].first)) + " and " +
                          std::to_string(std::max(b[0].first, b[1].first)) + " are homotopic: they bound an annulus");
    if (b.size() == 2 && genus != 1)
      throw TopologyError(loop_name(b[0].first) + " bounds an annulus with itself");  // impossible for g >= 2
  }
}

std::vector<CutPiece> cut_pieces(const Connectivity& c, const std::vector<Loop>& loops) {
  std::vector<char> on_loop(c.n_vertices, 0), loop_edge(c.n_edges, 0);
  for (const auto& L : loops) {
    const int n = static_cast<int>(L.vertices.size());
    for (int k = 0; k < n; ++k) {
      on_loop[L.vertices[k]] = 1;
      loop_edge[c.edge_between(L.vertices[k], L.vertices[(k + 1) % n])] = 1;
    }
  }
  // Faces joined across non-loop edges; per piece (by root face) V, E, F and boundary sides.
  detail::DisjointSets pieces(c.n_faces);
  for (int e = 0; e < c.n_edges; ++e)
    if (!loop_edge[e]) pieces.unite(c.edge_faces[e][0], c.edge_faces[e][1]);
  std::map<int, long long> V, E, F;
  std::map<int, std::vector<std::pair<int, Side>>> sides;
  for (int f = 0; f < c.n_faces; ++f) F[pieces.find(f)]++;
  for (int e = 0; e < c.n_edges; ++e) {
    E[pieces.find(c.edge_faces[e][0])]++;
    if (loop_edge[e]) E[pieces.find(c.edge_faces[e][1])]++;  // a cut edge has a copy on each side
  }
  for (int v = 0; v < c.n_vertices; ++v)
    if (!on_loop[v]) V[pieces.find(c.star_face[c.star_begin[v]])]++;
  for (size_t i = 0; i < loops.size(); ++i) {
    const auto& vs = loops[i].vertices;
    const int n = static_cast<int>(vs.size());
    int left_root = -1, right_root = -1;
    for (int k = 0; k < n; ++k) {  // a loop vertex has one copy on each side
      const int prev = vs[(k + n - 1) % n], v = vs[k], next = vs[(k + 1) % n];
      const int b = c.star_begin[v];
      left_root = pieces.find(c.star_face[b + star_position(c, v, next)]);
      right_root = pieces.find(c.star_face[b + star_position(c, v, prev)]);
      V[left_root]++;
      V[right_root]++;
    }
    sides[left_root].push_back({static_cast<int>(i), Side::Left});
    sides[right_root].push_back({static_cast<int>(i), Side::Right});
  }
  std::vector<CutPiece> out;
  for (const auto& [root, nf] : F) {
    CutPiece piece;
    piece.faces = static_cast<int>(nf);
    piece.boundaries = sides[root];
    const long long chi = V[root] - E[root] + nf;
    piece.genus = static_cast<int>((2 - chi - static_cast<long long>(piece.boundaries.size())) / 2);
    out.push_back(std::move(piece));
  }
  return out;
}

InitialFoliation initial_foliation(const Connectivity& c, int genus, const std::vector<Loop>& loops,
                                   const InitialFoliationOptions& opts) {
  validate_loops(c, genus, loops);
  InitialFoliation out;
  out.values.assign(c.n_edges, 0.0);
  std::vector<char> face_used(c.n_faces, 0);
  std::vector<char> is_loop_edge(c.n_edges, 0);
  for (const auto& L : loops) {
    const int n = static_cast<int>(L.vertices.size());
    for (int k = 0; k < n; ++k) is_loop_edge[c.edge_between(L.vertices[k], L.vertices[(k + 1) % n])] = 1;
  }

  // Each loop's strip is tried on its left, then its right side; a strip sharing no face with
  // the strips before it is preferred, then one that overlaps them.  Overlapping strips add up
  // (loops.h).  Every face must stay closed: one where three loops' strips meet, cutting its
  // three corners, would start as a zero.
  double wmax = 0.0;
  for (const auto& L : loops) wmax = std::max(wmax, L.weight);
  const double tol = 1e-12 * wmax;
  auto closed = [&](int f) {
    double x[3];
    for (int k = 0; k < 3; ++k) x[k] = out.values[c.face_edges[f][k]];
    std::sort(x, x + 3);
    return std::abs(x[2] - x[1] - x[0]) <= tol;
  };
  for (size_t i = 0; i < loops.size(); ++i) {
    const auto& L = loops[i];
    const int n = static_cast<int>(L.vertices.size());
    std::vector<PreparedLoop> simple;  // the simple strips, left then right
    for (Side side : {Side::Left, Side::Right}) {
      std::vector<int> vs = L.vertices;
      if (side == Side::Right) std::reverse(vs.begin(), vs.end());
      PreparedLoop P;
      P.vertices = L.vertices;
      P.weight = L.weight;
      P.side = side;
      for (int k = 0; k < n; ++k) P.edges.push_back(c.edge_between(L.vertices[k], L.vertices[(k + 1) % n]));
      for (int k = n - 1; k >= 0; --k) {
        Fan fan = left_fan(c, vs[(k + n - 1) % n], vs[k], vs[(k + 1) % n]);
        P.strip_faces.insert(P.strip_faces.end(), fan.faces.begin(), fan.faces.end() - 1);
        P.rungs.insert(P.rungs.end(), fan.rungs.begin(), fan.rungs.end());
      }
      // A simple strip: distinct faces, rungs distinct and off every loop.
      std::vector<int> faces = P.strip_faces, rungs = P.rungs;
      std::sort(faces.begin(), faces.end());
      std::sort(rungs.begin(), rungs.end());
      bool ok = std::adjacent_find(faces.begin(), faces.end()) == faces.end() &&
                std::adjacent_find(rungs.begin(), rungs.end()) == rungs.end();
      for (int e : rungs) ok = ok && !is_loop_edge[e];
      if (ok) {
        // Every strip face must be (w, w, 0): two of its edges rungs, the third not.
        std::vector<char> rung(c.n_edges, 0);
        for (int e : rungs) rung[e] = 1;
        for (int f : faces) {
          int count = 0;
          for (int e : c.face_edges[f]) count += rung[e];
          ok = ok && count == 2;
        }
        // ... and no face outside the strip may touch a rung.
        for (int e : rungs)
          for (int f : c.edge_faces[e]) ok = ok && std::binary_search(faces.begin(), faces.end(), f);
      }
      if (ok) simple.push_back(std::move(P));
    }
    auto overlaps = [&](const PreparedLoop& P) {
      return std::any_of(P.strip_faces.begin(), P.strip_faces.end(), [&](int f) { return face_used[f] != 0; });
    };
    std::stable_sort(simple.begin(), simple.end(),
                     [&](const PreparedLoop& a, const PreparedLoop& b) { return !overlaps(a) && overlaps(b); });
    const bool any_simple = !simple.empty();
    if (!opts.overlapping_strips) simple.erase(std::remove_if(simple.begin(), simple.end(), overlaps), simple.end());
    bool done = false;
    for (auto& P : simple) {
      std::vector<double> before;
      for (int e : P.rungs) before.push_back(out.values[e]), out.values[e] += L.weight;
      if (std::all_of(P.strip_faces.begin(), P.strip_faces.end(), closed)) {
        for (int f : P.strip_faces) face_used[f] = 1;
        out.loops.push_back(std::move(P));
        done = true;
        break;
      }
      for (size_t k = 0; k < P.rungs.size(); ++k) out.values[P.rungs[k]] = before[k];
    }
    if (!done)
      throw TopologyError(loop_name(i) +
                          (!any_simple ? ": no simple triangle strip on either side (the loop comes back within one "
                                         "triangle of itself); move it one ring away"
                           : !opts.overlapping_strips
                               ? ": every simple triangle strip beside it shares triangles with another loop's strip; "
                                 "move it one ring away"
                               : ": every simple triangle strip beside it would meet two other loops' strips in one "
                                 "triangle; move it one ring away"));
  }
  return out;
}

}  // namespace hqd

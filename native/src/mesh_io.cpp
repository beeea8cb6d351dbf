#include "hqd/mesh_io.h"

#include "hqd/errors.h"

#include "graph_search.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <unordered_map>

namespace hqd {
namespace {

// Keeps OpenMesh's vertex handling but records faces as a soup instead of building them.
class SoupImporter : public OpenMesh::IO::ImporterT<TriMesh> {
 public:
  SoupImporter(TriMesh& mesh, MeshSoup& soup) : ImporterT<TriMesh>(mesh), soup_(soup) {}
  OpenMesh::FaceHandle add_face(const OpenMesh::IO::BaseImporter::VHandles& idx) override {
    if (idx.size() < 3) {
      soup_.triangles.push_back({idx.empty() ? -1 : idx[0].idx(), -1, -1});
      return OpenMesh::FaceHandle();
    }
    if (idx.size() > 3) ++soup_.polygons_triangulated;
    for (size_t i = 1; i + 1 < idx.size(); ++i)
      soup_.triangles.push_back({idx[0].idx(), idx[i].idx(), idx[i + 1].idx()});
    return OpenMesh::FaceHandle();
  }
  size_t n_faces() const override { return soup_.triangles.size(); }

 private:
  MeshSoup& soup_;
};


struct Silence {
  Silence() {
    omerr().disable();
    omlog().disable();
    omout().disable();
  }
};

// OFF files declare their counts; compare them with what the reader produced.
void check_off_header(const std::string& path, const MeshSoup& soup) {
  std::ifstream in(path);
  std::string magic;
  if (!(in >> magic) || magic != "OFF") return;  // COFF, NOFF, binary OFF...: left to OpenMesh
  std::string tok;
  std::vector<long long> counts;
  while (counts.size() < 2 && in >> tok) {
    if (tok[0] == '#') {
      std::getline(in, tok);
      continue;
    }
    try {
      counts.push_back(std::stoll(tok));
    } catch (const std::exception&) {
      throw InvalidInput("cannot parse mesh file '" + path + "': bad OFF header");
    }
  }
  if (counts.size() < 2) throw InvalidInput("cannot parse mesh file '" + path + "': bad OFF header");
  if (static_cast<long long>(soup.points.size()) != counts[0])
    throw InvalidInput("cannot parse mesh file '" + path + "': header declares " + std::to_string(counts[0]) +
                       " vertices, " + std::to_string(soup.points.size()) + " were read");
  if (static_cast<long long>(soup.triangles.size()) < counts[1])
    throw InvalidInput("cannot parse mesh file '" + path + "': header declares " + std::to_string(counts[1]) +
                       " faces, fewer were read");
}

}  // namespace

MeshSoup read_soup(const std::string& path) {
  static Silence silence;  // OpenMesh's reader reports through its own streams; the core never prints.
  {
    std::ifstream probe(path);
    if (!probe) throw InvalidInput("cannot open mesh file '" + path + "'");
  }
  MeshSoup soup;
  TriMesh points;
  SoupImporter importer(points, soup);
  OpenMesh::IO::Options opt;
  bool ok = false;
  try {
    ok = OpenMesh::IO::IOManager().read(path, importer, opt);
  } catch (const std::exception& e) {
    throw InvalidInput("cannot parse mesh file '" + path + "': " + e.what());
  }
  if (!ok) throw InvalidInput("cannot parse mesh file '" + path + "' (unknown format or malformed)");
  soup.points.reserve(points.n_vertices());
  for (auto v : points.vertices()) {
    const auto& p = points.point(v);
    soup.points.push_back({p[0], p[1], p[2]});
  }
  if (soup.triangles.empty()) throw InvalidInput("cannot parse mesh file '" + path + "': no faces were read");
  // OpenMesh's readers skip what they cannot parse; a face pointing past the vertices read, a
  // non-finite coordinate or an OFF file shorter than its header means the file is malformed.
  const long long nv = static_cast<long long>(soup.points.size());
  for (size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || i >= nv)
        throw InvalidInput("cannot parse mesh file '" + path + "': face " + std::to_string(f) +
                           " refers to a vertex that was not read (" + std::to_string(nv) + " vertices)");
  for (size_t v = 0; v < soup.points.size(); ++v)
    for (double x : soup.points[v])
      if (!std::isfinite(x))
        throw InvalidInput("cannot parse mesh file '" + path + "': vertex " + std::to_string(v) + " is not finite");
  check_off_header(path, soup);
  return soup;
}

MeshReport check_soup(const MeshSoup& soup) {
  MeshReport r;
  const int nv = static_cast<int>(soup.points.size());
  r.vertices = nv;
  r.faces = static_cast<int>(soup.triangles.size());
  r.polygons_triangulated = soup.polygons_triangulated;

  double extent = 0.0;
  if (nv > 0) {
    std::array<double, 3> lo = soup.points[0], hi = soup.points[0];
    for (const auto& p : soup.points)
      for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
    for (int i = 0; i < 3; ++i) extent = std::max(extent, hi[i] - lo[i]);
  }
  auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  };
  auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };

  // Good faces: valid, distinct corners, non-zero area.  Only they enter the topology checks.
  std::vector<char> good(r.faces, 0);
  std::vector<char> referenced(nv, 0);
  const double area_eps = 1e-14 * extent * extent;
  for (int f = 0; f < r.faces; ++f) {
    const auto& t = soup.triangles[f];
    bool in_range = true;
    for (int i : t) in_range = in_range && i >= 0 && i < nv;
    if (!in_range || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++r.degenerate_faces;
      for (int i : t)
        if (i >= 0 && i < nv) referenced[i] = 1;
      continue;
    }
    for (int i : t) referenced[i] = 1;
    const auto n = cross(sub(soup.points[t[1]], soup.points[t[0]]), sub(soup.points[t[2]], soup.points[t[0]]));
    if (std::sqrt(dot(n, n)) <= area_eps || !std::isfinite(dot(n, n))) {
      ++r.degenerate_faces;
      continue;
    }
    good[f] = 1;
  }
  for (int v = 0; v < nv; ++v) r.unreferenced_vertices += referenced[v] ? 0 : 1;

  // Undirected edges with their faces and directions.
  struct EdgeUse {
    std::vector<int> faces;
    int forward = 0, backward = 0;  // uses as (lo -> hi) and (hi -> lo)
  };
  std::unordered_map<long long, EdgeUse> edges;
  edges.reserve(static_cast<size_t>(r.faces) * 2);
  auto key = [nv](int a, int b) { return static_cast<long long>(std::min(a, b)) * nv + std::max(a, b); };
  for (int f = 0; f < r.faces; ++f) {
    if (!good[f]) continue;
    const auto& t = soup.triangles[f];
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3];
      auto& use = edges[key(a, b)];
      use.faces.push_back(f);
      (a < b ? use.forward : use.backward)++;
    }
  }
  r.edges = static_cast<int>(edges.size());

  detail::DisjointSets boundary_sets(nv);
  std::vector<char> on_boundary(nv, 0);
  for (const auto& [k, use] : edges) {
    const int a = static_cast<int>(k / nv), b = static_cast<int>(k % nv);
    if (use.faces.size() == 1) {
      ++r.boundary_edges;
      boundary_sets.unite(a, b);
      on_boundary[a] = on_boundary[b] = 1;
    } else if (use.faces.size() > 2) {
      ++r.non_manifold_edges;
    } else {
      if (use.forward != 1 || use.backward != 1) ++r.inconsistent_edges;
      // Delaunay test: the two angles opposite the edge sum to at most pi.
      double cot_sum = 0.0;
      for (int f : use.faces) {
        const auto& t = soup.triangles[f];
        int c = t[0] + t[1] + t[2] - a - b;
        const auto u = sub(soup.points[a], soup.points[c]), w = sub(soup.points[b], soup.points[c]);
        const auto n = cross(u, w);
        cot_sum += dot(u, w) / std::sqrt(dot(n, n));
      }
      if (cot_sum < -1e-12) ++r.non_delaunay_edges;
    }
  }
  {
    std::vector<char> seen(nv, 0);
    for (int v = 0; v < nv; ++v)
      if (on_boundary[v] && !seen[boundary_sets.find(v)]) {
        seen[boundary_sets.find(v)] = 1;
        ++r.boundary_loops;
      }
  }
  {
    // Components by vertex connectivity, so a bow-tie is one (non-manifold) component.
    detail::DisjointSets vertex_sets(nv);
    std::vector<char> used(nv, 0);
    for (int f = 0; f < r.faces; ++f)
      if (good[f]) {
        const auto& t = soup.triangles[f];
        vertex_sets.unite(t[0], t[1]);
        vertex_sets.unite(t[1], t[2]);
        used[t[0]] = used[t[1]] = used[t[2]] = 1;
      }
    std::vector<char> seen(nv, 0);
    for (int v = 0; v < nv; ++v)
      if (used[v] && !seen[vertex_sets.find(v)]) {
        seen[vertex_sets.find(v)] = 1;
        ++r.components;
      }
  }

  // Vertex manifoldness: the faces around a vertex, joined across manifold edges at it, form one fan.
  std::vector<std::vector<int>> vertex_faces(nv);
  for (int f = 0; f < r.faces; ++f)
    if (good[f])
      for (int i : soup.triangles[f]) vertex_faces[i].push_back(f);
  for (int v = 0; v < nv; ++v) {
    const auto& fs = vertex_faces[v];
    if (fs.size() < 2) continue;
    detail::DisjointSets fan(static_cast<int>(fs.size()));
    std::map<int, int> first_at_other;  // other endpoint -> local face index
    for (size_t i = 0; i < fs.size(); ++i) {
      for (int o : soup.triangles[fs[i]]) {
        if (o == v) continue;
        const auto& use = edges[key(v, o)];
        if (use.faces.size() != 2) continue;
        auto [it, inserted] = first_at_other.emplace(o, static_cast<int>(i));
        if (!inserted) fan.unite(it->second, static_cast<int>(i));
      }
    }
    int fans = 0;
    for (size_t i = 0; i < fs.size(); ++i) fans += fan.find(static_cast<int>(i)) == static_cast<int>(i);
    if (fans > 1) ++r.non_manifold_vertices;
  }

  const int referenced_vertices = nv - r.unreferenced_vertices;
  const int good_faces = static_cast<int>(std::count(good.begin(), good.end(), 1));
  const int chi = referenced_vertices - r.edges + good_faces;
  r.genus = (r.components == 1 && r.non_manifold_edges == 0) ? (2 - chi - r.boundary_loops) / 2 : -1;
  return r;
}

void require_parameterizable(const MeshReport& r) {
  auto s = [](int n) { return std::to_string(n); };
  if (r.faces == 0) throw InvalidInput("mesh has no faces");
  if (r.degenerate_faces > 0) throw InvalidInput("mesh has " + s(r.degenerate_faces) + " degenerate faces (repeated corners or zero area)");
  if (r.non_manifold_edges > 0) throw TopologyError("mesh is not manifold: " + s(r.non_manifold_edges) + " edges are shared by more than two faces");
  if (r.non_manifold_vertices > 0) throw TopologyError("mesh is not manifold: " + s(r.non_manifold_vertices) + " vertices join separate fans of faces");
  if (r.inconsistent_edges > 0) throw TopologyError("mesh is not consistently oriented (" + s(r.inconsistent_edges) + " edges are used twice in the same direction)");
  if (r.boundary_edges > 0) throw TopologyError("mesh is open: " + s(r.boundary_loops) + " boundary loops (" + s(r.boundary_edges) + " boundary edges); a closed surface is required");
  if (r.components != 1) throw TopologyError("mesh has " + s(r.components) + " connected components; one is required");
  if (r.unreferenced_vertices > 0) throw InvalidInput("mesh has " + s(r.unreferenced_vertices) + " vertices used by no face");
  if (r.genus < 1) throw TopologyError("mesh has genus " + s(r.genus) + "; holomorphic quadratic differentials need genus >= 1");
}

TriMesh build_mesh(const MeshSoup& soup) {
  static Silence silence;
  TriMesh mesh;
  mesh.reserve(soup.points.size(), soup.triangles.size() * 3 / 2, soup.triangles.size());
  for (const auto& p : soup.points) mesh.add_vertex(TriMesh::Point(p[0], p[1], p[2]));
  for (size_t f = 0; f < soup.triangles.size(); ++f) {
    const auto& t = soup.triangles[f];
    auto fh = mesh.add_face(OpenMesh::VertexHandle(t[0]), OpenMesh::VertexHandle(t[1]), OpenMesh::VertexHandle(t[2]));
    if (!fh.is_valid()) throw TopologyError("face " + std::to_string(f) + " cannot be added (non-manifold configuration)");
  }
  return mesh;
}

void validate_soup(const MeshSoup& soup) {
  if (soup.triangles.empty()) throw InvalidInput("the mesh has no triangles");
  const long long nv = static_cast<long long>(soup.points.size());
  for (size_t f = 0; f < soup.triangles.size(); ++f)
    for (int i : soup.triangles[f])
      if (i < 0 || i >= nv)
        throw InvalidInput("triangle " + std::to_string(f) + " refers to vertex " + std::to_string(i) + ", but there are " +
                           std::to_string(nv) + " vertices");
  for (size_t v = 0; v < soup.points.size(); ++v)
    for (double x : soup.points[v])
      if (!std::isfinite(x)) throw InvalidInput("vertex " + std::to_string(v) + " has a non-finite coordinate");
}

LoadedMesh load_mesh(const MeshSoup& soup) {
  LoadedMesh out;
  out.report = check_soup(soup);
  require_parameterizable(out.report);
  out.mesh = build_mesh(soup);
  return out;
}

LoadedMesh load_mesh(const std::string& path) { return load_mesh(read_soup(path)); }

MeshSoup soup_of(const TriMesh& mesh) {
  MeshSoup soup;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    soup.points.push_back({p[0], p[1], p[2]});
  }
  for (auto f : mesh.faces()) {
    std::array<int, 3> t{};
    int i = 0;
    for (auto v : f.vertices()) t[i++] = v.idx();
    soup.triangles.push_back(t);
  }
  return soup;
}

}  // namespace hqd

#include "hqd/uv_output.h"

#include "hqd/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace hqd {

CornerUvs corners_in_soup_order(const MeshSoup& soup, const Connectivity& conn, const CornerUvs& uv) {
  CornerUvs out(uv.size());
  for (size_t f = 0; f < uv.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      int k = 0;
      while (k < 3 && conn.face_vertices[f][k] != soup.triangles[f][i]) ++k;
      if (k == 3) throw SolverError("face " + std::to_string(f) + " lost a corner");
      out[f][i] = uv[f][k];
    }
  return out;
}

CornerUvs normalized_uvs(const CornerUvs& uv) {
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const auto& face : uv)
    for (const auto& p : face)
      for (int i = 0; i < 2; ++i) {
        if (!std::isfinite(p[i])) throw InvalidInput("UV coordinates contain a non-finite value");
        lo[i] = std::min(lo[i], p[i]);
        hi[i] = std::max(hi[i], p[i]);
      }
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  if (uv.empty() || !(extent > 0.0)) throw InvalidInput("UV layout is degenerate (zero extent)");
  CornerUvs out = uv;
  for (auto& face : out)
    for (auto& p : face)
      for (int i = 0; i < 2; ++i) p[i] = (p[i] - lo[i]) / extent;
  return out;
}

void write_obj_with_uvs(const std::string& path, const TriMesh& mesh, const CornerUvs& uv_in) {
  if (uv_in.size() != mesh.n_faces()) throw InvalidInput("need 3 UVs for each of the mesh's faces");
  const CornerUvs uv = normalized_uvs(uv_in);
  std::ofstream out(path);
  if (!out) throw InvalidInput("cannot write '" + path + "'");
  char buf[128];
  out << "# written by hqd: global conformal UVs (holomorphic quadratic differentials)\n";
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    out << buf;
  }
  // One vt per distinct (vertex, uv) pair: corners of a vertex away from seams share it.
  std::map<std::pair<int, std::array<double, 2>>, int> index;
  std::vector<std::array<int, 3>> face_vt(mesh.n_faces());
  std::vector<std::array<int, 3>> face_vertex(mesh.n_faces());
  for (auto f : mesh.faces()) {
    // Corner order of the face as OpenMesh stores it, starting at f.halfedge().from() -- the
    // same order Connectivity::face_vertices uses.
    auto h = f.halfedge();
    for (int i = 0; i < 3; ++i, h = h.next()) face_vertex[f.idx()][i] = h.from().idx();
  }
  int next = 0;
  std::string vt_lines;
  for (size_t f = 0; f < uv.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      auto [it, inserted] = index.emplace(std::make_pair(face_vertex[f][i], uv[f][i]), next);
      if (inserted) {
        std::snprintf(buf, sizeof buf, "vt %.17g %.17g\n", uv[f][i][0], uv[f][i][1]);
        vt_lines += buf;
        ++next;
      }
      face_vt[f][i] = it->second;
    }
  out << vt_lines;
  for (size_t f = 0; f < uv.size(); ++f) {
    out << "f";
    for (int i = 0; i < 3; ++i) out << ' ' << face_vertex[f][i] + 1 << '/' << face_vt[f][i] + 1;
    out << '\n';
  }
  if (!out) throw InvalidInput("cannot write '" + path + "'");
}

void write_uv_svg(const std::string& path, const Connectivity& c, const CornerUvs& uv_in, const SvgOptions& opts) {
  const CornerUvs uv = normalized_uvs(uv_in);
  std::ofstream out(path);
  if (!out) throw InvalidInput("cannot write '" + path + "'");
  const double S = opts.size, pad = 8.0;
  auto X = [&](double u) { return pad + u * (S - 2 * pad); };
  auto Y = [&](double v) { return pad + (1.0 - v) * (S - 2 * pad); };  // v up
  char buf[256];
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << S << "\" height=\"" << S << "\" viewBox=\"0 0 " << S
      << ' ' << S << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out << "<g stroke=\"#888\" stroke-width=\"0.3\" fill=\"none\">\n";
  std::string flipped;
  for (size_t f = 0; f < uv.size(); ++f) {
    const auto& t = uv[f];
    const double det = (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]);
    std::snprintf(buf, sizeof buf, "<path d=\"M%.2f %.2fL%.2f %.2fL%.2f %.2fZ\"/>\n", X(t[0][0]), Y(t[0][1]), X(t[1][0]),
                  Y(t[1][1]), X(t[2][0]), Y(t[2][1]));
    out << buf;
    if (det < 0) flipped += buf;
  }
  out << "</g>\n";
  if (!flipped.empty()) out << "<g fill=\"#e33\" fill-opacity=\"0.6\" stroke=\"none\">\n" << flipped << "</g>\n";
  // Seam edges: the face-side copy of each seam edge, in both faces.
  std::set<int> seams(opts.seam_edges.begin(), opts.seam_edges.end());
  out << "<g stroke=\"#d00\" stroke-width=\"1.2\">\n";
  for (size_t f = 0; f < uv.size(); ++f)
    for (int i = 0; i < 3; ++i)
      if (seams.count(c.face_edges[f][i])) {
        const auto& a = uv[f][(i + 1) % 3];
        const auto& b = uv[f][(i + 2) % 3];
        std::snprintf(buf, sizeof buf, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", X(a[0]), Y(a[1]), X(b[0]),
                      Y(b[1]));
        out << buf;
      }
  out << "</g>\n<g fill=\"#05f\">\n";
  std::set<int> zeros(opts.zero_vertices.begin(), opts.zero_vertices.end());
  std::set<std::pair<long long, long long>> drawn;
  for (size_t f = 0; f < uv.size(); ++f)
    for (int i = 0; i < 3; ++i)
      if (zeros.count(c.face_vertices[f][i])) {
        const auto& p = uv[f][i];
        const auto key = std::make_pair(std::llround(p[0] * 1e6), std::llround(p[1] * 1e6));
        if (!drawn.insert(key).second) continue;
        std::snprintf(buf, sizeof buf, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"4\"/>\n", X(p[0]), Y(p[1]));
        out << buf;
      }
  out << "</g>\n</svg>\n";
}

}  // namespace hqd

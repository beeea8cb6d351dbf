#include "hqd/mesh_io.h"

#include "hqd/errors.h"

#include "graph_search.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <map>
#include <numeric>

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

[[noreturn]] void malformed(const std::string& path, const std::string& why) {
  throw InvalidInput("cannot parse mesh file '" + path + "': " + why);
}

// A token of a file quoted in a message: printable ASCII, at most 40 characters.
std::string shown(const std::string& token) {
  std::string out = "'";
  for (size_t i = 0; i < token.size() && i < 40; ++i)
    out += (token[i] >= 0x20 && token[i] < 0x7f) ? token[i] : '?';
  return out + (token.size() > 40 ? "...'" : "'");
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// ASCII OFF (the shared meshes' format) is read here rather than by OpenMesh, whose reader
// takes no comment after the magic and reserves whatever the header declares before reading a
// vertex (a corrupt count asked for gigabytes, found by tests/fuzz/fuzz_mesh_io).  '#' starts a
// comment anywhere; the counts may follow the magic on its line; extra numbers on a vertex or
// face line (colours, normals) are ignored.
void read_off(const std::string& path, const std::string& text, MeshSoup& soup) {
  std::istringstream in(text);
  std::vector<std::string> t;  // the tokens of the current line
  auto next_line = [&] {       // the next line with a token outside comments
    std::string line;
    while (std::getline(in, line)) {
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ls(line);
      t.clear();
      for (std::string w; ls >> w;) t.push_back(w);
      if (!t.empty()) return true;
    }
    return false;
  };
  if (!next_line()) malformed(path, "empty OFF file");
  // The magic: [ST][C][N]OFF (texture coordinates, colours and normals follow x y z on a vertex
  // line, and are ignored).  4OFF, nOFF and binary OFF are not read.
  const std::string magic = t[0];  // a copy: next_line() below reuses t
  const size_t off = magic.size() >= 3 ? magic.size() - 3 : 0;
  const std::string prefix = magic.substr(0, off);
  if (magic.compare(off, std::string::npos, "OFF") != 0 ||
      !(prefix.empty() || prefix == "C" || prefix == "N" || prefix == "CN" || prefix == "ST" || prefix == "STC" ||
        prefix == "STN" || prefix == "STCN"))
    malformed(path, "not an OFF file, or an OFF variant that is not read (" + shown(magic) + ")");
  if (t.size() > 1 && t[1] == "BINARY") malformed(path, "binary OFF is not read");
  auto integer = [&](const std::string& w, const char* what) {
    char* end = nullptr;
    errno = 0;
    const long long x = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE || x < 0 || x > std::numeric_limits<int>::max())
      malformed(path, std::string("bad ") + what + " " + shown(w));
    return static_cast<int>(x);
  };
  // Single precision, as OpenMesh's OFF reader (and Blender) store coordinates: results stay
  // those of the files read before.
  auto real = [&](const std::string& w) {
    char* end = nullptr;
    const double x = std::strtof(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0') malformed(path, "bad coordinate " + shown(w));
    return x;
  };
  if (t.size() == 1 && !next_line()) malformed(path, "bad OFF header");
  const size_t c0 = t[0] == magic ? 1 : 0;
  if (t.size() < c0 + 2) malformed(path, "bad OFF header");
  const int nv = integer(t[c0], "vertex count"), nf = integer(t[c0 + 1], "face count");
  // Each vertex and face takes a line of its own: a header beyond the file's lines is corrupt,
  // and nothing is allocated for it.
  const long long lines = std::count(text.begin(), text.end(), '\n') + 1;
  if (static_cast<long long>(nv) + nf > lines)
    malformed(path, "header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                        " faces in a file of " + std::to_string(lines) + " lines");
  soup.points.reserve(nv);
  for (int v = 0; v < nv; ++v) {
    if (!next_line())
      malformed(path, "header declares " + std::to_string(nv) + " vertices, " + std::to_string(v) + " were read");
    if (t.size() < 3) malformed(path, "vertex " + std::to_string(v) + " has fewer than 3 coordinates");
    soup.points.push_back({real(t[0]), real(t[1]), real(t[2])});
  }
  std::vector<int> idx;
  for (int f = 0; f < nf; ++f) {
    if (!next_line())
      malformed(path, "header declares " + std::to_string(nf) + " faces, " + std::to_string(f) + " were read");
    const int k = integer(t[0], "corner count");
    if (k < 3) malformed(path, "face " + std::to_string(f) + " has " + std::to_string(k) + " corners");
    if (static_cast<long long>(t.size()) - 1 < k)
      malformed(path, "face " + std::to_string(f) + " lists fewer than its " + std::to_string(k) + " corners");
    idx.resize(k);
    for (int i = 0; i < k; ++i) idx[i] = integer(t[1 + i], "vertex index");
    if (k > 3) ++soup.polygons_triangulated;
    for (int i = 1; i + 1 < k; ++i) soup.triangles.push_back({idx[0], idx[i], idx[i + 1]});
  }
}

// OBJ is read here too: OpenMesh's OBJ reader fails an assertion (which aborts the process:
// Debian builds OpenMesh with assertions) on some malformed face lines, found by
// tests/fuzz/fuzz_mesh_io.  Only v and f lines matter: "v x y z" (more numbers, w or colours,
// ignored) and "f" with corners i, i/t, i//n or i/t/n, 1-based or negative (relative to the
// vertices read so far); every other line (vt, vn, g, o, s, usemtl, mtllib, l, p, #) is skipped.
// Coordinates in single precision, as OpenMesh's reader stores them.
void read_obj(const std::string& path, const std::string& text, MeshSoup& soup) {
  std::istringstream in(text);
  std::string line;
  long long number = 0;
  std::vector<int> idx;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    auto bad = [&](const std::string& why) { malformed(path, "line " + std::to_string(number) + ": " + why); };
    if (key == "v") {
      std::array<double, 3> p{};
      for (double& x : p) {
        std::string w;
        char* end = nullptr;
        if (!(ls >> w)) bad("a vertex needs 3 coordinates");
        x = std::strtof(w.c_str(), &end);
        if (end == w.c_str() || *end != '\0') bad("bad coordinate " + shown(w));
      }
      soup.points.push_back(p);
    } else if (key == "f") {
      idx.clear();
      for (std::string w; ls >> w;) {
        const std::string first = w.substr(0, w.find('/'));
        char* end = nullptr;
        errno = 0;
        const long long i = std::strtoll(first.c_str(), &end, 10);
        if (end == first.c_str() || *end != '\0' || errno == ERANGE || i == 0)
          bad("bad face corner " + shown(w));
        const long long n = static_cast<long long>(soup.points.size());
        const long long k = i > 0 ? i - 1 : n + i;  // -1 is the last vertex read
        if (k < 0 || k >= std::numeric_limits<int>::max()) bad("face corner " + shown(w) + " is out of range");
        idx.push_back(static_cast<int>(k));
      }
      if (idx.size() < 3) bad("a face needs at least 3 corners");
      if (idx.size() > 3) ++soup.polygons_triangulated;
      for (size_t i = 1; i + 1 < idx.size(); ++i) soup.triangles.push_back({idx[0], idx[i], idx[i + 1]});
    }
  }
}

// PLY is read here too.  OpenMesh's reader trusts the file: a property line before any element
// line wrote through an empty list (a segfault), and declared counts, in the header or as a
// face's list length, were reserved before reading (gigabytes), all found by
// tests/fuzz/fuzz_mesh_io.  Here the header is checked line by line (magic, format, comment /
// obj_info / element NAME COUNT / property TYPE NAME / property list T1 T2 NAME, properties
// after an element, end_header), and the body, ASCII or binary of either byte order, is read
// element by element with every value bounds-checked: a count larger than what is left of the
// file is an error, not an allocation.  The "vertex" element's x, y, z and the "face" element's
// vertex_indices (or vertex_index) list are kept; other elements and properties are skipped.
struct PlyProperty {
  std::string name, type, count_type;  // count_type non-empty for a list
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
};

int ply_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "double" || type == "float64") return 8;
  return 4;  // int, uint, float and their sized names
}

void read_ply(const std::string& path, const std::string& text, MeshSoup& soup) {
  static const std::set<std::string> types = {"char",  "uchar",  "short",  "ushort", "int",    "uint",
                                              "float", "double", "int8",   "uint8",  "int16",  "uint16",
                                              "int32", "uint32", "float32", "float64"};
  // Header.
  size_t pos = 0;
  int number = 0;
  std::string format;
  std::vector<PlyElement> elements;
  auto bad = [&](const std::string& why) { malformed(path, "PLY header line " + std::to_string(number) + ": " + why); };
  for (bool done = false; !done;) {
    if (pos >= text.size()) malformed(path, "PLY header has no end_header");
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> w;
    for (std::string x; ls >> x;) w.push_back(x);
    if (number == 1) {
      if (w.size() != 1 || w[0] != "ply") bad("expected 'ply'");
    } else if (number == 2) {
      if (w.size() != 3 || w[0] != "format" ||
          (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        bad("expected 'format ascii|binary_little_endian|binary_big_endian VERSION'");
      format = w[1];
    } else if (w.empty()) {
      bad("empty line");
    } else if (w[0] == "comment" || w[0] == "obj_info") {
    } else if (w[0] == "end_header") {
      done = true;
    } else if (w[0] == "element") {
      char* end = nullptr;
      const double n = w.size() == 3 ? std::strtod(w[2].c_str(), &end) : -1.0;
      if (w.size() != 3 || end == w[2].c_str() || *end != '\0' || !(n >= 0.0) || n != std::floor(n))
        bad("expected 'element NAME COUNT'");
      if (n > static_cast<double>(text.size()))
        malformed(path, "PLY header declares " + w[2] + " " + shown(w[1]) + " elements in a file of " +
                            std::to_string(text.size()) + " bytes");
      elements.push_back({w[1], static_cast<long long>(n), {}});
    } else if (w[0] == "property") {
      const bool scalar = w.size() == 3 && types.count(w[1]);
      const bool list = w.size() == 5 && w[1] == "list" && types.count(w[2]) && types.count(w[3]);
      if (!scalar && !list) bad("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      if (elements.empty()) bad("a property before any element");
      elements.back().props.push_back(scalar ? PlyProperty{w[2], w[1], ""} : PlyProperty{w[4], w[3], w[2]});
    } else {
      bad("unknown keyword " + shown(w[0]));
    }
  }
  // Body: one value at a time, as a double (integers up to 2^53 are exact).
  const bool ascii = format == "ascii";
  const uint16_t one = 1;
  const bool little = *reinterpret_cast<const unsigned char*>(&one) == 1;
  const bool swap = format == (little ? "binary_big_endian" : "binary_little_endian");
  pos = std::min(pos, text.size());  // end_header may be the last line, without its newline
  std::istringstream tokens(ascii ? text.substr(pos) : std::string());
  std::string where;  // the element being read, for messages
  auto value = [&](const std::string& type) -> double {
    if (ascii) {
      std::string w;
      if (!(tokens >> w)) malformed(path, "the file ends inside " + where);
      char* end = nullptr;
      const double x = std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0') malformed(path, "bad value " + shown(w) + " in " + where);
      return x;
    }
    const int n = ply_size(type);
    if (pos + n > text.size()) malformed(path, "the file ends inside " + where);
    unsigned char b[8];
    std::memcpy(b, text.data() + pos, n);
    pos += n;
    if (swap) std::reverse(b, b + n);
    auto as = [&](auto x) {
      std::memcpy(&x, b, sizeof x);
      return static_cast<double>(x);
    };
    if (type == "char" || type == "int8") return as(int8_t{});
    if (type == "uchar" || type == "uint8") return as(uint8_t{});
    if (type == "short" || type == "int16") return as(int16_t{});
    if (type == "ushort" || type == "uint16") return as(uint16_t{});
    if (type == "int" || type == "int32") return as(int32_t{});
    if (type == "uint" || type == "uint32") return as(uint32_t{});
    if (type == "float" || type == "float32") return as(float{});
    return as(double{});
  };
  // The file's size bounds a list's length (each value takes at least a byte); the values are
  // read one by one, so a long list that is not there ends in "the file ends inside".
  auto list_length = [&](const PlyProperty& p) {
    const double n = value(p.count_type);
    if (!(n >= 0.0) || n != std::floor(n) || n > static_cast<double>(text.size()))
      malformed(path, "bad list length " + (std::ostringstream() << n).str() + " in " + where);
    return static_cast<long long>(n);
  };
  std::vector<int> idx;
  for (const auto& el : elements) {
    const bool is_vertex = el.name == "vertex", is_face = el.name == "face";
    int cx = -1, cy = -1, cz = -1, ci = -1;
    for (int k = 0; k < static_cast<int>(el.props.size()); ++k) {
      const auto& p = el.props[k];
      if (is_vertex && p.count_type.empty()) {
        if (p.name == "x") cx = k;
        if (p.name == "y") cy = k;
        if (p.name == "z") cz = k;
      }
      if (is_face && !p.count_type.empty() && (p.name == "vertex_indices" || p.name == "vertex_index")) ci = k;
    }
    if (is_vertex && (cx < 0 || cy < 0 || cz < 0)) malformed(path, "the PLY vertex element has no x, y and z");
    if (is_face && ci < 0) malformed(path, "the PLY face element has no vertex_indices list");
    for (long long i = 0; i < el.count; ++i) {
      where = el.name + " " + std::to_string(i);
      std::array<double, 3> p{};
      idx.clear();
      for (int k = 0; k < static_cast<int>(el.props.size()); ++k) {
        const auto& prop = el.props[k];
        if (prop.count_type.empty()) {
          const double x = value(prop.type);
          if (k == cx) p[0] = x;
          if (k == cy) p[1] = x;
          if (k == cz) p[2] = x;
          continue;
        }
        const long long n = list_length(prop);
        for (long long j = 0; j < n; ++j) {
          const double x = value(prop.type);
          if (k == ci) {
            if (!(x >= 0.0) || x > std::numeric_limits<int>::max() || x != std::floor(x))
              malformed(path, "bad vertex index in " + where);
            idx.push_back(static_cast<int>(x));
          }
        }
      }
      if (is_vertex) {
        soup.points.push_back(p);
      } else if (is_face) {
        if (idx.size() < 3) malformed(path, where + " has " + std::to_string(idx.size()) + " corners");
        if (idx.size() > 3) ++soup.polygons_triangulated;
        for (size_t j = 1; j + 1 < idx.size(); ++j) soup.triangles.push_back({idx[0], idx[j], idx[j + 1]});
      }
    }
  }
}

// STL is read here as well, so that no reader of untrusted files is left to OpenMesh.  Binary
// when the size is 84 + 50 n for the count n at byte 80 (whatever the first bytes say), else
// ASCII ("vertex x y z" triples between "outer loop" and "endloop").  STL stores corners, not
// vertices: corners at the same single-precision position are one vertex, numbered in order of
// first appearance (as OpenMesh's reader did).
void read_stl(const std::string& path, const std::string& text, MeshSoup& soup) {
  std::map<std::array<float, 3>, int> index;
  auto corner = [&](const std::array<float, 3>& p) {
    const auto [it, fresh] = index.emplace(p, static_cast<int>(soup.points.size()));
    if (fresh) soup.points.push_back({p[0], p[1], p[2]});
    return it->second;
  };
  uint32_t n = 0;
  if (text.size() >= 84) std::memcpy(&n, text.data() + 80, 4);  // little-endian, as the format says
  if (text.size() >= 84 && text.size() == 84 + 50ull * n) {
    const uint16_t one = 1;
    const bool little = *reinterpret_cast<const unsigned char*>(&one) == 1;
    for (uint32_t f = 0; f < n; ++f) {
      std::array<int, 3> t{};
      for (int c = 0; c < 3; ++c) {
        std::array<float, 3> p{};
        for (int i = 0; i < 3; ++i) {
          unsigned char b[4];
          std::memcpy(b, text.data() + 84 + 50ull * f + 12 + 12 * c + 4 * i, 4);
          if (!little) std::reverse(b, b + 4);
          std::memcpy(&p[i], b, 4);
        }
        t[c] = corner(p);
      }
      soup.triangles.push_back(t);
    }
    return;
  }
  std::istringstream in(text);
  std::string w;
  if (!(in >> w) || w != "solid") malformed(path, "neither a binary STL (size 84 + 50 n) nor an ASCII one ('solid')");
  std::vector<int> loop;
  long long facet = 0;
  while (in >> w) {
    if (w == "vertex") {
      std::array<float, 3> p{};
      for (float& x : p) {
        std::string t;
        char* end = nullptr;
        if (!(in >> t)) malformed(path, "the file ends inside facet " + std::to_string(facet));
        x = std::strtof(t.c_str(), &end);
        if (end == t.c_str() || *end != '\0') malformed(path, "bad coordinate " + shown(t) + " in facet " + std::to_string(facet));
      }
      loop.push_back(corner(p));
    } else if (w == "endloop") {
      if (loop.size() != 3)
        malformed(path, "facet " + std::to_string(facet) + " has " + std::to_string(loop.size()) + " vertices, not 3");
      soup.triangles.push_back({loop[0], loop[1], loop[2]});
      loop.clear();
      ++facet;
    }
  }
}

}  // namespace

MeshSoup read_soup(const std::string& path) {
  static Silence silence;  // OpenMesh's reader reports through its own streams; the core never prints.
  {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InvalidInput("'" + path + "' is a folder, not a mesh file");
    std::ifstream probe(path);
    if (!probe) throw InvalidInput("cannot open mesh file '" + path + "'");
  }
  MeshSoup soup;
  const std::string text = file_text(path);
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (ext == ".obj") {
    read_obj(path, text, soup);
  } else if (ext == ".off") {
    read_off(path, text, soup);
  } else if (ext == ".ply") {
    read_ply(path, text, soup);
  } else if (ext == ".stl") {
    read_stl(path, text, soup);
  } else {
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

  // Undirected edges with their faces and directions: every good face's sides, sorted by edge
  // (then face, the order they were met in); a run of one key is one edge.
  struct Side {
    long long key;
    int face;
    bool forward;  // used as (lo -> hi)
  };
  auto key = [nv](int a, int b) { return static_cast<long long>(std::min(a, b)) * nv + std::max(a, b); };
  std::vector<Side> sides;
  sides.reserve(static_cast<size_t>(r.faces) * 3);
  for (int f = 0; f < r.faces; ++f) {
    if (!good[f]) continue;
    const auto& t = soup.triangles[f];
    for (int i = 0; i < 3; ++i) sides.push_back({key(t[i], t[(i + 1) % 3]), f, t[i] < t[(i + 1) % 3]});
  }
  std::sort(sides.begin(), sides.end(),
            [](const Side& x, const Side& y) { return x.key != y.key ? x.key < y.key : x.face < y.face; });
  std::vector<long long> edge_key;
  std::vector<int> edge_begin;
  for (size_t i = 0; i < sides.size(); ++i)
    if (i == 0 || sides[i].key != sides[i - 1].key) edge_key.push_back(sides[i].key), edge_begin.push_back(static_cast<int>(i));
  edge_begin.push_back(static_cast<int>(sides.size()));
  r.edges = static_cast<int>(edge_key.size());

  detail::DisjointSets boundary_sets(nv);
  std::vector<char> on_boundary(nv, 0);
  for (size_t e = 0; e < edge_key.size(); ++e) {
    const long long k = edge_key[e];
    const int a = static_cast<int>(k / nv), b = static_cast<int>(k % nv);
    const int first = edge_begin[e], uses = edge_begin[e + 1] - first;
    if (uses == 1) {
      ++r.boundary_edges;
      boundary_sets.unite(a, b);
      on_boundary[a] = on_boundary[b] = 1;
    } else if (uses > 2) {
      ++r.non_manifold_edges;
    } else {
      if (sides[first].forward == sides[first + 1].forward) ++r.inconsistent_edges;
      // Delaunay test: the two angles opposite the edge sum to at most pi.
      double cot_sum = 0.0;
      for (int i = first; i < first + 2; ++i) {
        const auto& t = soup.triangles[sides[i].face];
        int c = t[0] + t[1] + t[2] - a - b;
        const auto u = sub(soup.points[a], soup.points[c]), w = sub(soup.points[b], soup.points[c]);
        const auto n = cross(u, w);
        cot_sum += dot(u, w) / std::sqrt(dot(n, n));
      }
      if (cot_sum < -1e-12) ++r.non_delaunay_edges;
    }
  }
  std::vector<Side>().swap(sides);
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
  std::vector<int> vf_begin(nv + 1, 0), vf;
  for (int f = 0; f < r.faces; ++f)
    if (good[f])
      for (int i : soup.triangles[f]) ++vf_begin[i + 1];
  for (int v = 0; v < nv; ++v) vf_begin[v + 1] += vf_begin[v];
  vf.resize(vf_begin[nv]);
  {
    std::vector<int> fill(vf_begin.begin(), vf_begin.end() - 1);
    for (int f = 0; f < r.faces; ++f)
      if (good[f])
        for (int i : soup.triangles[f]) vf[fill[i]++] = f;
  }
  // Every good face on an edge v-o is one of v's, so the faces at v that name o are all the
  // faces on that edge: a run of exactly two is a manifold edge, which joins its two faces.
  std::vector<std::pair<int, int>> at_other;  // (other endpoint, local face index)
  for (int v = 0; v < nv; ++v) {
    const int b = vf_begin[v], n = vf_begin[v + 1] - b;
    if (n < 2) continue;
    detail::DisjointSets fan(n);
    at_other.clear();
    for (int i = 0; i < n; ++i)
      for (int o : soup.triangles[vf[b + i]])
        if (o != v) at_other.push_back({o, i});
    std::sort(at_other.begin(), at_other.end());
    for (size_t k = 0; k < at_other.size();) {
      size_t end = k + 1;
      while (end < at_other.size() && at_other[end].first == at_other[k].first) ++end;
      if (end - k == 2) fan.unite(at_other[k].second, at_other[k + 1].second);
      k = end;
    }
    int fans = 0;
    for (int i = 0; i < n; ++i) fans += fan.find(i) == i;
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
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t v = 0; v < soup.points.size(); ++v)
    for (int k = 0; k < 3; ++k) {
      const double x = soup.points[v][k];
      if (!std::isfinite(x)) throw InvalidInput("vertex " + std::to_string(v) + " has a non-finite coordinate");
      lo[k] = std::min(lo[k], x), hi[k] = std::max(hi[k], x);
    }
  // Squared lengths and areas leave double's range beyond these (coordinates of 1e150 read as
  // degenerate faces); the map does not depend on the mesh's size.
  double reach = 0.0, span = 0.0;
  for (int k = 0; k < 3; ++k) reach = std::max({reach, std::abs(lo[k]), std::abs(hi[k])}), span = std::max(span, hi[k] - lo[k]);
  char buf[200];
  if (reach > 1e100) {
    std::snprintf(buf, sizeof buf, "the mesh's coordinates reach %.3g; scale it below 1e100 (the map does not depend on its size)", reach);
    throw InvalidInput(buf);
  }
  if (span > 0.0 && span < 1e-100) {
    std::snprintf(buf, sizeof buf, "the mesh spans only %.3g; scale it above 1e-100 (the map does not depend on its size)", span);
    throw InvalidInput(buf);
  }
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

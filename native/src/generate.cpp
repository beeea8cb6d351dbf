// generate.cpp -- procedural closed surfaces: implicit pretzel -> marching tetrahedra ->
// isotropic remeshing with projection -> Delaunay flips.  See hqd/generate.h.
#include "hqd/generate.h"

#include "hqd/errors.h"
#include "parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace hqd {
namespace {

using detail::parallel_for;

using Vec3 = OpenMesh::Vec3d;
constexpr double kPi = 3.14159265358979323846;

// ---- shape ------------------------------------------------------------------------------------
constexpr double kBigR = 1.0;     // big radius of every torus
constexpr double kTubeR = 0.38;   // tube radius
constexpr double kSpacing = 1.8;  // distance between neighbouring torus centres
constexpr double kBlend = 0.45;   // smooth-union width (cubic, C2 blend)
constexpr double kBlendDrop = kBlend / 6.0;  // the most one blend lowers the plain minimum
constexpr double kMaxVertices = 2.0e6;

struct Shape {
  int genus = 1;
  double x0 = 0.0;  // centre of torus 0

  explicit Shape(int g) : genus(g), x0(-0.5 * (g - 1) * kSpacing) {}
  double center(int i) const { return x0 + i * kSpacing; }

  static double torus(const Vec3& p, double cx, Vec3* grad) {
    const double dx = p[0] - cx, y = p[1], z = p[2];
    const double rho = std::sqrt(dx * dx + y * y);
    const double q = rho - kBigR;
    const double s = std::sqrt(q * q + z * z);
    if (grad) {
      const double cx_ = rho > 1e-300 ? dx / rho : 1.0, cy_ = rho > 1e-300 ? y / rho : 0.0;
      if (s > 1e-300) {
        *grad = Vec3(q / s * cx_, q / s * cy_, z / s);
      } else {
        *grad = Vec3(0.0, 0.0, 1.0);
      }
    }
    return s - kTubeR;
  }

  // Smooth union of the (at most three) tori nearest in x.  Far from the surface (|f| > 1) this
  // is a windowed approximation, but its sign is always right: a point inside torus i always has
  // i in its window.  It is 1-Lipschitz near the surface.
  double value(const Vec3& p, Vec3* grad) const {
    int i0 = static_cast<int>(std::lround((p[0] - x0) / kSpacing));
    i0 = std::max(0, std::min(genus - 1, i0));
    const int lo = std::max(0, i0 - 1), hi = std::min(genus - 1, i0 + 1);
    Vec3 gf(0.0, 0.0, 0.0), gt;
    double f = torus(p, center(lo), grad ? &gf : nullptr);
    for (int i = lo + 1; i <= hi; ++i) {
      const double t = torus(p, center(i), grad ? &gt : nullptr);
      // Cubic smooth minimum: min(f, t) - h^3 k / 6 with h = max(k - |f - t|, 0) / k.
      const double h = std::max(kBlend - std::abs(f - t), 0.0) / kBlend;
      const double w = 0.5 * h * h;  // weight of the larger argument in the gradient
      if (f <= t) {
        f = f - h * h * h * kBlendDrop;
        if (grad) gf = gf * (1.0 - w) + gt * w;
      } else {
        f = t - h * h * h * kBlendDrop;
        if (grad) gf = gt * (1.0 - w) + gf * w;
      }
    }
    if (grad) *grad = gf;
    return f;
  }

  // Exact SDF of the plain union of all tori (1-Lipschitz).  value() >= union_sdf - 2 kBlendDrop
  // everywhere (two blends at most), and value() < 0 wherever union_sdf < 0.
  double union_sdf(const Vec3& p) const {
    double f = 1e300;
    for (int i = 0; i < genus; ++i) f = std::min(f, torus(p, center(i), nullptr));
    return f;
  }

  // Newton steps along the gradient onto f = 0; every step is at most max_step long.
  Vec3 project(Vec3 p, double max_step) const {
    for (int it = 0; it < 12; ++it) {
      Vec3 g;
      const double f = value(p, &g);
      const double g2 = g.sqrnorm();
      if (g2 < 1e-20) break;
      Vec3 step = g * (f / g2);
      const double len = step.norm();
      if (len > max_step) step *= max_step / len;
      p -= step;
      if (len < 1e-13) break;
    }
    return p;
  }

  Vec3 normal(const Vec3& p) const {
    Vec3 g;
    value(p, &g);
    const double n = g.norm();
    return n > 1e-300 ? g / n : Vec3(0.0, 0.0, 1.0);
  }
};

// ---- marching tetrahedra ----------------------------------------------------------------------
struct Soup {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> faces;
};

// Kuhn (Freudenthal) split of every grid cube into 6 tetrahedra around the main diagonal; all
// cubes are split the same way, so the tetrahedra form a conforming mesh.  Corners are 3-bit
// codes (bit 0 = +x, bit 1 = +y, bit 2 = +z); the two ends of every tet edge have nested codes
// (lower = a & b, upper = a | b), so an edge is named by its lower grid vertex and a direction.
Soup marching_tetrahedra(const Shape& shape, double h) {
  const double m = 2.0 * kBlendDrop + 2.0 * h;
  const double xmin = shape.center(0) - kBigR - kTubeR - m;
  const double xmax = shape.center(shape.genus - 1) + kBigR + kTubeR + m;
  const double ymax = kBigR + kTubeR + m, zmax = kTubeR + m;
  const int nx = static_cast<int>(std::ceil((xmax - xmin) / h)) + 1;
  const int ny = static_cast<int>(std::ceil(2.0 * ymax / h)) + 1;
  const int nz = static_cast<int>(std::ceil(2.0 * zmax / h)) + 1;
  // Centre the grid on the shape.
  const double ox = 0.5 * (xmin + xmax) - 0.5 * (nx - 1) * h;
  const double oy = -0.5 * (ny - 1) * h, oz = -0.5 * (nz - 1) * h;
  auto grid_point = [&](int i, int j, int l) { return Vec3(ox + i * h, oy + j * h, oz + l * h); };

  // Coarse culling: blocks of B^3 cells far from the surface get a constant sign.
  constexpr int B = 4;
  const int bx = (nx + B - 1) / B, by = (ny + B - 1) / B;
  const double block_radius = std::sqrt(3.0) * 0.5 * B * h + 2.0 * h;  // + one cell of margin

  const double tiny = 1e-9 * h;  // grid values are moved at least this far from 0
  const std::size_t plane = static_cast<std::size_t>(nx) * ny;
  std::vector<double> bottom(plane), top(plane);
  std::vector<signed char> block_state(static_cast<std::size_t>(bx) * by);  // 0 eval, +-1 fixed

  auto eval_slice = [&](int l, std::vector<double>& out) {
    parallel_for(ny, 16, [&](int j0, int j1) {
      for (int j = j0; j < j1; ++j) {
        for (int i = 0; i < nx; ++i) {
          const signed char st = block_state[static_cast<std::size_t>(j / B) * bx + i / B];
          double v;
          if (st != 0) {
            v = st;
          } else {
            v = shape.value(grid_point(i, j, l), nullptr);
            if (std::abs(v) < tiny) v = tiny;  // never exactly 0: output is then manifold
          }
          out[static_cast<std::size_t>(j) * nx + i] = v;
        }
      }
    });
  };
  auto classify_blocks = [&](int block_layer) {
    parallel_for(by, 4, [&](int b0, int b1) {
      for (int jb = b0; jb < b1; ++jb) {
        for (int ib = 0; ib < bx; ++ib) {
          const Vec3 c = grid_point(ib * B, jb * B, block_layer * B) + Vec3(0.5 * B * h);
          const double d = shape.union_sdf(c);
          signed char st = 0;
          // value() >= union_sdf - 2 kBlendDrop and value() <= union_sdf inside a torus.
          if (d - block_radius > 2.0 * kBlendDrop) st = 1;
          else if (d + block_radius < 0.0) st = -1;
          block_state[static_cast<std::size_t>(jb) * bx + ib] = st;
        }
      }
    });
  };

  // Vertex ids of the sign-changing edges: in-plane edges (dirs x, y, xy) of the bottom and top
  // layers, and the slab edges (dirs z, xz, yz, xyz) from the bottom layer up.
  std::vector<int> ids_bottom(plane * 3, -1), ids_top(plane * 3, -1), ids_slab(plane * 4, -1);
  Soup soup;

  static const int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  auto offs = [](int code) { return std::array<int, 3>{code & 1, (code >> 1) & 1, (code >> 2) & 1}; };
  auto det_codes = [&](int a, int b, int c, int d) {
    const auto A = offs(a), Bv = offs(b), C = offs(c), D = offs(d);
    const int u[3] = {Bv[0] - A[0], Bv[1] - A[1], Bv[2] - A[2]};
    const int v[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    const int w[3] = {D[0] - A[0], D[1] - A[1], D[2] - A[2]};
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
  };

  classify_blocks(0);
  eval_slice(0, top);
  for (int l = 0; l + 1 < nz; ++l) {
    std::swap(bottom, top);
    std::swap(ids_bottom, ids_top);
    std::fill(ids_top.begin(), ids_top.end(), -1);
    std::fill(ids_slab.begin(), ids_slab.end(), -1);
    if ((l + 1) % B == 0) classify_blocks((l + 1) / B);
    eval_slice(l + 1, top);

    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        double val[8];
        bool any_neg = false, any_pos = false;
        for (int c = 0; c < 8; ++c) {
          const auto& layer = (c & 4) ? top : bottom;
          val[c] = layer[static_cast<std::size_t>(j + ((c >> 1) & 1)) * nx + i + (c & 1)];
          (val[c] < 0 ? any_neg : any_pos) = true;
        }
        if (!(any_neg && any_pos)) continue;

        auto vertex = [&](int ca, int cb) {
          const int lower = ca & cb, upper = ca | cb, dir = upper ^ lower;
          const int li = i + (lower & 1), lj = j + ((lower >> 1) & 1);
          const std::size_t base = static_cast<std::size_t>(lj) * nx + li;
          int* slot;
          if ((dir & 4) == 0) {
            slot = ((lower & 4) ? ids_top.data() : ids_bottom.data()) + base * 3 + (dir - 1);
          } else {
            slot = ids_slab.data() + base * 4 + (dir - 4);
          }
          if (*slot < 0) {
            const double va = val[lower], vb = val[upper];
            const double t = va / (va - vb);
            const Vec3 pa = grid_point(li, lj, l + ((lower >> 2) & 1));
            const auto d = offs(dir);
            *slot = static_cast<int>(soup.points.size());
            soup.points.push_back(pa + Vec3(d[0], d[1], d[2]) * (t * h));
          }
          return *slot;
        };

        for (const auto& pm : kPerm) {
          const int t0 = 0, t1 = 1 << pm[0], t2 = t1 | (1 << pm[1]), t3 = 7;
          const int tv[4] = {t0, t1, t2, t3};
          int neg[4], pos[4], nn = 0, np = 0;
          for (int c : tv) (val[c] < 0 ? neg[nn++] : pos[np++]) = c;
          if (nn == 0 || np == 0) continue;
          if (nn == 1 || np == 1) {
            const bool lone_neg = nn == 1;
            const int a = lone_neg ? neg[0] : pos[0];
            const int* o = lone_neg ? pos : neg;
            int b = o[0], c = o[1], d = o[2];
            // Triangle (ab, ac, ad) faces away from a iff det(a,b,c,d) > 0; outward means away
            // from a negative lone corner, towards a positive one.
            const bool away = det_codes(a, b, c, d) > 0;
            if (away != lone_neg) std::swap(c, d);
            soup.faces.push_back({vertex(a, b), vertex(a, c), vertex(a, d)});
          } else {
            const int a = neg[0], b = neg[1];
            int c = pos[0], d = pos[1];
            // Quad (ac, ad, bd, bc) is outward iff det(a,b,c,d) > 0.
            if (det_codes(a, b, c, d) < 0) std::swap(c, d);
            const int q0 = vertex(a, c), q1 = vertex(a, d), q2 = vertex(b, d), q3 = vertex(b, c);
            const double d02 = (soup.points[q0] - soup.points[q2]).sqrnorm();
            const double d13 = (soup.points[q1] - soup.points[q3]).sqrnorm();
            if (d02 <= d13) {
              soup.faces.push_back({q0, q1, q2});
              soup.faces.push_back({q0, q2, q3});
            } else {
              soup.faces.push_back({q0, q1, q3});
              soup.faces.push_back({q1, q2, q3});
            }
          }
        }
      }
    }
  }
  return soup;
}

// ---- remeshing on a corner table ----------------------------------------------------------------
// Face f has corners 3f, 3f+1, 3f+2 (counter-clockwise seen from outside); V[c] is the vertex of
// corner c and O[c] the corner facing c across the edge opposite c, which joins V[nx(c)] and
// V[pv(c)].  A dead face has V[3f] == -1, a dead vertex VC[v] == -1.
inline int nx(int c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline int pv(int c) { return c % 3 == 0 ? c + 2 : c - 1; }

double cot_at(const Vec3& apex, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - apex, v = b - apex;
  const double s = (u % v).norm();
  return (u | v) / std::max(s, 1e-300);
}

Vec3 tri_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return (b - a) % (c - a); }

class Remesher {
 public:
  Remesher(const Shape& shape, double target) : shape_(shape), L_(target), max_step_(0.5 * target) {}

  // Takes the marching-tetrahedra soup (closed, manifold, oriented by construction).
  void load(Soup&& soup) {
    P_ = std::move(soup.points);
    const int nv = static_cast<int>(P_.size());
    const int nf = static_cast<int>(soup.faces.size());
    V_.resize(3 * static_cast<std::size_t>(nf));
    for (int f = 0; f < nf; ++f) {
      for (int k = 0; k < 3; ++k) V_[3 * f + k] = soup.faces[f][k];
    }
    soup.faces = {};
    build_opposites(nv);
  }

  void run(int iterations) {
    for (int it = 0; it < iterations; ++it) {
      split_long();
      collapse_short(it == 0 ? 3 : 1);
      if (it == 0) compact();
      flip_valence();
      smooth();
    }
    for (int it = 0; it < 3; ++it) {
      flip_delaunay(10);
      smooth();
    }
    flip_delaunay(30);
    compact();
  }

  // Compact output (valid after run()).
  const std::vector<Vec3>& points() const { return P_; }
  std::vector<std::array<int, 3>> faces() const {
    std::vector<std::array<int, 3>> out(V_.size() / 3);
    for (std::size_t f = 0; f < out.size(); ++f) out[f] = {V_[3 * f], V_[3 * f + 1], V_[3 * f + 2]};
    return out;
  }

 private:
  // ---- connectivity ----
  void build_opposites(int nv) {
    const int nc = static_cast<int>(V_.size());
    // Corners grouped by the start vertex V[nx(c)] of their opposite edge (CSR).
    std::vector<int> start(nv + 1, 0);
    for (int c = 0; c < nc; ++c) ++start[V_[nx(c)] + 1];
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<int> by_start(nc), fill(start.begin(), start.end() - 1);
    for (int c = 0; c < nc; ++c) by_start[fill[V_[nx(c)]]++] = c;
    O_.assign(nc, -1);
    for (int c = 0; c < nc; ++c) {
      const int a = V_[nx(c)], b = V_[pv(c)];
      int twin = -1, count = 0;
      for (int k = start[b]; k < start[b + 1]; ++k) {
        const int e = by_start[k];
        if (V_[pv(e)] == a) {
          twin = e;
          ++count;
        }
      }
      if (count != 1) {
        throw SolverError("generate_surface: internal error, marching tetrahedra edge (" +
                          std::to_string(a) + ", " + std::to_string(b) + ") has " +
                          std::to_string(count) + " twins");
      }
      O_[c] = twin;
    }
    VC_.assign(nv, -1);
    for (int c = 0; c < nc; ++c) VC_[V_[c]] = c;
    for (int v = 0; v < nv; ++v) {
      if (VC_[v] < 0) throw SolverError("generate_surface: internal error, unused vertex");
    }
  }

  // Next corner at the same vertex (clockwise around it).
  int swing(int c) const { return pv(O_[pv(c)]); }

  template <class F>
  void for_ring(int v, const F& f) const {
    const int c0 = VC_[v];
    int c = c0;
    do {
      f(c);
      c = swing(c);
    } while (c != c0);
  }
  int valence(int v) const {
    int n = 0;
    for_ring(v, [&](int) { ++n; });
    return n;
  }
  bool adjacent(int v, int w) const {
    bool found = false;
    for_ring(v, [&](int c) { found = found || V_[nx(c)] == w; });
    return found;
  }
  bool face_alive(int f) const { return V_[3 * f] >= 0; }

  // Flip the edge opposite c: faces (vc,a,b), (vd,b,a) become (vc,a,vd), (vd,b,vc).
  void flip(int c) {
    const int d = O_[c];
    const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
    const int X1 = O_[nx(c)], Y1 = O_[nx(d)];
    V_[pv(c)] = vd;
    V_[pv(d)] = vc;
    O_[c] = Y1;
    O_[Y1] = c;
    O_[d] = X1;
    O_[X1] = d;
    O_[nx(c)] = nx(d);
    O_[nx(d)] = nx(c);
    VC_[a] = nx(c);
    VC_[b] = nx(d);
    VC_[vc] = c;
    VC_[vd] = d;
  }

  // Split the edge opposite c at a new vertex placed at p.
  void split(int c, const Vec3& p) {
    const int d = O_[c];
    const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
    const int X1 = O_[nx(c)], Y1 = O_[nx(d)];
    const int m = static_cast<int>(P_.size());
    P_.push_back(p);
    const int k0 = static_cast<int>(V_.size()), k1 = k0 + 1, k2 = k0 + 2;
    const int l0 = k0 + 3, l1 = k0 + 4, l2 = k0 + 5;
    V_.insert(V_.end(), {vc, m, b, vd, m, a});
    O_.resize(V_.size());
    V_[pv(c)] = m;
    V_[pv(d)] = m;
    O_[c] = l0;
    O_[l0] = c;
    O_[nx(c)] = k2;
    O_[k2] = nx(c);
    O_[k0] = d;
    O_[d] = k0;
    O_[k1] = X1;
    O_[X1] = k1;
    O_[nx(d)] = l2;
    O_[l2] = nx(d);
    O_[l1] = Y1;
    O_[Y1] = l1;
    VC_.push_back(pv(c));
    VC_[a] = nx(c);
    VC_[b] = nx(d);
    VC_[vc] = c;
    VC_[vd] = d;
  }

  // Collapse the edge opposite c, removing a = V[nx(c)] into b = V[pv(c)], which moves to p.
  void collapse(int c, const Vec3& p) {
    const int d = O_[c];
    const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
    const int X1 = O_[nx(c)], X2 = O_[pv(c)], Y1 = O_[nx(d)], Y2 = O_[pv(d)];
    ring_.clear();
    for_ring(a, [&](int k) { ring_.push_back(k); });
    for (int k : ring_) V_[k] = b;
    O_[X1] = X2;
    O_[X2] = X1;
    O_[Y1] = Y2;
    O_[Y2] = Y1;
    for (int f : {c / 3, d / 3}) V_[3 * f] = V_[3 * f + 1] = V_[3 * f + 2] = -1;
    VC_[a] = -1;
    // X1's face contains b and vc, Y1's face contains b (was a) and vd.
    VC_[b] = V_[nx(X1)] == b ? nx(X1) : pv(X1);
    VC_[vc] = V_[nx(X1)] == vc ? nx(X1) : pv(X1);
    VC_[vd] = V_[nx(Y1)] == vd ? nx(Y1) : pv(Y1);
    P_[b] = p;
  }

  // Topology (link condition) and geometry test for collapse(c, P[b]).
  bool can_collapse(int c, double hi2) {
    const int d = O_[c];
    const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
    if (vc == vd || valence(vc) <= 3 || valence(vd) <= 3) return false;
    ++stamp_;
    for_ring(b, [&](int k) { mark_[V_[nx(k)]] = stamp_; });
    const Vec3& pb = P_[b];
    const Vec3& pa = P_[a];
    const int fc = c / 3, fd = d / 3;
    bool ok = true;
    for_ring(a, [&](int k) {
      if (!ok) return;
      const int x = V_[nx(k)], y = V_[pv(k)];
      if (x != vc && x != vd && x != b && mark_[x] == stamp_) ok = false;  // link condition
      if (k / 3 == fc || k / 3 == fd) return;
      if (mark_[x] == stamp_ && mark_[y] == stamp_) ok = false;  // would duplicate a face
      if ((P_[x] - pb).sqrnorm() > hi2) ok = false;
      const Vec3 n_old = tri_normal(pa, P_[x], P_[y]);
      const Vec3 n_new = tri_normal(pb, P_[x], P_[y]);
      const double ln = n_new.norm(), lo = n_old.norm();
      if (ln < 1e-12 * L_ * L_ || (n_new | n_old) < 0.3 * ln * lo) ok = false;
    });
    return ok;
  }

  // After flipping edge (a,b) with opposite c (face a,b,c) and d (face b,a,d), the new faces are
  // (a,d,c) and (b,c,d).  Reject flips that fold the surface.
  bool flip_geometry_ok(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    const Vec3 n1 = tri_normal(a, d, c), n2 = tri_normal(b, c, d);
    const double l1 = n1.norm(), l2 = n2.norm();
    if (l1 < 1e-12 * L_ * L_ || l2 < 1e-12 * L_ * L_) return false;
    if ((n1 | n2) < 0.5 * l1 * l2) return false;
    const Vec3 ref = tri_normal(a, b, c).normalized() + tri_normal(b, a, d).normalized();
    return (n1 | ref) > 0.0 && (n2 | ref) > 0.0;
  }
  bool can_flip(int c) const {
    const int d = O_[c];
    const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
    if (vc == vd || adjacent(vc, vd)) return false;  // the new edge must not exist
    if (valence(a) <= 3 || valence(b) <= 3) return false;
    return flip_geometry_ok(P_[a], P_[b], P_[vc], P_[vd]);
  }

  // ---- passes ----
  void split_long() {
    const double hi2 = (4.0 / 3.0) * L_ * (4.0 / 3.0) * L_;
    for (int pass = 0; pass < 8; ++pass) {
      const int ncorners = static_cast<int>(V_.size());
      int count = 0;
      for (int c = 0; c < ncorners; ++c) {
        if (V_[c] < 0 || c > O_[c]) continue;
        const Vec3& pa = P_[V_[nx(c)]];
        const Vec3& pb = P_[V_[pv(c)]];
        if ((pa - pb).sqrnorm() <= hi2) continue;
        split(c, shape_.project((pa + pb) * 0.5, max_step_));
        ++count;
      }
      if (count == 0) break;
    }
  }

  void collapse_short(int passes) {
    const double lo2 = 0.8 * L_ * 0.8 * L_;
    const double hi2 = (4.0 / 3.0) * L_ * (4.0 / 3.0) * L_;
    mark_.assign(P_.size(), 0);
    stamp_ = 0;
    for (int pass = 0; pass < passes; ++pass) {
      const int ncorners = static_cast<int>(V_.size());
      int count = 0;
      for (int c = 0; c < ncorners; ++c) {
        if (V_[c] < 0 || c > O_[c]) continue;
        const int a = V_[nx(c)], b = V_[pv(c)];
        if ((P_[a] - P_[b]).sqrnorm() >= lo2) continue;
        // Prefer removing the vertex of lower valence (keeps valences near 6).
        int first = c, second = O_[c];  // collapse(first) removes a, collapse(second) removes b
        if (valence(a) > valence(b)) std::swap(first, second);
        for (int k : {first, second}) {
          if (can_collapse(k, hi2)) {
            collapse(k, P_[V_[pv(k)]]);
            ++count;
            break;
          }
        }
      }
      if (count == 0) break;
    }
  }

  void flip_valence() {
    std::vector<int> val(P_.size(), 0);
    for (int c : V_) {
      if (c >= 0) ++val[c];
    }
    auto dev = [](int x) { return (x - 6) * (x - 6); };
    for (int pass = 0; pass < 2; ++pass) {
      const int ncorners = static_cast<int>(V_.size());
      for (int c = 0; c < ncorners; ++c) {
        if (V_[c] < 0 || c > O_[c]) continue;
        const int d = O_[c];
        const int a = V_[nx(c)], b = V_[pv(c)], vc = V_[c], vd = V_[d];
        const int before = dev(val[a]) + dev(val[b]) + dev(val[vc]) + dev(val[vd]);
        const int after = dev(val[a] - 1) + dev(val[b] - 1) + dev(val[vc] + 1) + dev(val[vd] + 1);
        if (after >= before || !can_flip(c)) continue;
        flip(c);
        --val[a];
        --val[b];
        ++val[vc];
        ++val[vd];
      }
    }
  }

  void flip_delaunay(int max_passes) {
    for (int pass = 0; pass < max_passes; ++pass) {
      const int ncorners = static_cast<int>(V_.size());
      int flips = 0;
      for (int c = 0; c < ncorners; ++c) {
        if (V_[c] < 0 || c > O_[c]) continue;
        const int d = O_[c];
        const Vec3 &a = P_[V_[nx(c)]], &b = P_[V_[pv(c)]], &pc = P_[V_[c]], &pd = P_[V_[d]];
        const double before = cot_at(pc, a, b) + cot_at(pd, a, b);
        if (before >= -1e-12) continue;
        const double after = cot_at(a, pc, pd) + cot_at(b, pc, pd);
        if (after <= before || !can_flip(c)) continue;
        flip(c);
        ++flips;
      }
      if (flips == 0) break;
    }
  }

  // Tangential relaxation towards the area-weighted centroid of the one-ring, then projection.
  void smooth() {
    const int nv = static_cast<int>(P_.size());
    std::vector<Vec3> next(P_);
    parallel_for(nv, 2048, [&](int v0, int v1) {
      for (int v = v0; v < v1; ++v) {
        if (VC_[v] < 0) continue;
        const Vec3 p = P_[v];
        Vec3 c(0.0, 0.0, 0.0);
        double wsum = 0.0;
        for_ring(v, [&](int k) {
          const Vec3& x = P_[V_[nx(k)]];
          const Vec3& y = P_[V_[pv(k)]];
          const double w = tri_normal(p, x, y).norm() + 1e-300;
          c += (p + x + y) * (w / 3.0);
          wsum += w;
        });
        c /= wsum;
        const Vec3 n = shape_.normal(p);
        Vec3 d = c - p;
        d -= n * (d | n);
        next[v] = shape_.project(p + d, max_step_);
      }
    });
    P_.swap(next);
  }

  // Drop dead faces and vertices, renumbering both in their current order.
  void compact() {
    const int nv = static_cast<int>(P_.size());
    std::vector<int> vmap(nv, -1);
    int nv2 = 0;
    for (int v = 0; v < nv; ++v) {
      if (VC_[v] >= 0) vmap[v] = nv2++;
    }
    const int nf = static_cast<int>(V_.size() / 3);
    std::vector<int> fmap(nf, -1);
    int nf2 = 0;
    for (int f = 0; f < nf; ++f) {
      if (face_alive(f)) fmap[f] = nf2++;
    }
    auto cmap = [&](int c) { return 3 * fmap[c / 3] + c % 3; };
    std::vector<Vec3> P2(nv2);
    std::vector<int> V2(3 * static_cast<std::size_t>(nf2)), O2(V2.size()), VC2(nv2);
    for (int v = 0; v < nv; ++v) {
      if (vmap[v] >= 0) {
        P2[vmap[v]] = P_[v];
        VC2[vmap[v]] = cmap(VC_[v]);
      }
    }
    for (int f = 0; f < nf; ++f) {
      if (fmap[f] < 0) continue;
      for (int k = 0; k < 3; ++k) {
        V2[3 * fmap[f] + k] = vmap[V_[3 * f + k]];
        O2[3 * fmap[f] + k] = cmap(O_[3 * f + k]);
      }
    }
    P_.swap(P2);
    V_.swap(V2);
    O_.swap(O2);
    VC_.swap(VC2);
  }

  const Shape& shape_;
  double L_;
  double max_step_;
  std::vector<Vec3> P_;
  std::vector<int> V_, O_, VC_;
  std::vector<int> mark_;
  int stamp_ = 0;
  std::vector<int> ring_;
};

void build_mesh(TriMesh& mesh, const std::vector<Vec3>& points,
                const std::vector<std::array<int, 3>>& faces, const char* who) {
  mesh.reserve(points.size(), points.size() + faces.size(), faces.size());
  std::vector<TriMesh::VertexHandle> vh(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) vh[i] = mesh.add_vertex(points[i]);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& t = faces[f];
    const auto fh = mesh.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    if (!fh.is_valid()) {
      throw SolverError(std::string(who) + ": OpenMesh refused face " + std::to_string(f) + " (" +
                        std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " +
                        std::to_string(t[2]) + ")");
    }
  }
}

// About resolution + 1 edges around the tube (so that even resolution 4 keeps the tube round).
double target_edge(int resolution) { return 2.0 * kPi * kTubeR / (resolution + 1.0); }

// Measured: #V ~= (2.47 g + 1) (resolution + 1)^2 (within a few percent for resolution >= 16).
double estimated_vertices(int genus, int resolution) {
  const double n = resolution + 1.0;
  return (2.47 * genus + 1.0) * n * n;
}

}  // namespace

TriMesh generate_surface(const GenerateOptions& opts) {
  if (opts.genus < 1 || opts.genus > 10) {
    throw InvalidInput("generate_surface: genus " + std::to_string(opts.genus) +
                       " out of range (1..10)");
  }
  if (opts.resolution < 4) {
    throw InvalidInput("generate_surface: resolution " + std::to_string(opts.resolution) +
                       " too small (at least 4)");
  }
  if (estimated_vertices(opts.genus, opts.resolution) > kMaxVertices) {
    throw InvalidInput("generate_surface: resolution " + std::to_string(opts.resolution) +
                       " too large for genus " + std::to_string(opts.genus) +
                       " (would exceed about 2M vertices)");
  }
  const Shape shape(opts.genus);
  const double L = target_edge(opts.resolution);
  // The grid must resolve the topology (tube radius 0.38, holes ~0.8 wide) whatever the target.
  const double h = std::min(1.2 * L, kTubeR / 6.0);
  Soup soup = marching_tetrahedra(shape, h);

  Remesher remesher(shape, L);
  remesher.load(std::move(soup));
  remesher.run(5);
  const std::vector<std::array<int, 3>> faces = remesher.faces();
  const std::vector<Vec3>& points = remesher.points();
  TriMesh out;
  build_mesh(out, points, faces, "generate_surface");

  // Sanity: closed and of the requested genus.
  const long chi = static_cast<long>(out.n_vertices()) - static_cast<long>(out.n_edges()) +
                   static_cast<long>(out.n_faces());
  if (chi != 2 - 2 * opts.genus) {
    throw SolverError("generate_surface: internal error, Euler characteristic " +
                      std::to_string(chi) + " instead of " + std::to_string(2 - 2 * opts.genus));
  }
  for (auto he : out.halfedges()) {
    if (out.is_boundary(he)) throw SolverError("generate_surface: internal error, open mesh");
  }
  return out;
}

TriMesh make_torus(int nu, int nv, double R, double r) {
  if (nu < 3) throw InvalidInput("make_torus: nu " + std::to_string(nu) + " < 3");
  if (nv < 3) throw InvalidInput("make_torus: nv " + std::to_string(nv) + " < 3");
  if (!(std::isfinite(R) && std::isfinite(r) && r > 0.0 && R > r)) {
    throw InvalidInput("make_torus: radii R " + std::to_string(R) + ", r " + std::to_string(r) +
                       " need R > r > 0");
  }
  if (static_cast<double>(nu) * nv > 5.0e7) {
    throw InvalidInput("make_torus: grid " + std::to_string(nu) + " x " + std::to_string(nv) +
                       " too large (more than 5e7 vertices)");
  }
  std::vector<Vec3> points(static_cast<std::size_t>(nu) * nv);
  for (int i = 0; i < nu; ++i) {
    const double u = 2.0 * kPi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2.0 * kPi * j / nv;
      const double rad = R + r * std::cos(v);
      points[static_cast<std::size_t>(i) * nv + j] =
          Vec3(rad * std::cos(u), rad * std::sin(u), r * std::sin(v));
    }
  }
  std::vector<std::array<int, 3>> faces;
  faces.reserve(2 * points.size());
  auto id = [nu, nv](int i, int j) { return ((i % nu) * nv) + (j % nv); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const int p00 = id(i, j), p10 = id(i + 1, j), p11 = id(i + 1, j + 1), p01 = id(i, j + 1);
      faces.push_back({p00, p10, p11});
      faces.push_back({p00, p11, p01});
    }
  }
  TriMesh out;
  build_mesh(out, points, faces, "make_torus");
  return out;
}

}  // namespace hqd

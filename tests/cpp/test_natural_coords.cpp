// Natural coordinates u + i v (Zhao, Wang & Wang, Sec. 5; ALGORITHM.md Sec. 5-6).
//
// Known answers: on the torus of revolution the map must be the analytic conformal map
// (phi, psi) up to scale -- same per-face distortion, same modulus; on every surface the seam
// must be exactly seamless (identical UVs across uncut edges, uv' = s uv + c with s = +-1
// across the seam, checked here independently of the library's own metric), the cut a disk
// through every zero, and the zeros 4g - 4 counted with multiplicity; a merged double zero is a
// 4 pi cone of the map.  The dual v (the paper's Algorithm 3) is held to the same topology, to
// the analytic map on the torus, and to measured loose bounds elsewhere (it is not seamless).
//
// Foliations are cached per binary (the diffusion takes 5-60 s on the shared meshes), so the
// lsq and dual tests of one configuration share one foliation.
#include "support.h"

#include <OpenMesh/Core/IO/MeshIO.hh>

#include "hqd/generate.h"
#include "hqd/intrinsic.h"
#include "hqd/loop_search.h"
#include "hqd/natural_coords.h"
#include "hqd/parameterize.h"
#include "hqd/report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <random>

using namespace hqd;

namespace {

using CornerUv = std::vector<std::array<std::array<double, 2>, 3>>;

int corner_of(const Connectivity& c, int f, int v) {
  for (int i = 0; i < 3; ++i)
    if (c.face_vertices[f][i] == v) return i;
  return -1;
}

// The face holding the half-edge a -> b.
int left_face(const Connectivity& c, int e, int a, int b) {
  for (int f : c.edge_faces[e]) {
    const int i = corner_of(c, f, a);
    if (i >= 0 && c.face_vertices[f][(i + 1) % 3] == b) return f;
  }
  return -1;
}

struct SeamCheck {
  int non_seam_mismatches = 0;   // uncut edges whose two faces disagree at an endpoint (exactly)
  double transition_error = 0.0;  // max |z_right - (s z_left + c)| / UV diagonal
  double length_ratio = 1.0;      // max longer / shorter UV length of a seam edge
  int non_finite = 0;
};

// Independent check of the seamless property on the input mesh.
SeamCheck check_seamless(const Connectivity& c, const NaturalCoordsResult& r) {
  SeamCheck s;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& q : r.corner_uv)
    for (const auto& z : q) {
      if (!std::isfinite(z[0]) || !std::isfinite(z[1])) ++s.non_finite;
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], z[k]), hi[k] = std::max(hi[k], z[k]);
    }
  const double diag = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  for (int e = 0; e < c.n_edges; ++e) {
    if (r.seam_arc_of_edge[e] >= 0) continue;
    const int f0 = c.edge_faces[e][0], f1 = c.edge_faces[e][1];
    for (int v : c.edge_vertices[e]) {
      const auto& z0 = r.corner_uv[f0][corner_of(c, f0, v)];
      const auto& z1 = r.corner_uv[f1][corner_of(c, f1, v)];
      if (z0[0] != z1[0] || z0[1] != z1[1]) ++s.non_seam_mismatches;
    }
  }
  for (const SeamArc& a : r.seam_arcs) {
    EXPECT_TRUE(a.sign == 1 || a.sign == -1);
    for (size_t i = 0; i < a.edges.size(); ++i) {
      const int e = a.edges[i], p = a.vertices[i], q = a.vertices[i + 1];
      const int fl = left_face(c, e, p, q);
      const int fr = c.edge_faces[e][0] == fl ? c.edge_faces[e][1] : c.edge_faces[e][0];
      EXPECT_GE(fl, 0) << "seam edge " << e << " does not join " << p << " and " << q;
      if (fl < 0) continue;
      std::array<double, 2> zl[2], zr[2];
      for (int k = 0; k < 2; ++k) {
        const int v = k == 0 ? p : q;
        zl[k] = r.corner_uv[fl][corner_of(c, fl, v)];
        zr[k] = r.corner_uv[fr][corner_of(c, fr, v)];
        const double du = zr[k][0] - (a.sign * zl[k][0] + a.offset[0]);
        const double dv = zr[k][1] - (a.sign * zl[k][1] + a.offset[1]);
        s.transition_error = std::max(s.transition_error, std::hypot(du, dv) / diag);
      }
      const double ll = std::hypot(zl[1][0] - zl[0][0], zl[1][1] - zl[0][1]);
      const double lr = std::hypot(zr[1][0] - zr[0][0], zr[1][1] - zr[0][1]);
      s.length_ratio = std::max(s.length_ratio, std::max(ll, lr) / std::min(ll, lr));
    }
  }
  return s;
}

// Topology and consistency every result must meet, lsq or dual: the seam cuts a disk through
// every zero, UVs agree bit for bit across uncut edges, no NaN, every zero in one output zero.
void expect_topology(const TriMesh& mesh, const Connectivity& c, const NaturalCoordsResult& r) {
  ASSERT_EQ(static_cast<int>(r.corner_uv.size()), c.n_faces);
  ASSERT_EQ(static_cast<int>(r.seam_arc_of_edge.size()), c.n_edges);
  // The cut is a disk: connected, Euler characteristic 1 (the library's and an independent count).
  EXPECT_EQ(r.cut.components, 1);
  EXPECT_EQ(r.cut.euler_characteristic, 1);
  std::vector<char> seam(c.n_edges, 0);
  for (int e : r.seam_edges) seam[e] = 1;
  int arc_edges = 0;
  for (const auto& a : r.seam_arcs) arc_edges += static_cast<int>(a.edges.size());
  EXPECT_EQ(arc_edges, static_cast<int>(r.seam_edges.size()));
  const CutCheck cc = check_cut(c, seam);
  EXPECT_EQ(cc.euler_characteristic, 1);
  EXPECT_EQ(cc.components, 1);
  int vertices = 0;  // V' of the cut mesh by wedge counting, as in the Euler formula
  for (int v = 0; v < c.n_vertices; ++v) {
    int d = 0;
    for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) d += seam[c.star_spoke[k]];
    vertices += std::max(1, d);
  }
  EXPECT_EQ(vertices - (c.n_edges + static_cast<int>(r.seam_edges.size())) + c.n_faces, 1);

  const SeamCheck s = check_seamless(c, r);
  EXPECT_EQ(s.non_finite, 0);
  EXPECT_EQ(s.non_seam_mismatches, 0) << "UVs differ across uncut edges";
  // The library's transition error is the same quantity as the independent one.
  EXPECT_NEAR(r.metrics.seam_transition_error_max, s.transition_error, 1e-12 + 1e-9 * s.transition_error);
  EXPECT_EQ(r.metrics.seam_edges, static_cast<int>(r.seam_edges.size()));

  // Output zeros: a partition of the zeros, each at its members' vertex, indices summed.
  int index_sum = 0, out_sum = 0;
  std::vector<int> seen(r.zeros.size(), 0);
  for (const ZeroPoint& z : r.zeros) index_sum += z.index;
  for (int o = 0; o < static_cast<int>(r.output_zeros.size()); ++o) {
    const OutputZero& oz = r.output_zeros[o];
    out_sum += oz.index;
    int members_sum = 0;
    for (int m : oz.members) {
      ASSERT_GE(m, 0);
      ASSERT_LT(m, static_cast<int>(r.zeros.size()));
      ++seen[m];
      members_sum += r.zeros[m].index;
      EXPECT_EQ(r.zeros[m].vertex, oz.vertex);
      EXPECT_EQ(r.zeros[m].output_zero, o);
    }
    EXPECT_EQ(members_sum, oz.index);
  }
  EXPECT_EQ(out_sum, index_sum);
  for (int k : seen) EXPECT_EQ(k, 1);

  // Every zero sits on the seam; face zeros at their Gergonne point, their anchor a corner that
  // carries the zero's UV.
  for (const ZeroPoint& z : r.zeros) {
    bool on_seam = false;
    for (int k = c.star_begin[z.vertex]; k < c.star_begin[z.vertex + 1]; ++k) on_seam = on_seam || seam[c.star_spoke[k]];
    EXPECT_TRUE(on_seam) << "zero at vertex " << z.vertex << " is not on the seam";
    if (!z.in_face) continue;
    const int i = corner_of(c, z.face, z.vertex);
    ASSERT_GE(i, 0) << "anchor " << z.vertex << " is not a corner of zero face " << z.face;
    EXPECT_NEAR(z.barycentric[0] + z.barycentric[1] + z.barycentric[2], 1.0, 1e-12);
    OpenMesh::Vec3d p(0, 0, 0);
    for (int k = 0; k < 3; ++k) p += mesh.point(OpenMesh::VertexHandle(c.face_vertices[z.face][k])) * z.barycentric[k];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], z.position[k], 1e-12);
    if (z.snapped || r.output_zeros[z.output_zero].members.size() > 1) continue;  // merged: at one point
    const double s_inv = 1.0 / z.tripod[0] + 1.0 / z.tripod[1] + 1.0 / z.tripod[2];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(z.barycentric[k], (1.0 / z.tripod[k]) / s_inv, 1e-12);
    EXPECT_EQ(r.corner_uv[z.face][i][0], z.uv[0]);
    EXPECT_EQ(r.corner_uv[z.face][i][1], z.uv[1]);
  }
}

// Exactly seamless (lsq): uv' = s uv + c across every seam edge, to F's closedness residual
// (at the default tolerance, 1e-16 to 2e-15 of the UV box's diagonal, measured).
void expect_seamless(const Connectivity& c, const NaturalCoordsResult& r, double bound = 1e-12) {
  const SeamCheck s = check_seamless(c, r);
  EXPECT_LT(s.transition_error, bound);
  // The length ratio is relative to the edge's own UV length: with transitions exact to ~1e-12
  // of the UV box (F's closedness residual) and edges 1e-4 of the box near zeros, it sits at
  // ~1e-9 (measured 3e-9 on procedural-g3-12 cfg0), hence the looser bound.
  EXPECT_LT(s.length_ratio - 1.0, 1e-6);
  EXPECT_LT(r.metrics.seam_transition_error_max, bound);
  EXPECT_LT(r.metrics.seam_length_ratio_max - 1.0, 1e-6);
}

// The structural claims every lsq result must meet.
void expect_structure(const TriMesh& mesh, const Connectivity& c, const NaturalCoordsResult& r,
                      double transition_bound = 1e-12) {
  expect_topology(mesh, c, r);
  expect_seamless(c, r, transition_bound);
  test::expect_cone_angles(c, r);
}

// ---- cached foliations -------------------------------------------------------------------

// The paper's diffusion (single-vertex Whitehead moves) on the input triangulation, the setup
// every number below was measured with; the defaults may change under these tests (these
// cases run natural_coordinates on the input mesh, which needs F harmonic there).
FoliateOptions whitehead() {
  FoliateOptions o;
  o.diffusion.solver = DiffusionSolver::Whitehead;
  o.triangulation = Triangulation::Clamp;
  return o;
}

struct Foliated {
  LoadedMesh loaded;
  FoliateResult f;
};

// The foliation stored under `key`, computed by `make` the first time.
const Foliated& cached(const std::string& key, const std::function<Foliated()>& make) {
  static std::map<std::string, std::unique_ptr<Foliated>> cache;
  auto& slot = cache[key];
  if (!slot) slot = std::make_unique<Foliated>(make());
  return *slot;
}

NaturalCoordsResult run(const Foliated& x, VMethod method, NaturalCoordsOptions o = {}) {
  o.v_method = method;
  o.dual_weights = x.f.alpha;
  return natural_coordinates(x.loaded.mesh, x.f.conn, x.f.diffusion.values, x.f.singularities.zeros, x.f.tau, o);
}

// ---- the torus of revolution: the analytic conformal map -----------------------------------

constexpr double kR = 1.0, kr = 0.4;

// psi(theta) = int_0^theta r / (R + r cos t) dt, the conformal coordinate across the tube.
double psi(double theta) {
  const double k = std::sqrt((kR - kr) / (kR + kr)), c = 2.0 * kr / std::sqrt(kR * kR - kr * kr);
  double t = std::fmod(theta, 2.0 * M_PI);
  if (t > M_PI) t -= 2.0 * M_PI;
  return c * std::atan(k * std::tan(0.5 * t));
}

// The analytic map (phi, psi) sampled at the vertices of make_torus(nu, nv), developed per face.
CornerUv analytic_torus_uv(const Connectivity& c, int nu, int nv) {
  const double period_v = 2.0 * M_PI * kr / std::sqrt(kR * kR - kr * kr);
  CornerUv uv(c.n_faces);
  for (int f = 0; f < c.n_faces; ++f) {
    for (int a = 0; a < 3; ++a) {
      const int v = c.face_vertices[f][a];
      uv[f][a] = {2.0 * M_PI * (v / nv) / nu, psi(2.0 * M_PI * (v % nv) / nv)};
    }
    for (int a = 1; a < 3; ++a) {
      while (uv[f][a][0] - uv[f][0][0] > M_PI) uv[f][a][0] -= 2.0 * M_PI;
      while (uv[f][a][0] - uv[f][0][0] < -M_PI) uv[f][a][0] += 2.0 * M_PI;
      while (uv[f][a][1] - uv[f][0][1] > 0.5 * period_v) uv[f][a][1] -= period_v;
      while (uv[f][a][1] - uv[f][0][1] < -0.5 * period_v) uv[f][a][1] += period_v;
    }
  }
  return uv;
}

}  // namespace

constexpr int kNu = 64, kNv = 32;

const Foliated& torus_foliation() {
  return cached("torus 64x32", [] {
    Foliated x{test::load_tri_mesh(make_torus(kNu, kNv, kR, kr)), {}};
    FoliateOptions o = whitehead();
    o.diffusion.tolerance = 1e-12;
    x.f = foliate(x.loaded.mesh, x.loaded.report, {test::torus_meridian(kNu, kNv, 0, 1.0)}, o);
    return x;
  });
}

// The v-period of a torus map: the largest |c_v| of a seam arc whose u offset is 0.
double torus_v_period(const NaturalCoordsResult& r) {
  double v_period = 0.0;
  for (const SeamArc& a : r.seam_arcs)
    if (std::abs(a.offset[0]) < 1e-6) v_period = std::max(v_period, std::abs(a.offset[1]));
  return v_period;
}

TEST(NaturalCoords, TorusIsTheAnalyticConformalMap) {
  const int nu = kNu, nv = kNv;
  const Foliated& x = torus_foliation();
  const auto& loaded = x.loaded;
  const auto& f = x.f;
  ASSERT_TRUE(f.diffusion.converged);
  ASSERT_TRUE(f.singularities.zeros.empty());
  const auto r = natural_coordinates(loaded.mesh, f.conn, f.diffusion.values, f.singularities.zeros, f.tau);
  expect_structure(loaded.mesh, f.conn, r);
  EXPECT_TRUE(r.zeros.empty());
  EXPECT_EQ(r.metrics.flipped_faces, 0);
  EXPECT_LT(r.metrics.seam_transition_error_max, 1e-9);
  EXPECT_LT(r.u_integration_residual, 1e-12);

  // A translation surface: every transition is a translation, and the periods are those of the
  // torus: u-period 1 (the loop's weight), v-period r / sqrt(R^2 - r^2) (its conformal modulus).
  double u_period = 0.0, v_period = 0.0;
  for (const SeamArc& a : r.seam_arcs) {
    EXPECT_EQ(a.sign, 1);
    if (std::abs(a.offset[1]) < 1e-3) u_period = std::max(u_period, std::abs(a.offset[0]));
    if (std::abs(a.offset[0]) < 1e-6) v_period = std::max(v_period, std::abs(a.offset[1]));
  }
  EXPECT_NEAR(u_period, 1.0, 1e-9);
  // The polyhedral torus's modulus converges as O(h^2): measured 1.07%, 0.48%, 0.27% below the
  // smooth value on 32 x 16, 48 x 24, 64 x 32.
  EXPECT_NEAR(v_period, kr / std::sqrt(kR * kR - kr * kr), 4e-3 * v_period);

  // Same per-face distortion as the analytic map sampled at the vertices.  K - 1 = O(h) for any
  // piecewise-linear map on this grid: the exact map itself has qc_mean 1.0414 here (1.0854 on
  // 32 x 16, 1.0204 on 128 x 64), so "qc_mean < 1.01" is out of reach on 64 x 32; we ask for
  // the analytic value instead.
  const UvMetrics exact = uv_metrics(loaded.mesh, f.conn, analytic_torus_uv(f.conn, nu, nv), {});
  EXPECT_NEAR(r.metrics.qc_mean, exact.qc_mean, 1e-3);
  EXPECT_NEAR(r.metrics.qc_p95, exact.qc_p95, 2e-3);
  EXPECT_NEAR(r.metrics.qc_max, exact.qc_max, 3e-3);
  EXPECT_LT(r.metrics.qc_mean, 1.045);
  EXPECT_NEAR(r.metrics.area_distortion, exact.area_distortion, 5e-3);
  std::cout << "  torus 64x32: qc mean/p95/max " << r.metrics.qc_mean << " " << r.metrics.qc_p95 << " "
            << r.metrics.qc_max << " (analytic map: " << exact.qc_mean << " " << exact.qc_p95 << " " << exact.qc_max
            << "), v-period " << v_period << ", seams " << r.metrics.seam_edges << "\n";
}

// The same torus through the path users take (parameterize with every default: automatic
// loops, the fast solver, the coarse start, the intrinsic triangulation, lsq v; what `hqd param
// MESH --loops auto` runs): the analytic map's distortion, and the tube's conformal modulus as
// the ratio of the two periods, whichever loop the search picked.
TEST(NaturalCoords, TorusThroughTheDefaultPipelineIsTheAnalyticMap) {
  const auto loaded = test::load_tri_mesh(make_torus(kNu, kNv, kR, kr));
  const auto c = build_connectivity(loaded.mesh);
  const auto r = parameterize(loaded.mesh, loaded.report, {});
  ASSERT_TRUE(r.foliation.diffusion.converged);
  EXPECT_TRUE(r.coords.zeros.empty());
  EXPECT_EQ(r.coords.metrics.flipped_faces, 0);
  expect_structure(loaded.mesh, c, r.coords);
  const UvMetrics exact = uv_metrics(loaded.mesh, c, analytic_torus_uv(c, kNu, kNv), {});
  EXPECT_NEAR(r.coords.metrics.qc_mean, exact.qc_mean, 1e-3);
  EXPECT_NEAR(r.coords.metrics.qc_p95, exact.qc_p95, 2e-3);
  // Two periods, each an arc's translation with the other coordinate 0: the weight (u) and the
  // loop's conformal length (v).  Their ratio is the modulus r / sqrt(R^2 - r^2) or its inverse.
  double pu = 0.0, pv = 0.0;
  for (const SeamArc& a : r.coords.seam_arcs) {
    EXPECT_EQ(a.sign, 1);
    if (std::abs(a.offset[1]) < 1e-9 * (1 + std::abs(a.offset[0]))) pu = std::max(pu, std::abs(a.offset[0]));
    if (std::abs(a.offset[0]) < 1e-9 * (1 + std::abs(a.offset[1]))) pv = std::max(pv, std::abs(a.offset[1]));
  }
  ASSERT_GT(pu, 0.0);
  ASSERT_GT(pv, 0.0);
  const double modulus = kr / std::sqrt(kR * kR - kr * kr), ratio = std::min(pu, pv) / std::max(pu, pv);
  // The polyhedral torus's modulus is 0.27% below the smooth one at 64 x 32 (as above).
  EXPECT_NEAR(ratio / std::min(modulus, 1.0 / modulus), 1.0, 4e-3) << "periods " << pu << ", " << pv;
  std::cout << "  torus 64x32, defaults: qc mean/p95 " << r.coords.metrics.qc_mean << " " << r.coords.metrics.qc_p95
            << " (analytic map: " << exact.qc_mean << " " << exact.qc_p95 << "), periods " << pu << " " << pv << "\n";
}

// The paper's v (Algorithm 3) on the same foliation: u is the same, v the Hodge dual integrated
// and averaged (Eq. 2).  Without zeros the dual 1-form is closed to the diffusion's residual, so
// the map is seamless to that level and close to the analytic one (Eq. 2 averages vt at the
// faces' dual points, an O(h) smoothing).  Measured (64 x 32): see the printout and the bounds.
TEST(NaturalCoords, TorusDualVIsNearlyTheAnalyticMap) {
  const Foliated& x = torus_foliation();
  ASSERT_TRUE(x.f.diffusion.converged);
  const auto r = run(x, VMethod::Dual);
  const auto lsq = run(x, VMethod::Lsq);
  expect_topology(x.loaded.mesh, x.f.conn, r);
  EXPECT_EQ(r.metrics.flipped_faces, 0);
  // Measured: closure 1.1e-9 (F to 1e-12), transition 1.8e-10 of the UV diagonal.
  EXPECT_LT(r.dual_closure_residual, 1e-7);
  EXPECT_LT(r.metrics.seam_transition_error_max, 1e-8);
  for (const SeamArc& a : r.seam_arcs) EXPECT_EQ(a.sign, 1);
  // u is the lsq map's u, corner for corner.
  double du = 0.0;
  for (int f = 0; f < x.f.conn.n_faces; ++f)
    for (int i = 0; i < 3; ++i) du = std::max(du, std::abs(r.corner_uv[f][i][0] - lsq.corner_uv[f][i][0]));
  EXPECT_EQ(du, 0.0);
  const UvMetrics exact = uv_metrics(x.loaded.mesh, x.f.conn, analytic_torus_uv(x.f.conn, kNu, kNv), {});
  // Measured: qc mean / p95 / max 1.0419 / 1.0674 / 1.0683 against the analytic 1.0414 / 1.0663
  // / 1.0664 (the lsq map: 1.0413 / 1.0667 / 1.0674).
  EXPECT_NEAR(r.metrics.qc_mean, exact.qc_mean, 2e-3);
  EXPECT_NEAR(r.metrics.qc_max, exact.qc_max, 6e-3);
  // Its v-period is the flux of the Hodge dual across a meridian, the cotangent discretization
  // of the modulus: measured 0.43634 against the smooth 0.436436 (lsq: 0.435261).
  const double v_period = torus_v_period(r), v_lsq = torus_v_period(lsq);
  EXPECT_NEAR(v_period, kr / std::sqrt(kR * kR - kr * kr), 1e-3 * v_period);
  std::cout << "  torus 64x32, dual v: qc mean/p95/max " << r.metrics.qc_mean << " " << r.metrics.qc_p95 << " "
            << r.metrics.qc_max << " (analytic map: " << exact.qc_mean << " " << exact.qc_p95 << " " << exact.qc_max
            << "), v-period " << v_period << " (lsq " << v_lsq << "), transition " << r.metrics.seam_transition_error_max
            << ", closure " << r.dual_closure_residual << "\n";
}

// ---- coincident zeros ---------------------------------------------------------------------
//
// On the procedural genus-2 surface at resolution 16 with the automatic handle loops, two face
// zeros (adjacent zero faces with equal tripod values on their shared edge) are the same zero
// of the quadratic differential: a double zero split in two by the discretization.  The seam
// holonomy forces their natural coordinates to coincide (to ~1e-16), and placing each on its own
// anchor collapsed the faces between the anchors (qc_max 3e13, or an exactly degenerate face).
// Merged, they are one zero of index -2 at one vertex: a 4 pi cone of the map.

// One v solve (NaturalCoordsOptions::reuse_v_solve): coincident zeros found on the seam
// constraints, v solved once on the merged problem, and carried into the charts of the anchors
// chosen on it -- the same map as solving the unmerged problem first and again after each merge
// or anchor move, up to v's constant, which the seam constraints leave free.  `once` is the
// default run; `solves_before` is what the two-solve flow makes on this case (2: a merge or an
// anchor move, so the case tests the one-solve path; 0: not checked).
void expect_one_solve_is_the_two(const Foliated& x, const NaturalCoordsResult& once, int solves_before) {
  NaturalCoordsOptions o;
  o.reuse_v_solve = false;
  const NaturalCoordsResult twice = run(x, VMethod::Lsq, o);
  ASSERT_EQ(once.corner_uv.size(), twice.corner_uv.size());
  EXPECT_EQ(once.v_solves, 1);
  if (solves_before > 0) EXPECT_EQ(twice.v_solves, solves_before) << "the case no longer tests what it was chosen for";
  EXPECT_EQ(once.seam_edges, twice.seam_edges);
  ASSERT_EQ(once.output_zeros.size(), twice.output_zeros.size());
  for (size_t i = 0; i < once.output_zeros.size(); ++i) {
    EXPECT_EQ(once.output_zeros[i].vertex, twice.output_zeros[i].vertex);
    EXPECT_EQ(once.output_zeros[i].members, twice.output_zeros[i].members);
  }
  // The constant between them (their v gauges), then every corner against it.
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300}, shift[2] = {0.0, 0.0};
  for (size_t f = 0; f < twice.corner_uv.size(); ++f)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], twice.corner_uv[f][i][k]);
        hi[k] = std::max(hi[k], twice.corner_uv[f][i][k]);
        shift[k] += (once.corner_uv[f][i][k] - twice.corner_uv[f][i][k]) / (3.0 * twice.corner_uv.size());
      }
  const double diagonal = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  double worst = 0.0;
  for (size_t f = 0; f < twice.corner_uv.size(); ++f)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 2; ++k)
        worst = std::max(worst, std::abs(once.corner_uv[f][i][k] - twice.corner_uv[f][i][k] - shift[k]));
  EXPECT_LT(worst, 1e-9 * diagonal);
  EXPECT_LT(std::abs(shift[0]), 1e-9 * diagonal);  // u is integrated the same way in both
  EXPECT_NEAR(once.metrics.qc_mean, twice.metrics.qc_mean, 1e-9);
  EXPECT_EQ(once.metrics.flipped_faces, twice.metrics.flipped_faces);
  std::cout << "  v solves " << once.v_solves << " against " << twice.v_solves << ", largest corner difference "
            << worst / diagonal << " of the UV diagonal\n";
}

const Foliated& g2_demo_foliation() {
  return cached("procedural g2 r16 handles", [] {
    Foliated x{test::load_tri_mesh(generate_surface({2, 16})), {}};
    const auto loops = automatic_loops(x.loaded.mesh, build_connectivity(x.loaded.mesh), 2);
    x.f = foliate(x.loaded.mesh, x.loaded.report, loops, whitehead());
    return x;
  });
}

TEST(NaturalCoords, CoincidentZerosMergeIntoOneDoubleZero) {
  const Foliated& x = g2_demo_foliation();
  const auto& c = x.f.conn;
  ASSERT_TRUE(x.f.diffusion.converged);
  ASSERT_TRUE(x.f.singularities.poles.empty());
  const auto r = run(x, VMethod::Lsq);
  expect_structure(x.loaded.mesh, c, r);

  // The case this test is about: two simple face zeros merged at one vertex.
  int merged = -1;
  for (int o = 0; o < static_cast<int>(r.output_zeros.size()); ++o)
    if (r.output_zeros[o].members.size() > 1) merged = o;
  ASSERT_GE(merged, 0) << "no coincident zeros on this surface any more: the test no longer tests the merge";
  const OutputZero& oz = r.output_zeros[merged];
  ASSERT_EQ(oz.members.size(), 2u);
  EXPECT_EQ(oz.index, -2);
  for (int m : oz.members) {
    EXPECT_TRUE(r.zeros[m].in_face);
    EXPECT_EQ(r.zeros[m].index, -1);
    EXPECT_GE(corner_of(c, r.zeros[m].face, oz.vertex), 0) << "the merged vertex is a corner of both zero faces";
  }
  EXPECT_TRUE(r.warnings.empty());
  // 4 - 4g, counted on the zeros and on the map's zeros.
  int index = 0, out_index = 0;
  for (const ZeroPoint& z : r.zeros) index += z.index;
  for (const OutputZero& z : r.output_zeros) out_index += z.index;
  EXPECT_EQ(index, 4 - 4 * 2);
  EXPECT_EQ(out_index, 4 - 4 * 2);
  // One point: both at the point of their shared edge (a, b) where their prongs meet, x_a from a.
  const ZeroPoint& z0 = r.zeros[oz.members[0]];
  const ZeroPoint& z1 = r.zeros[oz.members[1]];
  std::vector<int> shared;
  for (int v : c.face_vertices[z0.face])
    if (corner_of(c, z1.face, v) >= 0) shared.push_back(v);
  ASSERT_EQ(shared.size(), 2u) << "the two zero faces share an edge";
  const int a = shared[0], b = shared[1];
  const double xa = z0.tripod[corner_of(c, z0.face, a)], xb = z0.tripod[corner_of(c, z0.face, b)];
  EXPECT_NEAR(z1.tripod[corner_of(c, z1.face, a)], xa, 1e-12) << "their prongs meet at one point of the edge";
  EXPECT_NEAR(z1.tripod[corner_of(c, z1.face, b)], xb, 1e-12);
  const auto Pa = x.loaded.mesh.point(OpenMesh::VertexHandle(a)), Pb = x.loaded.mesh.point(OpenMesh::VertexHandle(b));
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(z0.position[k], z1.position[k]);
    EXPECT_NEAR(z0.position[k], Pa[k] + xa / (xa + xb) * (Pb[k] - Pa[k]), 1e-12);
  }
  // The merged vertex is the end of that edge nearer to the zero (in the flat metric).
  EXPECT_EQ(oz.vertex, xa < xb ? a : b);
  // Cone angles (expect_structure checks them at every vertex): the merged zero's 4 pi is short
  // by the one face it flips (measured: 2 pi, 1 flipped face), and no other vertex is short.
  EXPECT_EQ(test::expect_cone_angles(c, r), 1);
  EXPECT_LE(test::flipped_around(c, r.corner_uv, oz.vertex), 1);

  const auto& m = r.metrics;
  EXPECT_LT(m.qc_max, 50.0);
  EXPECT_LE(m.flipped_faces, 0.001 * c.n_faces);
  EXPECT_LT(m.seam_transition_error_max, 1e-8);
  // The merge found without a solve: one v solve, on the merged problem, where there were two.
  expect_one_solve_is_the_two(x, r, 2);

  // Without the merge the same foliation collapses the faces between the two anchors.
  NaturalCoordsOptions no_merge;
  no_merge.merge_coincident_zeros = false;
  double qc_unmerged = std::numeric_limits<double>::infinity();
  try {
    qc_unmerged = run(x, VMethod::Lsq, no_merge).metrics.qc_max;
  } catch (const SolverError&) {
    // an exactly degenerate UV face
  }
  EXPECT_GT(qc_unmerged, 1e3);

  // The dual v on the same foliation and merge: no NaN, same topology.
  const auto d = run(x, VMethod::Dual);
  expect_topology(x.loaded.mesh, c, d);
  // Measured: qc mean / p95 / max 1.0777 / 1.1963 / 5.38, 1 flip, transition 1.9e-4 (the
  // merged zeros' two dual points are alpha F apart on the shared edge).
  EXPECT_LT(d.metrics.qc_max, 50.0);
  EXPECT_LE(d.metrics.flipped_faces, 0.001 * c.n_faces);
  EXPECT_LT(d.metrics.seam_transition_error_max, 2e-3);
  std::cout << "  procedural g2 r16, handles (" << c.n_faces << " faces, " << r.zeros.size() << " zeros -> "
            << r.output_zeros.size() << " output zeros): lsq qc mean/p95/max " << m.qc_mean << " " << m.qc_p95 << " "
            << m.qc_max << ", flips " << m.flipped_faces << ", angle at the merged zero " << test::uv_angle_sum(c, r.corner_uv, oz.vertex) / M_PI
            << " pi with " << test::flipped_around(c, r.corner_uv, oz.vertex) << " flipped (unmerged qc_max " << qc_unmerged << "); dual "
            << d.metrics.qc_mean << " " << d.metrics.qc_p95 << " " << d.metrics.qc_max << ", flips "
            << d.metrics.flipped_faces << ", transition " << d.metrics.seam_transition_error_max << "\n";
}

// Two zeros on one face whose values are all 0 (a foliation diffused to a loose tolerance:
// procedural genus 3, resolution 33, its first handle loop, Fast at 1e-4): the cut arc between
// them is level on both sides, so no edge gives its transition's sign.  The holonomy does: the
// signs of the arc ends at a zero of index k multiply to (-1)^k (every node is checked after the
// inference: the opposite sign fails there, "seam signs").  Before, natural_coordinates
// refused ("u is level on both sides"); now the UVs are a seamless disk with every zero (the two
// are joined by a saddle connection, level in u but not a point: they are not merged).  The map
// is poor (qc_mean 7.6e4, 1687 of 20150 faces flipped); so is this loop's at 1e-4 on the mesh
// not written to a file, which has no such face (qc_mean 64, 1735 flipped): a loose tolerance.
TEST(NaturalCoords, ALevelSeamArcTakesItsSignFromTheHolonomy) {
  const Foliated& x = cached("procedural g3 r33, first handle, tol 1e-4", [] {
    // Through the OBJ file `hqd generate --genus 3 --resolution 33` writes, as the case was found.
    const auto path = (std::filesystem::temp_directory_path() / "hqd_nc_g3_r33.obj").string();
    if (!OpenMesh::IO::write_mesh(generate_surface({3, 33}), path, OpenMesh::IO::Options(), 12))
      throw std::runtime_error("cannot write " + path);
    Foliated y{load_mesh(path), {}};
    std::filesystem::remove(path);
    const auto loops = automatic_loops(y.loaded.mesh, build_connectivity(y.loaded.mesh), 3);
    FoliateOptions o;
    o.triangulation = Triangulation::Clamp;
    o.diffusion.tolerance = 1e-4;
    // The run as the case was found: with the escape (pole_escape.h) it ends elsewhere, at a
    // 0.5% lower energy with 4 zeros, and the map is good (qc_mean 1.054, 2 flipped faces).
    o.escape_start_poles = false;
    o.diffusion.fast.first_round_patch = false;  // likewise: with it the run ends elsewhere (7 zeros)
    y.f = foliate(y.loaded.mesh, y.loaded.report, {loops.at(0)}, o);
    return y;
  });
  const auto& c = x.f.conn;
  ASSERT_TRUE(x.f.diffusion.converged);
  ASSERT_TRUE(x.f.singularities.poles.empty());
  // The case: a zero on a face whose three values are all 0.
  const auto& F = x.f.diffusion.values;
  std::vector<char> zero_vertex(c.n_vertices, 0);
  for (const auto& z : x.f.singularities.zeros)
    if (!z.is_face) zero_vertex[z.id] = 1;
  bool level_face = false;
  for (const auto& z : x.f.singularities.zeros) {
    if (!z.is_face) continue;
    bool all_zero = true, by_zero_vertex = false;
    for (int i = 0; i < 3; ++i) {
      all_zero = all_zero && F[c.face_edges[z.id][i]] <= x.f.tau;
      by_zero_vertex = by_zero_vertex || zero_vertex[c.face_vertices[z.id][i]];
    }
    level_face = level_face || (all_zero && by_zero_vertex);
  }
  ASSERT_TRUE(level_face) << "no zero face of all-zero values beside a zero vertex here any more: the test needs a new case";
  const auto r = run(x, VMethod::Lsq);
  expect_structure(x.loaded.mesh, c, r, 1e-11);  // tolerance 1e-4: F closed to 1.1e-12 of the box
  int index = 0;
  for (const OutputZero& z : r.output_zeros) index += z.index;
  EXPECT_EQ(index, 4 - 4 * 3);
  EXPECT_EQ(r.output_zeros.size(), x.f.singularities.zeros.size());
  EXPECT_LT(r.metrics.seam_transition_error_max, 1e-8);
  for (const auto& uv : r.corner_uv)
    for (const auto& p : uv) ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]));
}

// A vertex pole the diffusion leaves (one prong: a leaf ends there) is a branch point of u like
// a simple zero, and a cone point of the map of angle (2 - 1) pi = pi (ParameterizeOptions::
// poles, NaturalCoordsOptions::vertex_poles_as_cones).  The GTP baseline leaves such poles on
// procedural genus-2 surfaces with one loop: the UVs are a seamless disk through zeros and
// poles, each pole is a cone point of index +1 and angle pi, the indices sum to 4 - 4g; with
// PolePolicy::Error, and for natural_coordinates unless asked, poles are refused.
TEST(NaturalCoords, PolesBecomeConePointsOfAnglePi) {
  int cases = 0, cones_checked = 0;
  for (int resolution : {8, 12, 16}) {
    if (cases >= 1) break;
    const auto L = test::load_tri_mesh(generate_surface({2, resolution}));
    const Connectivity c = build_connectivity(L.mesh);
    for (const auto& loops : test::loop_configurations(L.mesh, c, 2, 6, 7)) {
      if (loops.size() != 1 || cases >= 1) continue;
      ParameterizeOptions po;
      po.foliate.diffusion.method = DiffusionMethod::Gtp;
      po.foliate.diffusion.tolerance = 1e-6;
      po.foliate.triangulation = Triangulation::Clamp;
      const ParameterizeResult r = parameterize(L.mesh, L.report, loops, po);
      const Classification& cl = r.foliation.singularities;
      std::vector<int> poles;
      for (const auto& p : cl.poles) {
        ASSERT_FALSE(p.is_face) << "a pole face: the foliation is invalid";
        poles.push_back(p.id);
      }
      if (poles.empty()) continue;
      ++cases;
      SCOPED_TRACE("resolution " + std::to_string(resolution) + ", " + std::to_string(poles.size()) + " poles");
      EXPECT_EQ(cl.invalid_faces, 0);
      expect_structure(L.mesh, r.foliation.conn, r.coords);
      // Every pole is a cone point of index +1 at its vertex; with the zeros they sum to 4 - 4g.
      std::vector<int> cone_poles;
      int index_sum = 0;
      for (const ZeroPoint& z : r.coords.zeros) {
        index_sum += z.index;
        if (z.index > 0) {
          EXPECT_EQ(z.index, 1);
          EXPECT_FALSE(z.in_face);
          cone_poles.push_back(z.vertex);
        }
      }
      std::sort(poles.begin(), poles.end());
      std::sort(cone_poles.begin(), cone_poles.end());
      EXPECT_EQ(cone_poles, poles);
      EXPECT_EQ(index_sum, 4 - 4 * 2);
      // The signed UV angles around a pole add up to pi (measured: also where a face next to it
      // flips, as one of 6 does at resolution 8: a GTP foliation is not harmonic there).
      for (const OutputZero& oz : r.coords.output_zeros)
        if (oz.index == 1 && oz.members.size() == 1) {
          EXPECT_NEAR(test::uv_angle_sum(r.foliation.conn, r.coords.corner_uv, oz.vertex), M_PI, 1e-6) << "pole at vertex " << oz.vertex;
          ++cones_checked;
        }
      EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
        return w.find(" of angle pi in the UVs") != std::string::npos &&
               (w.find("cone points") != std::string::npos || w.find("a cone point") != std::string::npos);
      })) << "no warning names the poles made cone points";
      // Refused where not asked for.
      ParameterizeOptions strict = po;
      strict.poles = PolePolicy::Error;
      EXPECT_THROW(parameterize(L.mesh, L.report, loops, strict), SolverError);
      const auto& F = r.foliation.diffusion.values;
      EXPECT_THROW(natural_coordinates(L.mesh, r.foliation.conn, F, cl.zeros, r.foliation.tau), InvalidInput);
      NaturalCoordsOptions cones;
      cones.vertex_poles_as_cones = true;
      EXPECT_THROW(natural_coordinates(L.mesh, r.foliation.conn, F, cl.zeros, r.foliation.tau, cones), InvalidInput)
          << "the poles must be listed with the zeros";
    }
  }
  ASSERT_GT(cases, 0) << "GTP left no pole on these surfaces: the test needs a new case";
  EXPECT_GT(cones_checked, 0) << "every pole merged with a zero: no cone angle checked";
}

// F = |Delta i| / nu on the torus grid: every meridian edge has value 0, so the integration
// crosses zero-valued edges everywhere and must keep u's gradient direction to stay exact.
TEST(NaturalCoords, ZeroValuedEdgesKeepTheGradientDirection) {
  const int nu = 16, nv = 8;
  const TriMesh mesh = make_torus(nu, nv);
  const Connectivity c = build_connectivity(mesh);
  std::vector<double> F(c.n_edges);
  int zero_edges = 0;
  for (int e = 0; e < c.n_edges; ++e) {
    const int di = std::abs(c.edge_vertices[e][0] / nv - c.edge_vertices[e][1] / nv);
    F[e] = (di == 0 ? 0.0 : 1.0) / nu;
    zero_edges += di == 0;
  }
  ASSERT_EQ(zero_edges, nu * nv);
  const double tau = 1e-12;
  const Classification cls = classify(c, F, tau);
  ASSERT_TRUE(cls.zeros.empty());
  ASSERT_TRUE(cls.poles.empty());
  const auto r = natural_coordinates(mesh, c, F, cls.zeros, tau);
  expect_structure(mesh, c, r);
  EXPECT_EQ(r.metrics.flipped_faces, 0);
  EXPECT_LT(r.u_integration_residual, 1e-14);
  // u is i / nu up to sign and a shift in every chart: constant along each meridian edge.
  for (int f = 0; f < c.n_faces; ++f) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        if (c.face_vertices[f][a] / nv == c.face_vertices[f][b] / nv) {
          EXPECT_NEAR(r.corner_uv[f][a][0], r.corner_uv[f][b][0], 1e-14);
        } else {
          EXPECT_NEAR(std::abs(r.corner_uv[f][a][0] - r.corner_uv[f][b][0]), 1.0 / nu, 1e-14);
        }
      }
    }
  }
  for (const SeamArc& a : r.seam_arcs) EXPECT_EQ(a.sign, 1);
}

TEST(NaturalCoords, CheckCutCountsWedges) {
  const TriMesh mesh = make_torus(6, 4);
  const Connectivity c = build_connectivity(mesh);
  const CutCheck none = check_cut(c, std::vector<char>(c.n_edges, 0));
  EXPECT_EQ(none.euler_characteristic, 0);  // the closed torus
  EXPECT_EQ(none.components, 1);
  EXPECT_FALSE(none.is_disk());
  const CutCheck all = check_cut(c, std::vector<char>(c.n_edges, 1));
  EXPECT_EQ(all.components, c.n_faces);  // every face on its own
  EXPECT_EQ(all.euler_characteristic, c.n_faces);
  EXPECT_THROW(check_cut(c, std::vector<char>(3, 0)), InvalidInput);
}

TEST(NaturalCoords, RefusesBadInput) {
  const int nu = 12, nv = 6;
  const auto loaded = test::load_tri_mesh(make_torus(nu, nv));
  FoliateOptions o;
  o.diffusion.tolerance = 1e-9;
  const auto f = foliate(loaded.mesh, loaded.report, {test::torus_meridian(nu, nv, 0)}, o);
  const auto& F = f.diffusion.values;
  NaturalCoordsOptions dual;
  dual.v_method = VMethod::Dual;
  dual.dual_weights.assign(f.conn.n_edges - 1, 1.0);  // one weight short
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau, dual), InvalidInput);
  dual.dual_weights = f.alpha;
  dual.dual_weights[7] = 0.0;  // the Hodge star needs positive weights
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau, dual), InvalidInput);
  dual.dual_weights[7] = std::nan("");
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau, dual), InvalidInput);
  NaturalCoordsOptions bad_tol;
  bad_tol.coincidence_tolerance = -1.0;
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau, bad_tol), InvalidInput);
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, std::vector<double>(F.begin(), F.end() - 1), {}, f.tau), InvalidInput);
  auto negative = F;
  negative[3] = -1.0;
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, negative, {}, f.tau), InvalidInput);
  auto nan = F;
  nan[5] = std::nan("");
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, nan, {}, f.tau), InvalidInput);
  // A zero that F does not have.
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, F, {Singularity{false, 4, -1}}, f.tau), InvalidInput);
  // The initial foliation: every vertex is a pole.
  EXPECT_THROW(natural_coordinates(loaded.mesh, f.conn, f.initial, {}, f.tau), InvalidInput);
  EXPECT_NO_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau));
  dual.dual_weights.clear();  // the default weights: cotangent weights, clamped as foliate does
  EXPECT_NO_THROW(natural_coordinates(loaded.mesh, f.conn, F, {}, f.tau, dual));
}

// ---- higher genus ------------------------------------------------------------------------

namespace {

struct Case {
  const char* name;        // shared mesh file, or "procedural-gN-R" (genus N, resolution R)
  int configuration;       // index into test::loop_configurations(..., 3, 2024)
  double tolerance;        // diffusion tolerance (converged is asserted)
  double max_qc_mean;      // the brief asks 1.05 ...
  double max_qc_p95;       // ... and 1.2; where a case cannot reach them the measured value
  double max_flip_percent; // (plus headroom) is asserted instead, with the reason below
  const char* note;
  double dual_max_qc_mean;    // the dual v (DualVHasSaneMetrics): measured plus headroom
  double dual_max_transition; // its seam transition error / UV diagonal, measured plus headroom
  int solves_before;          // v solves without reuse_v_solve (2: an anchor moves, 1: none)
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name << " cfg" << c.configuration; }

std::optional<LoadedMesh> load_case(const std::string& name) {
  if (name.rfind("procedural-g", 0) == 0) {
    const int g = std::stoi(name.substr(12, 1));
    const int res = std::stoi(name.substr(14));
    return test::load_tri_mesh(generate_surface({g, res}));
  }
  const auto path = test::shared_mesh(name);
  if (!path) return std::nullopt;
  return load_mesh(*path);
}

// Why some cases do not reach qc_mean <= 1.05 / qc_p95 <= 1.2 (see also the torus test and
// DistortionShrinksWithResolution): K - 1 of any piecewise-linear map is O(h |grad log |f'||),
// and a one-loop (Jenkins-Strebel) differential has a conformal factor that varies by e^4 over
// the surface (area distortion 2-4), so at 12 edges around a tube the far field alone sits at
// K ~ 1.1-1.2.  Near zeros the 3 pi / 4 pi cones must fit at vertices, and zeros that are much
// closer in the flat metric than the mesh resolves (pairs and clusters on one critical leaf)
// squeeze the faces between them: that is where the flips and the K max come from.
const char* const kCoarse = "coarse mesh: measured far-field K ~ 1.1-1.2, O(h)";

}  // namespace

class GenusCases : public ::testing::TestWithParam<Case> {};

// The foliation of a case (cached), or nullptr if its mesh is absent.
const Foliated* case_foliation(const Case& cs) {
  if (!load_case(cs.name)) return nullptr;
  const std::string key = std::string(cs.name) + " cfg" + std::to_string(cs.configuration) + " tol " + std::to_string(cs.tolerance);
  return &cached(key, [&] {
    Foliated x{*load_case(cs.name), {}};
    const auto configs = test::loop_configurations(x.loaded.mesh, build_connectivity(x.loaded.mesh), x.loaded.report.genus, 3, 2024);
    if (static_cast<int>(configs.size()) <= cs.configuration) return x;  // x.f stays empty: asserted below
    FoliateOptions o = whitehead();
    o.diffusion.tolerance = cs.tolerance;
    x.f = foliate(x.loaded.mesh, x.loaded.report, configs[cs.configuration], o);
    return x;
  });
}

TEST_P(GenusCases, SeamlessDiskThroughAllZeros) {
  const Case& cs = GetParam();
  const Foliated* x = case_foliation(cs);
  if (!x) GTEST_SKIP() << cs.name << " not present (../shared/meshes)";
  ASSERT_EQ(x->f.conn.n_edges, static_cast<int>(x->loaded.mesh.n_edges())) << "configuration " << cs.configuration << " missing";
  const auto& mesh = x->loaded.mesh;
  const auto& f = x->f;
  const int g = x->loaded.report.genus;
  const auto& loops = f.loops;
  ASSERT_TRUE(f.diffusion.converged) << "max step " << f.diffusion.max_gradient;
  ASSERT_TRUE(f.singularities.poles.empty());

  const auto t0 = std::chrono::steady_clock::now();
  const auto r = natural_coordinates(mesh, f.conn, f.diffusion.values, f.singularities.zeros, f.tau);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_structure(mesh, f.conn, r);  // with the cone angle at every vertex

  // 4g - 4 zeros counted with multiplicity, all of them reported.
  int multiplicity = 0, face_zeros = 0;
  for (const ZeroPoint& z : r.zeros) {
    multiplicity -= z.index;
    face_zeros += z.in_face;
  }
  EXPECT_EQ(multiplicity, 4 * g - 4);
  EXPECT_EQ(r.zeros.size(), f.singularities.zeros.size());

  const auto& m = r.metrics;
  EXPECT_LE(100.0 * m.flipped_faces / f.conn.n_faces, cs.max_flip_percent);
  EXPECT_LE(m.qc_mean, cs.max_qc_mean) << cs.note;
  EXPECT_LE(m.qc_p95, cs.max_qc_p95) << cs.note;
  EXPECT_TRUE(std::isfinite(m.qc_max));
  EXPECT_TRUE(std::isfinite(m.area_distortion));
  EXPECT_LT(r.u_integration_residual, 1e-8);
  EXPECT_LT(r.u_transition_error, 1e-8);
  std::cout << "  " << cs.name << " cfg" << cs.configuration << " (" << loops.size() << " loops, " << f.conn.n_faces
            << " faces, " << r.zeros.size() << " zeros, " << face_zeros << " in faces, " << r.output_zeros.size()
            << " output zeros): qc mean/p95/max " << m.qc_mean << " "
            << m.qc_p95 << " " << m.qc_max << ", flips " << m.flipped_faces << ", seams " << m.seam_edges << " in "
            << r.seam_arcs.size() << " arcs, ratio-1 " << m.seam_length_ratio_max - 1.0 << ", transition "
            << m.seam_transition_error_max << ", area distortion " << m.area_distortion << "; foliation "
            << f.seconds_total << " s, natural coordinates " << seconds << " s\n";
  expect_one_solve_is_the_two(*x, r, cs.solves_before);
}

// The paper's v (Algorithm 3) on the same foliations: the same topology (disk cut through
// every zero, identical UVs across uncut edges, no NaN), and measured loose bounds -- it is not
// seamless (the dual 1-form is closed only to the diffusion's tolerance, and Eq. 2 at a zero
// is not the exact cone point).
TEST_P(GenusCases, DualVHasSaneMetrics) {
  const Case& cs = GetParam();
  const Foliated* x = case_foliation(cs);
  if (!x) GTEST_SKIP() << cs.name << " not present (../shared/meshes)";
  ASSERT_EQ(x->f.conn.n_edges, static_cast<int>(x->loaded.mesh.n_edges())) << "configuration " << cs.configuration << " missing";
  ASSERT_TRUE(x->f.diffusion.converged);
  ASSERT_TRUE(x->f.singularities.poles.empty());
  const auto r = run(*x, VMethod::Dual);
  expect_topology(x->loaded.mesh, x->f.conn, r);
  const auto& m = r.metrics;
  EXPECT_TRUE(std::isfinite(m.qc_max));
  EXPECT_TRUE(std::isfinite(m.area_distortion));
  EXPECT_LE(m.qc_mean, cs.dual_max_qc_mean);
  EXPECT_LE(m.qc_p95, 1.5);                                       // measured <= 1.33
  EXPECT_LE(100.0 * m.flipped_faces / x->f.conn.n_faces, 0.25);   // measured <= 0.18% (13 of 7200)
  EXPECT_LT(m.seam_transition_error_max, cs.dual_max_transition);
  EXPECT_LT(r.dual_closure_residual, 1e-2);                       // measured <= 1.9e-3 (F to 1e-6)
  std::cout << "  " << cs.name << " cfg" << cs.configuration << " dual v: qc mean/p95/max " << m.qc_mean << " " << m.qc_p95
            << " " << m.qc_max << ", flips " << m.flipped_faces << ", transition " << m.seam_transition_error_max
            << ", ratio-1 " << m.seam_length_ratio_max - 1.0 << ", closure " << r.dual_closure_residual << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    Genus2And3, GenusCases,
    ::testing::Values(
        // Measured (tolerance 1e-6, Whitehead diffusion): lsq qc mean/p95, flips; dual qc
        // mean/p95, flips, seam transition error, closure residual of the dual 1-form.
        Case{"procedural-g2-12", 0, 1e-6, 1.20, 1.26, 0.1, kCoarse, 1.50, 1e-3, 2},   // 1.177/1.235, 2 of 2054; dual 1.422/1.236, 1, 2.2e-4, 3.8e-4
        Case{"procedural-g2-12", 1, 1e-6, 1.12, 1.17, 0.1, kCoarse, 1.15, 5e-4, 1},   // 1.098/1.145, 0; dual 1.100/1.150, 0, 8.0e-5, 1.9e-4
        Case{"procedural-g3-12", 0, 1e-6, 1.18, 1.34, 0.1, kCoarse, 1.30, 1e-3, 1},   // 1.159/1.317, 2 of 2904; dual 1.228/1.318, 3, 2.0e-4, 4.5e-4
        Case{"procedural-g3-12", 2, 1e-6, 1.14, 1.25, 0.1, kCoarse, 1.17, 1e-3, 1},   // 1.113/1.225, 1; dual 1.118/1.224, 1, 2.6e-4, 1.5e-4
        Case{"eight_5k.off", 1, 1e-6, 1.05, 1.2, 0.1, "", 1.12, 3e-3, 1},             // 1.049/1.100, 5 of 11092; dual 1.078/1.123, 4, 7.4e-4, 1.9e-3
        Case{"eight_5k.off", 2, 1e-6, 1.09, 1.2, 0.1, "one loop: far field K ~ 1.07", 1.13, 1e-3, 2},  // 1.070/1.135, 3; dual 1.091/1.149, 2, 2.8e-4, 7.1e-4
        // One loop on 3holes: 7 zeros, five of them within 2.5e-3 of each other in v on one
        // critical leaf (u equal), two rings apart on the mesh: 13 of 7200 faces flip (0.18%)
        // between them; this case does not meet the 0.1% flip target (nor does the dual v).
        Case{"3holes_4k.off", 0, 1e-6, 1.25, 1.36, 0.2, "clustered zeros (see above)", 1.30, 2e-3, 2},  // 1.222/1.343, 13; dual 1.254/1.332, 13, 5.3e-4, 7.3e-4
        Case{"3holes_4k.off", 1, 1e-6, 1.12, 1.23, 0.1, kCoarse, 1.15, 5e-4, 2},     // 1.096/1.203, 1 of 7200; dual 1.107/1.226, 1, 1.2e-4, 4.1e-4
        Case{"3holes_4k.off", 2, 1e-6, 1.10, 1.2, 0.1, kCoarse, 1.13, 1e-3, 2}),     // 1.076/1.177, 0; dual 1.086/1.210, 0, 1.8e-4, 3.6e-4
    [](const auto& info) {
      std::string n = std::string(info.param.name) + "_cfg" + std::to_string(info.param.configuration);
      for (auto& ch : n)
        if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// The distortion is discretization error: refining the procedural eight halves K - 1 (the p95,
// which the few faces at zeros do not move) from resolution 12 to 24, one loop.
TEST(NaturalCoords, DistortionShrinksWithResolution) {
  double p95[2] = {0.0, 0.0};
  const int res[2] = {12, 24};
  for (int k = 0; k < 2; ++k) {
    const auto loaded = test::load_tri_mesh(generate_surface({2, res[k]}));
    const auto configs = test::loop_configurations(loaded.mesh, build_connectivity(loaded.mesh), 2, 1, 2024);
    ASSERT_EQ(configs.size(), 1u);
    ASSERT_EQ(configs[0].size(), 1u);
    FoliateOptions o = whitehead();
    o.diffusion.tolerance = 1e-6;
    const auto f = foliate(loaded.mesh, loaded.report, configs[0], o);
    ASSERT_TRUE(f.diffusion.converged);
    const auto r = natural_coordinates(loaded.mesh, f.conn, f.diffusion.values, f.singularities.zeros, f.tau);
    expect_structure(loaded.mesh, f.conn, r);
    p95[k] = r.metrics.qc_p95;
    std::cout << "  procedural eight, resolution " << res[k] << ": qc mean/p95/max " << r.metrics.qc_mean << " "
              << r.metrics.qc_p95 << " " << r.metrics.qc_max << ", flips " << r.metrics.flipped_faces << "\n";
  }
  EXPECT_LT(p95[1] - 1.0, 0.65 * (p95[0] - 1.0));
}


// ---- triangulations given by connectivity and edge lengths ---------------------------------
//
// natural_coordinates(conn, lengths, positions, ...) runs on any triangulation: every face laid
// out from its own edge lengths, edges found by index.  On an embedded mesh it is the mesh
// entry; on an intrinsic Delaunay triangulation (no embedding, possibly several edges between
// two vertices) it must meet the same structural claims: a disk cut through every zero, UVs
// identical across uncut edges, exact seam transitions, 4 - 4g counted on the zeros.

namespace {

// The loop along row j = 0 of sheared_torus(nu, nv, ...).
Loop torus_row(int nu, int nv, double weight) {
  Loop l;
  for (int i = 0; i < nu; ++i) l.vertices.push_back(i * nv);
  l.weight = weight;
  return l;
}

// Edges that join the same two vertices as an edge of lower index.
int multi_edges(const Connectivity& c) {
  std::map<std::array<int, 2>, int> seen;
  int n = 0;
  for (const auto& ev : c.edge_vertices) n += seen[ev]++ > 0;
  return n;
}

std::vector<std::array<double, 3>> positions_of(const TriMesh& m) {
  std::vector<std::array<double, 3>> p;
  for (auto v : m.vertices()) p.push_back({m.point(v)[0], m.point(v)[1], m.point(v)[2]});
  return p;
}

// The natural coordinates of a foliation on its intrinsic working triangulation.
NaturalCoordsResult run_working(const TriMesh& mesh, const FoliateResult& f, NaturalCoordsOptions o = {}) {
  return natural_coordinates(f.working.conn, f.working.length, positions_of(mesh), f.working_values,
                             f.working_singularities.zeros, f.tau, o);
}

// The claims of expect_structure on a triangulation without an embedding (lsq).
void expect_structure_on(const Connectivity& c, const NaturalCoordsResult& r, int genus) {
  ASSERT_EQ(static_cast<int>(r.corner_uv.size()), c.n_faces);
  ASSERT_EQ(static_cast<int>(r.seam_arc_of_edge.size()), c.n_edges);
  EXPECT_TRUE(r.cut.is_disk());
  std::vector<char> seam(c.n_edges, 0);
  for (int e : r.seam_edges) seam[e] = 1;
  EXPECT_TRUE(check_cut(c, seam).is_disk());
  const SeamCheck s = check_seamless(c, r);
  EXPECT_EQ(s.non_finite, 0);
  EXPECT_EQ(s.non_seam_mismatches, 0) << "UVs differ across uncut edges";
  EXPECT_LT(s.transition_error, 1e-12);
  EXPECT_LT(r.metrics.seam_transition_error_max, 1e-12);
  test::expect_cone_angles(c, r);
  EXPECT_NEAR(r.metrics.seam_transition_error_max, s.transition_error, 1e-12 + 1e-9 * s.transition_error);
  EXPECT_LT(r.metrics.seam_length_ratio_max - 1.0, 1e-6);
  int index = 0, out_index = 0;
  for (const ZeroPoint& z : r.zeros) {
    index += z.index;
    bool on_seam = false;
    for (int k = c.star_begin[z.vertex]; k < c.star_begin[z.vertex + 1]; ++k) on_seam = on_seam || seam[c.star_spoke[k]];
    EXPECT_TRUE(on_seam) << "zero at vertex " << z.vertex << " is not on the seam";
  }
  for (const OutputZero& z : r.output_zeros) out_index += z.index;
  EXPECT_EQ(index, 4 - 4 * genus);
  EXPECT_EQ(out_index, 4 - 4 * genus);
  EXPECT_TRUE(std::isfinite(r.metrics.qc_max));
}

}  // namespace

// On an embedded mesh the length-based entry, given the mesh's own connectivity and edge
// lengths, is the mesh entry (lsq and dual; the merge and the tripod split included).
TEST(NaturalCoordsLengths, TheMeshEntryIsTheLengthEntryWithTheMeshLengths) {
  const auto L = test::load_tri_mesh(generate_surface({2, 8}));
  const auto c = build_connectivity(L.mesh);
  FoliateOptions o;
  o.diffusion.tolerance = 1e-6;
  const auto f = foliate(L.mesh, L.report, automatic_loops(L.mesh, c, 2), o);
  ASSERT_TRUE(f.diffusion.converged);
  ASSERT_TRUE(f.singularities.poles.empty());
  const auto len = edge_lengths(L.mesh, c);
  for (VMethod method : {VMethod::Lsq, VMethod::Dual}) {
    NaturalCoordsOptions no;
    no.v_method = method;
    const auto a = natural_coordinates(L.mesh, c, f.diffusion.values, f.singularities.zeros, f.tau, no);
    const auto b = natural_coordinates(c, len, positions_of(L.mesh), f.diffusion.values, f.singularities.zeros, f.tau, no);
    if (method == VMethod::Lsq) expect_structure(L.mesh, c, b);
    int split = 0;
    for (const ZeroPoint& z : b.zeros) split += z.in_face && !z.snapped;
    EXPECT_GT(split, 0) << "no split zero face: the working mesh is not exercised";
    ASSERT_EQ(a.corner_uv.size(), b.corner_uv.size());
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300}, diff = 0.0;
    for (int g = 0; g < c.n_faces; ++g)
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 2; ++k) {
          lo[k] = std::min(lo[k], a.corner_uv[g][i][k]), hi[k] = std::max(hi[k], a.corner_uv[g][i][k]);
          diff = std::max(diff, std::abs(a.corner_uv[g][i][k] - b.corner_uv[g][i][k]));
        }
    EXPECT_LT(diff, 1e-9 * std::hypot(hi[0] - lo[0], hi[1] - lo[1]));
    EXPECT_EQ(a.seam_edges, b.seam_edges);
    ASSERT_EQ(a.zeros.size(), b.zeros.size());
    for (size_t i = 0; i < a.zeros.size(); ++i) {
      EXPECT_EQ(a.zeros[i].vertex, b.zeros[i].vertex);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a.zeros[i].position[k], b.zeros[i].position[k]);
    }
    const UvMetrics ma = uv_metrics(L.mesh, c, b.corner_uv, b.seam_arcs);
    const UvMetrics mb = uv_metrics(c, len, b.corner_uv, b.seam_arcs);
    EXPECT_EQ(ma.qc_mean, mb.qc_mean);
    EXPECT_EQ(ma.flipped_faces, mb.flipped_faces);
    EXPECT_NEAR(b.metrics.qc_mean, mb.qc_mean, 1e-12);
  }
  // Lengths are validated: wrong size, not positive, a broken triangle inequality.
  const auto P = positions_of(L.mesh);
  const auto& F = f.diffusion.values;
  const auto& Z = f.singularities.zeros;
  EXPECT_THROW(natural_coordinates(c, std::vector<double>(len.begin(), len.end() - 1), P, F, Z, f.tau), InvalidInput);
  EXPECT_THROW(natural_coordinates(c, len, std::vector<std::array<double, 3>>(P.begin(), P.end() - 1), F, Z, f.tau), InvalidInput);
  auto bad = len;
  bad[7] = 0.0;
  EXPECT_THROW(natural_coordinates(c, bad, P, F, Z, f.tau), InvalidInput);
  bad = len;
  bad[c.face_edges[0][0]] = len[c.face_edges[0][1]] + len[c.face_edges[0][2]] + 1.0;
  EXPECT_THROW(natural_coordinates(c, bad, P, F, Z, f.tau), InvalidInput);
  Connectivity loop = c;
  loop.edge_vertices[5] = {loop.edge_vertices[5][0], loop.edge_vertices[5][0]};
  EXPECT_THROW(natural_coordinates(loop, len, P, F, Z, f.tau), InvalidInput);
  EXPECT_THROW(uv_metrics(c, std::vector<double>(3, 1.0), CornerUv(c.n_faces), {}), InvalidInput);
}

// The sheared torus (hundreds of obtuse faces) on its intrinsic Delaunay triangulation: no
// embedding, the foliation of the row loop there.  A flat torus: the map is a translation
// surface whose v-period is the modulus of the torus of revolution, w sqrt(R^2 - r^2) / r for
// the loop weight w.  Measured: qc mean/p95 1.0743 / 1.1201 (K - 1 = O(h), cf. 1.0854 for the
// analytic map on the 32 x 16 grid), no flipped face, v-period 0.17% below the smooth one.
TEST(NaturalCoordsLengths, IntrinsicDelaunayShearedTorus) {
  const int nu = 40, nv = 16;
  const auto L = test::load_tri_mesh(test::sheared_torus(nu, nv, 16));
  FoliateOptions o;
  o.diffusion.tolerance = 1e-12;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  const double w = 1.3;
  const auto f = foliate(L.mesh, L.report, {torus_row(nu, nv, w)}, o);
  ASSERT_TRUE(f.intrinsic);
  ASSERT_TRUE(f.diffusion.converged);
  ASSERT_GT(f.working.flips.size(), 200u);
  ASSERT_TRUE(f.working_singularities.poles.empty());
  const auto r = run_working(L.mesh, f);
  expect_structure_on(f.working.conn, r, 1);
  EXPECT_TRUE(r.zeros.empty());
  for (const SeamArc& a : r.seam_arcs) EXPECT_EQ(a.sign, 1);
  const double modulus = w * std::sqrt(1.0 - 0.4 * 0.4) / 0.4;
  const double v_period = torus_v_period(r);
  const auto& m = r.metrics;
  std::cout << "  sheared torus " << nu << "x" << nv << " on its intrinsic Delaunay triangulation (" << f.working.flips.size()
            << " flips, " << multi_edges(f.working.conn) << " multi-edges): qc mean/p95/max " << m.qc_mean << " " << m.qc_p95
            << " " << m.qc_max << ", flipped " << m.flipped_faces << ", transition " << m.seam_transition_error_max
            << ", v-period " << v_period << " (smooth " << modulus << ")\n";
  EXPECT_EQ(m.flipped_faces, 0);
  EXPECT_LT(m.qc_mean, 1.1);
  EXPECT_NEAR(v_period, modulus, 5e-3 * modulus);  // measured 0.17% below
}

// Flips in place every edge of `mesh` with rng() % every == 0 whose new diagonal is at most
// `max_ratio` times as long (the bad triangulations of test_intrinsic.cpp); returns the count.
int flip_edges(TriMesh& mesh, int every, double max_ratio) {
  std::mt19937 rng(11);
  int flipped = 0;
  for (auto e : mesh.edges()) {
    if (rng() % every != 0 || !mesh.is_flip_ok(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto p = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
    const auto q = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(mesh.opposite_halfedge_handle(h))));
    if ((p - q).norm() > max_ratio * mesh.calc_edge_length(e)) continue;
    mesh.flip(e);
    ++flipped;
  }
  mesh.garbage_collection();
  return flipped;
}

// A genus-2 surface with a third of its edges flipped in place (long thin triangles, negative
// weights), on its intrinsic Delaunay triangulation: the zeros are the intrinsic ones, the map
// is seamless there.  Resolution 12 with the automatic loops (two double zeros at vertices),
// measured qc mean/p95/max 1.335 / 1.683 / 314, 4 of 2054 faces flipped; the same path on the
// unflipped surface gives 1.112 / 1.272 / 22, none flipped: the flips crumple the polyhedral
// metric itself (sum over vertices of |2 pi - angle sum| 292 against 45, up to 3.9 at one
// vertex), which no retriangulation undoes, and K - 1 follows the conformal factor's variation
// at the vertex scale.  Resolution 16 with loop configuration 1: two zero faces split by the
// tripod rule on intrinsic lengths (and two vertex zeros), measured 1.232 / 1.583 / 69, 4 of
// 3522 flipped.
TEST(NaturalCoordsLengths, IntrinsicDelaunayOfABadGenus2Triangulation) {
  struct Run {
    int resolution, configuration;  // configuration < 0: automatic_loops
    double max_qc_mean, max_qc_p95;
    int min_split;
  };
  for (const Run& run : {Run{12, -1, 1.4, 1.8, 0}, Run{16, 1, 1.3, 1.7, 2}}) {
    TriMesh bad = generate_surface({2, run.resolution});
    ASSERT_GT(flip_edges(bad, 3, 2.0), 300);
    const auto L = test::load_tri_mesh(bad);
    const auto c = build_connectivity(L.mesh);
    std::vector<Loop> loops;
    if (run.configuration < 0) {
      loops = automatic_loops(L.mesh, c, 2);
    } else {
      const auto configs = test::loop_configurations(L.mesh, c, 2, 2, 2024);
      ASSERT_GT(static_cast<int>(configs.size()), run.configuration);
      loops = configs[run.configuration];
    }
    FoliateOptions o;
    o.diffusion.tolerance = 1e-7;
    o.triangulation = Triangulation::IntrinsicDelaunay;
    const auto f = foliate(L.mesh, L.report, loops, o);
    ASSERT_TRUE(f.diffusion.converged);
    ASSERT_GT(f.working.flips.size(), 300u);
    ASSERT_TRUE(f.working_singularities.poles.empty());
    const auto r = run_working(L.mesh, f);
    expect_structure_on(f.working.conn, r, 2);
    int split = 0;
    for (const ZeroPoint& z : r.zeros) {
      if (!z.in_face || z.snapped) continue;
      ++split;
      // The reported position is the barycentric combination of the face's corners.
      for (int k = 0; k < 3; ++k) {
        double p = 0.0;
        for (int i = 0; i < 3; ++i) p += L.mesh.point(OpenMesh::VertexHandle(f.working.conn.face_vertices[z.face][i]))[k] * z.barycentric[i];
        EXPECT_NEAR(z.position[k], p, 1e-12);
      }
    }
    EXPECT_GE(split, run.min_split);
    const auto& m = r.metrics;
    std::cout << "  bad genus-2 r" << run.resolution << " on its intrinsic Delaunay triangulation (" << f.working.flips.size()
              << " flips, " << multi_edges(f.working.conn) << " multi-edges, " << r.zeros.size() << " zeros, " << split
              << " split, " << r.output_zeros.size() << " output zeros): qc mean/p95/max " << m.qc_mean << " " << m.qc_p95
              << " " << m.qc_max << ", flipped " << m.flipped_faces << " of " << f.working.conn.n_faces << ", transition "
              << m.seam_transition_error_max << "\n";
    EXPECT_LT(m.qc_mean, run.max_qc_mean);
    EXPECT_LT(m.qc_p95, run.max_qc_p95);
    EXPECT_LE(m.flipped_faces, 8);
  }
}

// A thin coarse torus whose intrinsic Delaunay triangulation joins many vertex pairs by two
// edges (24 here, 2 of them on the seam): every lookup must go by edge index.  Measured: qc
// mean 1.1465, no flipped face.
TEST(NaturalCoordsLengths, IntrinsicTriangulationWithMultiEdges) {
  const int nu = 8, nv = 6;
  const auto L = test::load_tri_mesh(test::sheared_torus(nu, nv, 2, 1.0, 0.1));
  FoliateOptions o;
  o.diffusion.tolerance = 1e-12;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  const auto f = foliate(L.mesh, L.report, {torus_row(nu, nv, 1.0)}, o);
  ASSERT_TRUE(f.intrinsic);
  ASSERT_TRUE(f.diffusion.converged);
  const int multi = multi_edges(f.working.conn);
  ASSERT_GT(multi, 0) << "no multi-edge: the test no longer tests them";
  ASSERT_TRUE(f.working_singularities.poles.empty());
  const auto r = run_working(L.mesh, f);
  expect_structure_on(f.working.conn, r, 1);
  int seam_multi = 0;  // seam edges with a twin joining the same vertices
  for (int e : r.seam_edges)
    for (int x = 0; x < f.working.conn.n_edges; ++x)
      seam_multi += x != e && f.working.conn.edge_vertices[x] == f.working.conn.edge_vertices[e];
  const auto& m = r.metrics;
  std::cout << "  thin torus " << nu << "x" << nv << " intrinsic (" << f.working.flips.size() << " flips, " << multi
            << " multi-edges, " << seam_multi << " on the seam): qc mean/p95/max " << m.qc_mean << " " << m.qc_p95 << " "
            << m.qc_max << ", flipped " << m.flipped_faces << ", transition " << m.seam_transition_error_max << "\n";
  EXPECT_EQ(m.flipped_faces, 0);
  EXPECT_LT(m.qc_mean, 1.2);
}

// Genus 2 with multi-edges and zeros: the coarsest procedural surface with every flippable edge
// flipped (2 vertex pairs joined twice on the intrinsic triangulation).  The flips the intrinsic
// triangulation refuses (a vertex would keep fewer than 3 edges) leave it non-Delaunay and the
// map far from conformal (measured qc mean 9.2, 9 of 290 faces flipped); the claim is the
// structure: a disk cut through both zeros, exact seams, 4 - 4g.
TEST(NaturalCoordsLengths, Genus2IntrinsicTriangulationWithMultiEdges) {
  TriMesh bad = generate_surface({2, 4});
  flip_edges(bad, 1, 2.0);
  const auto L = test::load_tri_mesh(bad);
  FoliateOptions o = whitehead();
  o.diffusion.tolerance = 1e-7;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  const auto f = foliate(L.mesh, L.report, automatic_loops(L.mesh, build_connectivity(L.mesh), 2), o);
  ASSERT_TRUE(f.diffusion.converged);
  ASSERT_GT(multi_edges(f.working.conn), 0) << "no multi-edge: the test no longer tests them";
  ASSERT_TRUE(f.working_singularities.poles.empty());
  const auto r = run_working(L.mesh, f);
  expect_structure_on(f.working.conn, r, 2);
  std::cout << "  genus 2, every edge flipped, intrinsic (" << multi_edges(f.working.conn) << " multi-edges, "
            << f.working.refused_flips << " refused flips, " << r.zeros.size() << " zeros): qc mean/max " << r.metrics.qc_mean
            << " " << r.metrics.qc_max << ", flipped " << r.metrics.flipped_faces << " of " << f.working.conn.n_faces << "\n";
}


// Two simple zero VERTICES joined by an edge whose ends coincide in natural coordinates (F there
// 3e-18, the UVs equal to rounding): a double zero split by the discretization along a saddle
// connection of length 0, here on the intrinsic triangulation of the genus-2 r16 surface with a
// third of its edges flipped, automatic loops.  Unmerged, the two faces of that edge collapse
// (qc_max 3.4e15).  Merged: one zero of index -2 at one of them (valences tie at 6: the lower
// index), the other hangs on the cut by the edge and is relaxed off the zero.  Measured: qc
// mean/p95/max 1.178 / 1.579 / 8.04, 5 flipped faces of 3516 (5 unmerged as well; one of them at
// the merged zero, whose angle sum is 2 pi: the fold of the header's known limits), transition
// 1e-15; with anchor_relax_rings = 0, qc_max 12.3; the dual v qc_max 56, 1 flipped.
TEST(NaturalCoordsLengths, AdjacentZeroVerticesMergeIntoOneDoubleZero) {
  TriMesh bad = generate_surface({2, 16});
  ASSERT_GT(flip_edges(bad, 3, 2.0), 300);
  const auto L = test::load_tri_mesh(bad);
  FoliateOptions o;
  o.diffusion.tolerance = 1e-7;
  o.triangulation = Triangulation::IntrinsicDelaunay;
  o.coarse_to_fine = false;  // the foliation from F(0) is the one with two adjacent simple zero vertices
  const auto f = foliate(L.mesh, L.report, automatic_loops(L.mesh, build_connectivity(L.mesh), 2), o);
  ASSERT_TRUE(f.diffusion.converged);
  ASSERT_TRUE(f.working_singularities.poles.empty());
  const auto& c = f.working.conn;
  // The case this test is about: an edge joining two simple zero vertices, F ~ 0 on it.
  std::vector<int> simple_vertices;
  for (const Singularity& z : f.working_singularities.zeros)
    if (!z.is_face && z.index == -1) simple_vertices.push_back(z.id);
  int edge = -1;
  for (int e = 0; e < c.n_edges; ++e) {
    const auto& ev = c.edge_vertices[e];
    if (std::count(simple_vertices.begin(), simple_vertices.end(), ev[0]) &&
        std::count(simple_vertices.begin(), simple_vertices.end(), ev[1]))
      edge = e;
  }
  ASSERT_GE(edge, 0) << "no two adjacent simple zero vertices any more: the test no longer tests the merge";
  const int a = c.edge_vertices[edge][0], b = c.edge_vertices[edge][1];
  EXPECT_LT(f.working_values[edge], f.tau);

  // Unmerged: the faces of the edge collapse.
  NaturalCoordsOptions no_merge;
  no_merge.merge_coincident_zeros = false;
  double qc_unmerged = std::numeric_limits<double>::infinity();
  try {
    qc_unmerged = run_working(L.mesh, f, no_merge).metrics.qc_max;
  } catch (const SolverError&) {
    // an exactly degenerate UV face
  }
  EXPECT_GT(qc_unmerged, 1e6);

  const auto r = run_working(L.mesh, f);
  expect_structure_on(c, r, 2);
  EXPECT_TRUE(r.warnings.empty());
  int merged = -1;
  for (int k = 0; k < static_cast<int>(r.output_zeros.size()); ++k)
    if (r.output_zeros[k].members.size() > 1) {
      EXPECT_LT(merged, 0) << "one merged zero only";
      merged = k;
    }
  ASSERT_GE(merged, 0);
  // Found without a solve (the seam constraints force it): v solved once, on the merged problem;
  // the same merge as when the unmerged problem is solved first.
  EXPECT_EQ(r.v_solves, 1);
  {
    NaturalCoordsOptions twice;
    twice.reuse_v_solve = false;
    const auto r2 = run_working(L.mesh, f, twice);
    EXPECT_EQ(r2.v_solves, 2);
    ASSERT_EQ(r2.output_zeros.size(), r.output_zeros.size());
    for (size_t k = 0; k < r.output_zeros.size(); ++k) {
      EXPECT_EQ(r2.output_zeros[k].vertex, r.output_zeros[k].vertex);
      EXPECT_EQ(r2.output_zeros[k].members, r.output_zeros[k].members);
    }
    EXPECT_NEAR(r2.metrics.qc_mean, r.metrics.qc_mean, 1e-9);
  }
  const OutputZero& oz = r.output_zeros[merged];
  ASSERT_EQ(oz.members.size(), 2u);
  EXPECT_EQ(oz.index, -2);
  EXPECT_TRUE(oz.vertex == a || oz.vertex == b);
  EXPECT_EQ(oz.vertex, c.valence(a) == c.valence(b) ? std::min(a, b) : c.valence(a) > c.valence(b) ? a : b);
  const int other = oz.vertex == a ? b : a;
  for (int m : oz.members) {
    EXPECT_FALSE(r.zeros[m].in_face);
    EXPECT_EQ(r.zeros[m].index, -1);
    EXPECT_EQ(r.zeros[m].vertex, oz.vertex);
    EXPECT_EQ(r.zeros[m].uv, oz.uv);
  }
  // The edge is not a seam edge; the other vertex is a regular vertex of the map, off the seam
  // (its only cut edge was that one), and the faces of the edge are open.
  EXPECT_LT(r.seam_arc_of_edge[edge], 0);
  for (int k = c.star_begin[other]; k < c.star_begin[other + 1]; ++k) EXPECT_LT(r.seam_arc_of_edge[c.star_spoke[k]], 0);
  EXPECT_NEAR(test::uv_angle_sum(c, r.corner_uv, other), 2.0 * M_PI, 1e-9);
  for (int g : c.edge_faces[edge]) {
    const auto& q = r.corner_uv[g];
    const double za = std::hypot(q[corner_of(c, g, a)][0] - q[corner_of(c, g, b)][0], q[corner_of(c, g, a)][1] - q[corner_of(c, g, b)][1]);
    EXPECT_GT(za, 0.0);
  }
  const auto& m = r.metrics;
  EXPECT_LT(m.qc_max, 20.0);     // measured 8.04
  EXPECT_LT(m.qc_mean, 1.25);    // measured 1.178
  EXPECT_LE(m.flipped_faces, 5);  // measured 5, as unmerged
  EXPECT_LE(test::flipped_around(c, r.corner_uv, oz.vertex), 1);
  EXPECT_LT(m.seam_transition_error_max, 1e-9);

  // The hanging vertex is moved off the zero also without the anchor relaxation.
  NaturalCoordsOptions no_relax;
  no_relax.anchor_relax_rings = 0;
  const auto r0 = run_working(L.mesh, f, no_relax);
  expect_structure_on(c, r0, 2);
  EXPECT_LT(r0.metrics.qc_max, 30.0);  // measured 12.3

  // The dual v: the same merge and topology, not exactly seamless.
  NaturalCoordsOptions dual;
  dual.v_method = VMethod::Dual;
  dual.dual_weights = f.alpha;
  const auto d = run_working(L.mesh, f, dual);
  EXPECT_TRUE(d.cut.is_disk());
  EXPECT_EQ(d.output_zeros.size(), r.output_zeros.size());
  EXPECT_LT(d.metrics.qc_max, 200.0);  // measured 56
  EXPECT_LT(d.metrics.seam_transition_error_max, 2e-3);  // measured 1.9e-4
  std::cout << "  bad genus-2 r16 intrinsic, adjacent zero vertices " << a << " - " << b << " (F " << f.working_values[edge]
            << ") merged at " << oz.vertex << ": qc mean/p95/max " << m.qc_mean << " " << m.qc_p95 << " " << m.qc_max
            << ", flipped " << m.flipped_faces << " (unmerged qc_max " << qc_unmerged << "); no relaxation qc_max "
            << r0.metrics.qc_max << "; dual qc_max " << d.metrics.qc_max << ", flipped " << d.metrics.flipped_faces << "\n";
}

// The report says where the time of a run went: the loop search, the coarse start, the
// intrinsic flips, the diffusion and the natural coordinates, each a part of the total.
TEST(NaturalCoords, TheReportSaysWhereTheTimeWent) {
  const auto L = test::load_tri_mesh(generate_surface({2, 24}));
  const ParameterizeOptions o;
  const ParameterizeResult r = parameterize(L.mesh, L.report, {}, o);  // automatic loops
  ASSERT_TRUE(r.automatic_loops);
  EXPECT_GT(r.foliation.coarse_levels, 0) << "the start was not used: the test needs another case";
  const auto t = parameterize_report_json(L.mesh, r, o).at("timings_s");
  const double loops = t.at("loops"), start = t.at("coarse_start"), intrinsic = t.at("intrinsic"),
               diffusion = t.at("diffusion"), coords = t.at("natural_coordinates"), total = t.at("total");
  EXPECT_GT(loops, 0.0);
  EXPECT_GT(start, 0.0);
  EXPECT_GE(intrinsic, 0.0);
  EXPECT_GT(diffusion, 0.0);
  EXPECT_GT(coords, 0.0);
  EXPECT_LE(start + intrinsic + diffusion, r.foliation.seconds_total);
  EXPECT_LE(loops + r.foliation.seconds_total + coords, total);
  EXPECT_LE(t.at("stage3").get<double>(), diffusion);
  const int v_solves = parameterize_report_json(L.mesh, r, o).at("uv").at("v_solves");
  EXPECT_EQ(v_solves, r.coords.v_solves);
  EXPECT_GE(v_solves, 1);
}

// Markers, sectors, indices and the optimal Whitehead move (ALGORITHM.md Sec. 1 and 3).
#include "support.h"

#include "hqd/generate.h"

#include <cmath>
#include <limits>
#include <queue>
#include <random>

using namespace hqd;

namespace {

constexpr double kTau = 1e-10;

struct Fixture {
  TriMesh mesh = make_torus(8, 6);
  Connectivity c = build_connectivity(mesh);
  std::vector<double> alpha = cotan_weights(mesh, c);
};

void set_face(const Connectivity& c, std::vector<double>& F, int f, double a, double b, double d) {
  F[c.face_edges[f][0]] = a;
  F[c.face_edges[f][1]] = b;
  F[c.face_edges[f][2]] = d;
}

// Star of v with all spokes 1 and rim k = 2 (tight) where tight[k], else 1 (an x corner).
std::vector<double> star_with_tight_corners(const Connectivity& c, int v, const std::vector<int>& tight) {
  std::vector<double> F(c.n_edges, 0.0);
  const int b = c.star_begin[v], n = c.valence(v);
  for (int k = 0; k < n; ++k) F[c.star_spoke[b + k]] = 1.0;
  for (int k = 0; k < n; ++k) F[c.star_rim[b + k]] = std::find(tight.begin(), tight.end(), k) != tight.end() ? 2.0 : 1.0;
  return F;
}

double star_energy(const Connectivity& c, const std::vector<double>& alpha, const std::vector<double>& F, int v) {
  double d = 0.0;
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) d += alpha[c.star_spoke[k]] * F[c.star_spoke[k]] * F[c.star_spoke[k]];
  return d;
}

bool star_valid(const Connectivity& c, const std::vector<double>& F, int v, double tau) {
  for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k)
    if (!face_valid(c, F, c.star_face[k], tau)) return false;
  return true;
}

// The class test by its definition: the shortest closed walk crossing `odd_edges` an odd number
// of times, from a Dijkstra in the double cover from every vertex to its other copy.
double every_vertex_odd_walk(const Connectivity& c, const std::vector<double>& F, const std::vector<int>& odd_edges) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<char> odd(c.n_edges, 0);
  for (int e : odd_edges) odd[e] ^= 1;
  double best = inf;
  for (int r = 0; r < c.n_vertices; ++r) {
    std::vector<double> dist(2 * c.n_vertices, inf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist[2 * r] = 0.0;
    pq.push({0.0, 2 * r});
    while (!pq.empty()) {
      const auto [d, node] = pq.top();
      pq.pop();
      if (d > dist[node] || d >= best) continue;
      const int v = node / 2;
      for (int k = c.star_begin[v]; k < c.star_begin[v + 1]; ++k) {
        const int next = 2 * c.star_nbr[k] + ((node % 2) ^ odd[c.star_spoke[k]]);
        if (d + F[c.star_spoke[k]] < dist[next]) dist[next] = d + F[c.star_spoke[k]], pq.push({dist[next], next});
      }
    }
    best = std::min(best, dist[2 * r + 1]);
  }
  return best;
}

}  // namespace

TEST(Foliation, FaceMarkersAndIndices) {
  Fixture t;
  std::vector<double> F(t.c.n_edges, 0.0);
  const int f = 7;
  set_face(t.c, F, f, 0.0, 0.0, 0.0);  // (0,0,0): three tight corners, three zeros
  EXPECT_EQ(face_index(t.c, F, f, kTau), -1);
  set_face(t.c, F, f, 2.0, 2.0, 0.0);  // (w,w,0): two tight corners, one zero
  EXPECT_EQ(face_index(t.c, F, f, kTau), 0);
  EXPECT_TRUE(corner_tight(t.c, F, f, 0, kTau));
  EXPECT_TRUE(corner_tight(t.c, F, f, 1, kTau));
  EXPECT_FALSE(corner_tight(t.c, F, f, 2, kTau));
  set_face(t.c, F, f, 1.0, 2.0, 3.0);  // closed, non-degenerate: one tight corner
  EXPECT_EQ(face_index(t.c, F, f, kTau), 0);
  EXPECT_TRUE(corner_tight(t.c, F, f, 2, kTau));
  set_face(t.c, F, f, 3.0, 4.0, 5.0);  // strict triangle inequalities: a zero face
  EXPECT_EQ(face_index(t.c, F, f, kTau), -1);
  EXPECT_TRUE(face_valid(t.c, F, f, kTau));
  set_face(t.c, F, f, 1.0, 1.0, 3.0);  // a pole face
  EXPECT_FALSE(face_valid(t.c, F, f, kTau));
}

TEST(Foliation, VertexIndicesAndStuckPole) {
  Fixture t;
  const int v = 9;
  ASSERT_EQ(t.c.valence(v), 6);
  EXPECT_EQ(vertex_index(t.c, star_with_tight_corners(t.c, v, {0, 3}), v, kTau), 0);        // regular
  EXPECT_EQ(vertex_index(t.c, star_with_tight_corners(t.c, v, {0, 2, 4}), v, kTau), -1);    // simple zero
  EXPECT_EQ(vertex_index(t.c, star_with_tight_corners(t.c, v, {0, 1, 3, 4}), v, kTau), -2); // double zero
  EXPECT_EQ(vertex_index(t.c, star_with_tight_corners(t.c, v, {}), v, kTau), 2);            // centre
  const auto stuck = star_with_tight_corners(t.c, v, {2});
  EXPECT_EQ(vertex_index(t.c, stuck, v, kTau), 1);  // a pole that cannot move
  EXPECT_TRUE(sectors(t.c, stuck, v, kTau).empty());
  EXPECT_FALSE(optimal_move(t.c, t.alpha, stuck, v, kTau).descent);
  // All-zero star: every corner tight, every spoke zero, index +2 and no move.
  std::vector<double> zero(t.c.n_edges, 0.0);
  EXPECT_EQ(vertex_index(t.c, zero, v, kTau), 2);
  EXPECT_FALSE(optimal_move(t.c, t.alpha, zero, v, kTau).descent);
  // Sectors of a regular vertex: two runs of three spokes.
  const auto s = sectors(t.c, star_with_tight_corners(t.c, v, {0, 3}), v, kTau);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0], (std::pair<int, int>{1, 3}));
  EXPECT_EQ(s[1], (std::pair<int, int>{4, 3}));
}

TEST(Foliation, IndexSumIsTwiceEulerCharacteristicForAnyValidValues) {
  std::mt19937 rng(11);
  for (int g : {1, 2, 3}) {
    const TriMesh mesh = g == 1 ? make_torus(12, 7) : generate_surface({g, 8});
    const auto c = build_connectivity(mesh);
    for (int trial = 0; trial < 5; ++trial) {
      auto F = test::random_metric_foliation(c, rng);
      EXPECT_EQ(classify(c, F, kTau).index_sum, 4 - 4 * g) << "genus " << g;
      // Closed foliations |u_i - u_j| of random functions, with a zero edge or two.
      std::uniform_int_distribution<int> level(0, 4);
      std::vector<double> u(c.n_vertices);
      for (auto& x : u) x = level(rng);
      for (int e = 0; e < c.n_edges; ++e) F[e] = std::abs(u[c.edge_vertices[e][0]] - u[c.edge_vertices[e][1]]);
      const auto cls = classify(c, F, kTau);
      EXPECT_EQ(cls.index_sum, 4 - 4 * g);
      EXPECT_EQ(cls.invalid_faces, 0);
    }
  }
}

// Brute force: every allowed sector, its steepest slope by finite differences and the largest
// valid step by bisection, then a line search in delta.  The optimal move must agree.
TEST(Foliation, OptimalMoveMatchesBruteForce) {
  Fixture t;
  std::mt19937 rng(5);
  int compared = 0, clipped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto F = test::random_metric_foliation(t.c, rng);
    // Mix in closed parts so that tight corners and zero spokes occur.
    if (trial % 2) {
      std::uniform_int_distribution<int> level(0, 3);
      for (int e = 0; e < t.c.n_edges; ++e)
        if (level(rng) == 0) F[e] = std::round(F[e] * 2.0) / 2.0;
      for (int f = 0; f < t.c.n_faces; ++f)
        if (!face_valid(t.c, F, f, kTau)) F = test::random_metric_foliation(t.c, rng);
    }
    const int v = std::uniform_int_distribution<int>(0, t.c.n_vertices - 1)(rng);
    const auto m = optimal_move(t.c, t.alpha, F, v, kTau);
    const auto secs = sectors(t.c, F, v, kTau);
    const int b = t.c.star_begin[v], n = t.c.valence(v);
    double best_slope = 0.0, best_energy = star_energy(t.c, t.alpha, F, v), best_delta = 0.0;
    for (const auto& sec : secs) {
      const int first = sec.first, size = sec.second;
      bool has_zero = false;
      for (int j = 0; j < size; ++j) has_zero |= F[t.c.star_spoke[b + (first + j) % n]] <= kTau;
      if (has_zero) continue;
      auto moved = [&](double d) {
        auto G = F;
        for (int k = 0; k < n; ++k) {
          const int rel = ((k - first) % n + n) % n;
          G[t.c.star_spoke[b + k]] += rel < size ? -d : d;
        }
        return G;
      };
      const double h = 1e-7;
      const double slope = (star_energy(t.c, t.alpha, moved(h), v) - star_energy(t.c, t.alpha, F, v)) / h;
      if (slope >= best_slope) continue;
      double lo = 0.0, hi = 100.0;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (star_valid(t.c, moved(mid), v, 1e-13) ? lo : hi) = mid;
      }
      // Golden-section search of the (convex) energy on [0, lo].
      double a = 0.0, z = lo;
      for (int it = 0; it < 200; ++it) {
        const double m1 = a + (z - a) * 0.381966, m2 = z - (z - a) * 0.381966;
        if (star_energy(t.c, t.alpha, moved(m1), v) < star_energy(t.c, t.alpha, moved(m2), v)) z = m2;
        else a = m1;
      }
      best_slope = slope;
      best_delta = 0.5 * (a + z);
      best_energy = star_energy(t.c, t.alpha, moved(best_delta), v);
    }
    if (!m.descent) {
      EXPECT_GT(best_slope, -1e-5) << "brute force found a descent the move missed, trial " << trial;
      continue;
    }
    ++compared;
    clipped += m.clipped;
    auto G = F;
    apply_move(t.c, G, v, m);
    EXPECT_NEAR(m.delta, best_delta, 1e-6) << "trial " << trial;
    EXPECT_NEAR(star_energy(t.c, t.alpha, G, v), best_energy, 1e-9) << "trial " << trial;
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(clipped, 10);
}

TEST(Foliation, MovesKeepValidityAndNeverRaiseEnergy) {
  std::mt19937 rng(3);
  const auto mesh = generate_surface({2, 8});
  const auto c = build_connectivity(mesh);
  auto alpha = cotan_weights(mesh, c);
  for (auto& a : alpha) a = std::max(a, 1e-3);
  auto F = test::random_metric_foliation(c, rng);
  double energy = dirichlet_energy(alpha, F);
  std::uniform_int_distribution<int> pick(0, c.n_vertices - 1);
  for (int step = 0; step < 20000; ++step) {
    const int v = pick(rng);
    const auto m = optimal_move(c, alpha, F, v, kTau);
    apply_move(c, F, v, m);
    const double e = dirichlet_energy(alpha, F);
    ASSERT_LE(e, energy * (1 + 1e-12)) << "step " << step;
    energy = e;
    ASSERT_TRUE(star_valid(c, F, v, 1e-9)) << "step " << step;
  }
  EXPECT_EQ(classify(c, F, kTau).invalid_faces, 0);
}

// The class test's search (one Dijkstra per root of a cover of the odd edges, each skipping the
// roots before it and stopping at half the best length, in parallel groups) against the plain
// definition: a Dijkstra in the double cover from every vertex, to its other copy.
TEST(Foliation, OddPathMeasureMatchesEveryVertexSearch) {
  std::mt19937 rng(5);
  const auto mesh = generate_surface({2, 8});
  const auto c = build_connectivity(mesh);
  const double inf = std::numeric_limits<double>::infinity();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> edge(0, c.n_edges - 1);
  int checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<double> F(c.n_edges);
    for (double& x : F) x = unit(rng) < 0.2 ? 0.0 : unit(rng);  // zero edges make ties
    std::vector<int> odd_edges;
    const int n_odd = 1 + trial * 7;
    for (int i = 0; i < n_odd; ++i) odd_edges.push_back(edge(rng));
    const double expected = every_vertex_odd_walk(c, F, odd_edges);
    const double measure = odd_path_measure(c, F, odd_edges);
    if (std::isinf(expected)) {
      EXPECT_TRUE(std::isinf(measure)) << "trial " << trial;
      continue;
    }
    ++checked;
    EXPECT_NEAR(measure, expected, 1e-12) << "trial " << trial;
    // With a bound: the same length when it is shorter, none when it is not.
    EXPECT_NEAR(odd_path_measure(c, F, odd_edges, expected + 1e-9), expected, 1e-12) << "trial " << trial;
    EXPECT_TRUE(std::isinf(odd_path_measure(c, F, odd_edges, expected - 1e-9))) << "trial " << trial;
  }
  EXPECT_GE(checked, 10);
  // Loops' rungs (the class test's real use): long walks around the surface, and with the
  // longer loops 64 roots or more (8 groups of searches).
  const auto big = generate_surface({2, 16});
  const auto cb = build_connectivity(big);
  std::vector<std::vector<int>> rung_sets{{}};  // the last: every loop's rungs (127 roots, 8 groups)
  for (const auto& loops : test::loop_configurations(big, cb, 2, 3, 9))
    for (const auto& loop : initial_foliation(cb, 2, loops).loops) {
      rung_sets.insert(rung_sets.end() - 1, loop.rungs);
      rung_sets.back().insert(rung_sets.back().end(), loop.rungs.begin(), loop.rungs.end());
    }
  EXPECT_GE(rung_sets.size(), 4u);
  EXPECT_GE(rung_sets.back().size(), 200u);
  for (const auto& rungs : rung_sets) {
    {
      std::vector<double> F(cb.n_edges);
      for (double& x : F) x = unit(rng) < 0.2 ? 0.0 : unit(rng);
      const double expected = every_vertex_odd_walk(cb, F, rungs);
      ASSERT_TRUE(std::isfinite(expected));
      const double measure = odd_path_measure(cb, F, rungs);
      EXPECT_NEAR(measure, expected, 1e-12 * expected);
      // Only walks strictly shorter than the bound count.
      EXPECT_TRUE(std::isinf(odd_path_measure(cb, F, rungs, measure)));
      EXPECT_EQ(odd_path_measure(cb, F, rungs, std::nextafter(measure, inf)), measure);
    }
  }
  // A vertex's spokes: every closed walk crosses them an even number of times.
  std::vector<int> star;
  for (int k = c.star_begin[7]; k < c.star_begin[8]; ++k) star.push_back(c.star_spoke[k]);
  std::vector<double> ones(c.n_edges, 1.0);
  EXPECT_TRUE(std::isinf(every_vertex_odd_walk(c, ones, star)));
  EXPECT_TRUE(std::isinf(odd_path_measure(c, ones, star)));
}

// The two tempting generalizations of the Whitehead move that ALGORITHM.md Sec. 3 rules out:
// decreasing the two sectors on either side of a zero spoke, and two opposite sectors of a
// double zero.  Both keep every triangle valid and the index sum; what they break is the
// foliation's class, which the class test (odd_path_measure) sees.  The correct rule keeps the
// class in the same harness, so the tests can fail either way.
#include "support.h"

#include "hqd/generate.h"

#include <limits>

#include <cmath>

using namespace hqd;

namespace {

enum class Rule {
  Correct,          // one sector decreases (the library's rule)
  AcrossZeroSpoke, // also: the two sectors on either side of a zero spoke decrease together
};

// One move at v under `rule`: returns the energy decrease (0 if none).
double move(const Connectivity& c, const std::vector<double>& alpha, std::vector<double>& F, int v, double tau,
            Rule rule, double min_step) {
  const int b = c.star_begin[v], n = c.valence(v);
  const auto secs = sectors(c, F, v, tau);
  std::vector<std::vector<char>> candidates;
  auto as_set = [&](std::initializer_list<std::pair<int, int>> parts) {
    std::vector<char> in(n, 0);
    for (auto [first, size] : parts)
      for (int j = 0; j < size; ++j) in[(first + j) % n] = 1;
    return in;
  };
  for (const auto& s : secs) candidates.push_back(as_set({s}));
  const int m = static_cast<int>(secs.size());
  auto zero_sector = [&](const std::pair<int, int>& s) { return s.second == 1 && F[c.star_spoke[b + s.first]] <= tau; };
  if (rule == Rule::AcrossZeroSpoke && m >= 3)
    for (int j = 0; j < m; ++j)
      if (zero_sector(secs[j])) candidates.push_back(as_set({secs[(j + m - 1) % m], secs[(j + 1) % m]}));
  double total = 0.0, W = 0.0;
  for (int k = 0; k < n; ++k) {
    total += alpha[c.star_spoke[b + k]] * F[c.star_spoke[b + k]];
    W += alpha[c.star_spoke[b + k]];
  }
  double best_gain = 0.0, best_delta = 0.0;
  std::vector<char> best;
  for (const auto& D : candidates) {
    double A = 0.0, dmax = std::numeric_limits<double>::infinity();
    bool ok = true;
    for (int k = 0; k < n; ++k) {
      if (!D[k]) continue;
      const double a = F[c.star_spoke[b + k]];
      ok = ok && a > tau;
      A += alpha[c.star_spoke[b + k]] * a;
      dmax = std::min(dmax, a);
      if (D[(k + 1) % n]) {  // corner k inside the decreasing set
        const double e = F[c.star_spoke[b + k]] + F[c.star_spoke[b + (k + 1) % n]] - F[c.star_rim[b + k]];
        ok = ok && e > tau;
        dmax = std::min(dmax, 0.5 * e);
      }
    }
    const double grad = 2.0 * A - total;
    if (!ok || grad <= 0.0) continue;
    const double delta = std::min(grad / W, dmax);
    const double gain = delta * (2.0 * grad - delta * W);
    if (grad / W > min_step && gain > best_gain) {
      best_gain = gain;
      best_delta = delta;
      best = D;
    }
  }
  if (best.empty()) return 0.0;
  for (int k = 0; k < n; ++k) {
    double& x = F[c.star_spoke[b + k]];
    x = std::max(0.0, x + (best[k] ? -best_delta : best_delta));
  }
  return best_gain;
}

struct Outcome {
  double energy;
  std::vector<double> F;
};

// Sweeps over all vertices until no move is larger than min_step (or the sweep cap).
Outcome diffuse_with(const Connectivity& c, const std::vector<double>& alpha, std::vector<double> F, double tau,
                     Rule rule, double min_step, int sweeps) {
  for (int s = 0; s < sweeps; ++s) {
    double gain = 0.0;
    for (int v = 0; v < c.n_vertices; ++v) gain += move(c, alpha, F, v, tau, rule, min_step);
    if (gain == 0.0) break;
  }
  return {dirichlet_energy(alpha, F), F};
}

}  // namespace

TEST(WrongMoves, DecreasingAcrossAZeroSpokeChangesTheClass) {
  const auto L = test::load_tri_mesh(make_torus(24, 12));
  const auto c = build_connectivity(L.mesh);
  auto alpha = cotan_weights(L.mesh, c);
  for (auto& a : alpha) a = std::max(a, 1e-3);
  const auto init = initial_foliation(c, 1, {test::torus_meridian(24, 12, 0)});
  const auto& rungs = init.loops[0].rungs;
  const double tau = 1e-10;
  const auto good = diffuse_with(c, alpha, init.values, tau, Rule::Correct, 1e-9, 20000);
  const auto bad = diffuse_with(c, alpha, init.values, tau, Rule::AcrossZeroSpoke, 1e-9, 20000);
  EXPECT_NEAR(odd_path_measure(c, good.F, rungs), 1.0, 1e-9);
  EXPECT_EQ(classify(c, bad.F, tau).invalid_faces, 0);    // validity does not see it
  EXPECT_EQ(classify(c, bad.F, tau).index_sum, 0);        // nor the index sum
  EXPECT_GT(std::abs(odd_path_measure(c, bad.F, rungs) - 1.0), 1e-3);  // the class test does
}

// The second wrong rule: decreasing two opposite sectors of a double zero.  Four tight corners
// survive, so every triangle stays valid; re-diffusing reaches the same energy and no pole.
// Only the class test sees that the saddle slid: the loop's transverse measure moved off w.
TEST(WrongMoves, DecreasingOppositeSectorsOfADoubleZeroChangesTheClass) {
  const auto L = test::load_tri_mesh(generate_surface({2, 12}));
  const auto c = build_connectivity(L.mesh);
  const auto loops = admissible_configurations(L.mesh, c, 2, 1, 1).at(0);
  ASSERT_EQ(loops.size(), 1u);
  FoliateOptions o;
  o.diffusion.tolerance = 1e-9;
  const auto r = foliate(L.mesh, L.report, loops, o);
  const double w = loops[0].weight;
  ASSERT_TRUE(r.singularities.poles.empty());
  EXPECT_NEAR(odd_path_measure(c, r.diffusion.values, r.loops[0].rungs), w, 1e-7 * w);
  int tried = 0;
  for (const auto& z : r.singularities.zeros) {
    if (z.is_face || z.index != -2) continue;
    const int v = z.id, b = c.star_begin[v], n = c.valence(v);
    const auto secs = sectors(c, r.diffusion.values, v, r.tau);
    ASSERT_EQ(secs.size(), 4u);
    for (int pair = 0; pair < 2; ++pair) {
      auto F = r.diffusion.values;
      std::vector<char> D(n, 0);
      for (int s : {pair, pair + 2})
        for (int j = 0; j < secs[s].second; ++j) D[(secs[s].first + j) % n] = 1;
      double dmax = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k)
        if (D[k]) {
          dmax = std::min(dmax, F[c.star_spoke[b + k]]);
          if (D[(k + 1) % n])
            dmax = std::min(dmax, 0.5 * (F[c.star_spoke[b + k]] + F[c.star_spoke[b + (k + 1) % n]] - F[c.star_rim[b + k]]));
        }
      for (int k = 0; k < n; ++k) F[c.star_spoke[b + k]] += D[k] ? -0.5 * dmax : 0.5 * dmax;
      EXPECT_EQ(classify(c, F, r.tau).invalid_faces, 0);  // validity does not see it
      DiffusionOptions d;
      d.method = DiffusionMethod::Gtp;
      d.tolerance = 1e-9;
      const auto again = diffuse(c, r.alpha, F, w, d);
      const auto cls = classify(c, again.values, r.tau);
      EXPECT_EQ(cls.index_sum, -4);                                           // nor the index sum
      EXPECT_NEAR(again.energy, r.diffusion.energy, 1e-5 * r.diffusion.energy);  // nor the energy
      EXPECT_GT(std::abs(odd_path_measure(c, again.values, r.loops[0].rungs) - w), 1e-6 * w);  // the class test does
      ++tried;
    }
  }
  EXPECT_GT(tried, 0) << "no double zero at a vertex in this configuration";
}

// A tempting generalization of the Whitehead move that ALGORITHM.md Sec. 3 rules out:
// decreasing the two sectors on either side of a zero spoke.  It keeps every triangle valid,
// decreases the energy and keeps the index sum; what it breaks is the foliation's class, which
// the class test (odd_path_measure) sees.  The same harness with the correct rule keeps the
// class, so the test can fail either way.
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

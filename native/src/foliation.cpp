#include "hqd/foliation.h"

#include "graph_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hqd {

bool corner_tight(const Connectivity& c, const std::vector<double>& F, int f, int corner, double tau) {
  const auto& e = c.face_edges[f];
  return std::abs(F[e[corner]] - F[e[(corner + 1) % 3]] - F[e[(corner + 2) % 3]]) <= tau;
}

bool face_valid(const Connectivity& c, const std::vector<double>& F, int f, double tau) {
  const auto& e = c.face_edges[f];
  for (int i = 0; i < 3; ++i)
    if (F[e[i]] > F[e[(i + 1) % 3]] + F[e[(i + 2) % 3]] + tau || F[e[i]] < -tau) return false;
  return true;
}

int face_index(const Connectivity& c, const std::vector<double>& F, int f, double tau) {
  int X = 0, Z = 0;
  for (int i = 0; i < 3; ++i) {
    X += corner_tight(c, F, f, i, tau) ? 0 : 1;
    Z += F[c.face_edges[f][i]] <= tau ? 1 : 0;
  }
  return 2 - X - Z;
}

int vertex_index(const Connectivity& c, const std::vector<double>& F, int v, double tau) {
  int O = 0, Z = 0;
  const int b = c.star_begin[v], n = c.valence(v);
  for (int k = 0; k < n; ++k) {
    const double a0 = F[c.star_spoke[b + k]], a1 = F[c.star_spoke[b + (k + 1 == n ? 0 : k + 1)]];
    O += std::abs(F[c.star_rim[b + k]] - a0 - a1) <= tau ? 1 : 0;
    Z += a0 <= tau ? 1 : 0;
  }
  return 2 - O + Z;
}

Classification classify(const Connectivity& c, const std::vector<double>& F, double tau) {
  Classification out;
  for (int v = 0; v < c.n_vertices; ++v) {
    const int i = vertex_index(c, F, v, tau);
    out.index_sum += i;
    if (i < 0) out.zeros.push_back({false, v, i});
    if (i > 0) out.poles.push_back({false, v, i});
  }
  for (int f = 0; f < c.n_faces; ++f) {
    const int i = face_index(c, F, f, tau);
    out.index_sum += i;
    if (i < 0) out.zeros.push_back({true, f, i});
    if (i > 0) out.poles.push_back({true, f, i});
    if (!face_valid(c, F, f, tau)) ++out.invalid_faces;
  }
  return out;
}

double dirichlet_energy(const std::vector<double>& alpha, const std::vector<double>& F) {
  double d = 0.0;
  for (size_t e = 0; e < F.size(); ++e) d += alpha[e] * F[e] * F[e];
  return d;
}

std::vector<std::pair<int, int>> sectors(const Connectivity& c, const std::vector<double>& F, int v, double tau) {
  const int b = c.star_begin[v], n = c.valence(v);
  std::vector<int> tight;
  for (int k = 0; k < n; ++k) {
    const double a0 = F[c.star_spoke[b + k]], a1 = F[c.star_spoke[b + (k + 1) % n]];
    if (std::abs(F[c.star_rim[b + k]] - a0 - a1) <= tau) tight.push_back(k);
  }
  std::vector<std::pair<int, int>> out;
  if (tight.empty()) {
    out.push_back({0, n});
  } else if (tight.size() >= 2) {
    // Corner t separates spokes t and t+1: a sector runs from spoke t_j + 1 to spoke t_{j+1}.
    for (size_t j = 0; j < tight.size(); ++j) {
      const int t0 = tight[j], t1 = tight[(j + 1) % tight.size()];
      const int size = ((t1 - t0) % n + n) % n;
      out.push_back({(t0 + 1) % n, size});
    }
  }
  return out;
}

WhiteheadMove optimal_move(const Connectivity& c, const std::vector<double>& alpha, const std::vector<double>& F,
                           int v, double tau) {
  WhiteheadMove m;
  const int b = c.star_begin[v], n = c.valence(v);
  // This runs millions of times per diffusion: stack buffers for the usual valences, and star
  // positions wrapped by a subtraction rather than `%` (an integer division each).
  auto wrap = [n](int k) { return k >= n ? k - n : k; };
  constexpr int kStack = 32;
  double a_buf[kStack], al_buf[kStack], rim_buf[kStack];
  char tight_buf[kStack];
  std::vector<double> a_heap, al_heap, rim_heap;
  std::vector<char> tight_heap;
  double *a = a_buf, *al = al_buf, *rim = rim_buf;
  char* tight = tight_buf;
  if (n > kStack) {
    a_heap.resize(n), al_heap.resize(n), rim_heap.resize(n), tight_heap.resize(n);
    a = a_heap.data(), al = al_heap.data(), rim = rim_heap.data(), tight = tight_heap.data();
  }
  double total = 0.0, W = 0.0;
  int n_tight = 0;
  for (int k = 0; k < n; ++k) {
    a[k] = F[c.star_spoke[b + k]];
    al[k] = alpha[c.star_spoke[b + k]];
    rim[k] = F[c.star_rim[b + k]];
    total += al[k] * a[k];
    W += al[k];
  }
  for (int k = 0; k < n; ++k) {
    tight[k] = std::abs(rim[k] - a[k] - a[wrap(k + 1)]) <= tau;
    n_tight += tight[k];
  }
  m.weight_sum = W;
  if (n_tight == 1) return m;  // a stuck vertex: its one sector borders itself

  // Candidate sectors: (first spoke, size).
  double best = -std::numeric_limits<double>::infinity();
  auto consider = [&](int first, int size) {
    double A = 0.0;
    for (int j = 0; j < size; ++j) {
      const int k = wrap(first + j);
      if (a[k] <= tau) return;  // a sector holding a zero spoke never decreases
      A += al[k] * a[k];
    }
    if (A > best) {
      best = A;
      m.sector_first = first;
      m.sector_size = size;
    }
  };
  if (n_tight == 0) {
    consider(0, n);
  } else {
    int t0 = -1;
    for (int k = 0; k < n; ++k)
      if (tight[k]) {
        t0 = k;
        break;
      }
    for (int j = 1, prev = t0; j <= n; ++j) {
      const int k = wrap(t0 + j);
      if (!tight[k]) continue;
      consider(wrap(prev + 1), k >= prev ? k - prev : k - prev + n);
      prev = k;
    }
  }
  if (best == -std::numeric_limits<double>::infinity()) return m;
  m.gradient = 2.0 * best - total;
  if (!(m.gradient > 0.0) || !(W > 0.0)) return m;
  m.descent = true;
  m.delta = m.gradient / W;
  for (int j = 0; j < m.sector_size; ++j) {
    const int k = wrap(m.sector_first + j);
    if (a[k] <= m.delta) {
      m.delta = a[k];
      m.snap_spoke = k;
      m.clipped = true;
    }
  }
  // Corners with both spokes in the sector go tight at (a_k + a_{k+1} - c_k) / 2.
  const int inner = m.sector_size == n ? n : m.sector_size - 1;
  for (int j = 0; j < inner; ++j) {
    const int k = wrap(m.sector_first + j);
    const double event = 0.5 * (a[k] + a[wrap(k + 1)] - rim[k]);
    if (event < m.delta) {
      m.delta = std::max(event, 0.0);
      m.snap_spoke = -1;
      m.clipped = true;
    }
  }
  return m;
}

void apply_move(const Connectivity& c, std::vector<double>& F, int v, const WhiteheadMove& m) {
  if (!m.descent) return;
  const int b = c.star_begin[v], n = c.valence(v);
  for (int k = 0; k < n; ++k) {
    const int rel = k >= m.sector_first ? k - m.sector_first : k - m.sector_first + n;
    double& x = F[c.star_spoke[b + k]];
    x += rel < m.sector_size ? -m.delta : m.delta;
    if (x < 0.0) x = 0.0;
  }
  if (m.snap_spoke >= 0) F[c.star_spoke[b + m.snap_spoke]] = 0.0;
}

double odd_path_measure(const Connectivity& c, const std::vector<double>& F, const std::vector<int>& odd_edges,
                        double bound) {
  std::vector<char> odd(c.n_edges, 0);
  for (int e : odd_edges) odd[e] ^= 1;
  // Every such path passes through both ends of some odd edge, so it passes through any set of
  // vertices that covers the odd edges; one search per root.  A loop's rungs fan out from its
  // vertices to the far side of its strip, whose vertices carry several rungs each: covering
  // them greedily by the end with more odd edges needs fewer roots than taking either end.
  std::vector<int> degree(c.n_vertices, 0);
  for (int e = 0; e < c.n_edges; ++e)
    if (odd[e])
      for (int v : c.edge_vertices[e]) ++degree[v];
  std::vector<char> chosen(c.n_vertices, 0);
  std::vector<int> roots;
  for (int e = 0; e < c.n_edges; ++e) {
    if (!odd[e]) continue;
    const int a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
    if (chosen[a] || chosen[b]) continue;
    const int r = degree[b] > degree[a] ? b : a;
    chosen[r] = 1;
    roots.push_back(r);
  }
  std::sort(roots.begin(), roots.end());
  return detail::shortest_odd_walk_length(c, F, odd, roots, bound);
}

}  // namespace hqd
